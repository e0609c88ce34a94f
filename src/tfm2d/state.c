/**
 * # tfm2d: State: allocation, the initial bed, the copies a retried step goes back to
 * (the algorithm: tfm2d.h)
 */
#include "tfm2d/tfm2d_internal.h"

#include "core/minmax.h"
#include "grid2d/grid2d.h"

#include <gsl/gsl_rng.h>
#include <stdlib.h>
#include <string.h>
#include <stddef.h>

/* ------------------------------------------------------------ creation */
static const struct {
  size_t off;
  vfb_field_kind kind;
} FIELDS[] = {
// clang-format off
#define F(name, kind) {offsetof(vfb_tfm2d, name), kind}
    F(eps, VFB_FIELD_CELL),     F(eps_n, VFB_FIELD_CELL),  F(p, VFB_FIELD_CELL),
    F(ps, VFB_FIELD_CELL),      F(ps_n, VFB_FIELD_CELL),   F(cps, VFB_FIELD_CELL),
    F(mu, VFB_FIELD_CELL),      F(lam, VFB_FIELD_CELL),    F(theta, VFB_FIELD_CELL),
    F(sds, VFB_FIELD_CELL),     F(divu, VFB_FIELD_CELL),   F(phi, VFB_FIELD_CELL),
    F(beta_c, VFB_FIELD_CELL),  F(k_theta, VFB_FIELD_CELL),  F(xW, VFB_FIELD_XFACE),
    F(zW, VFB_FIELD_ZFACE),     F(xB, VFB_FIELD_XFACE),    F(zB, VFB_FIELD_ZFACE),
    F(xVc, VFB_FIELD_XFACE),    F(zVc, VFB_FIELD_ZFACE),    F(xA, VFB_FIELD_XFACE),
    F(zA, VFB_FIELD_ZFACE),    F(p_prev, VFB_FIELD_CELL),
    F(p_start, VFB_FIELD_CELL), F(fr_ratio, VFB_FIELD_CELL),
    F(us, VFB_FIELD_XFACE),     F(ug, VFB_FIELD_XFACE),    F(us_star, VFB_FIELD_XFACE),
    F(jx, VFB_FIELD_XFACE),     F(ex, VFB_FIELD_XFACE),    F(xs_hat, VFB_FIELD_XFACE),
    F(xg_hat, VFB_FIELD_XFACE), F(xGs, VFB_FIELD_XFACE),   F(xGg, VFB_FIELD_XFACE),
    F(xHs, VFB_FIELD_XFACE),    F(xHg, VFB_FIELD_XFACE),   F(xJhat, VFB_FIELD_XFACE),
    F(xK, VFB_FIELD_XFACE),     F(xL, VFB_FIELD_XFACE),    F(xF, VFB_FIELD_XFACE),
    F(ws, VFB_FIELD_ZFACE),     F(wg, VFB_FIELD_ZFACE),    F(ws_star, VFB_FIELD_ZFACE),
    F(jz, VFB_FIELD_ZFACE),     F(ez, VFB_FIELD_ZFACE),    F(zs_hat, VFB_FIELD_ZFACE),
    F(zg_hat, VFB_FIELD_ZFACE), F(zGs, VFB_FIELD_ZFACE),   F(zGg, VFB_FIELD_ZFACE),
    F(zHs, VFB_FIELD_ZFACE),    F(zHg, VFB_FIELD_ZFACE),   F(zJhat, VFB_FIELD_ZFACE),
    F(zK, VFB_FIELD_ZFACE),     F(zL, VFB_FIELD_ZFACE),    F(zF, VFB_FIELD_ZFACE),
    F(wall_sn, VFB_FIELD_CELL), F(wall_kc, VFB_FIELD_CELL),
#undef F
    // clang-format on
};
#define NFIELDS (sizeof FIELDS / sizeof FIELDS[0])

/* The state a step changes and a checkpoint holds. */
double **tfm2d_state_field(vfb_tfm2d *S, int k, vfb_field_kind *kind) {
  switch (k) {
  case 0: *kind = VFB_FIELD_CELL; return &S->eps;
  case 1: *kind = VFB_FIELD_CELL; return &S->p;
  case 2: *kind = VFB_FIELD_XFACE; return &S->us;
  case 3: *kind = VFB_FIELD_XFACE; return &S->ug;
  case 4: *kind = VFB_FIELD_XFACE; return &S->jx;
  case 5: *kind = VFB_FIELD_ZFACE; return &S->ws;
  case 6: *kind = VFB_FIELD_ZFACE; return &S->wg;
  case 7: *kind = VFB_FIELD_ZFACE; return &S->jz;
  default: *kind = VFB_FIELD_CELL; return &S->theta; /* state only with the Theta PDE */
  }
}

/* Exchange the velocities and fluxes with their other buffers. */
void tfm2d_swap_velocities(vfb_tfm2d *S) {
  for (int k = 0; k < NVEL; k++) {
    vfb_field_kind kind;
    double **f = tfm2d_state_field(S, 2 + k, &kind), *t = *f;
    *f = S->vel_other[k];
    S->vel_other[k] = t;
  }
}

/* The other buffers as copies of the state's (at creation and after a
 * checkpoint is read): halo cells that no pass writes stay the same in
 * both. */
void tfm2d_copy_velocities_to_other(vfb_tfm2d *S) {
  for (int k = 0; k < NVEL; k++) {
    vfb_field_kind kind;
    double *f = *tfm2d_state_field(S, 2 + k, &kind);
    memcpy(S->vel_other[k], f, sizeof(double) * vfb_grid2d_size(&S->g, kind));
  }
  S->vel_swapped = false;
}

void vfb_tfm2d_free(vfb_tfm2d *S) {
  if (!S) return;
  for (size_t k = 0; k < NFIELDS; k++) free(*(double **)((char *)S + FIELDS[k].off));
  free(S->save);
  for (int k = 0; k < NVEL; k++) free(S->vel_other[k]);
  vfb_mg_free(S->mg_p);
  vfb_mg_free(S->mg_phi);
  vfb_mg_free(S->mg_u);
  vfb_mg_free(S->mg_w);
  free(S->buf_f);
  free(S->buf_x);
  free(S->buf_f2);
  free(S->row_scratch);
  free(S->row_pad);
  free(S->row_sum);
  free(S->row_check);
  free(S->buf_x2);
  free(S);
}

static void initial_state(vfb_tfm2d *S) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx, nz = P->nz;
  double h = P->h, U = vfb_flow_u(&P->flow, 0.0);
  for (int j = 0; j < nz; j++) {
    double z0 = j * h, z1 = z0 + h;
    double frac = P->bed_height >= z1 ? 1.0 : P->bed_height <= z0 ? 0.0 : (P->bed_height - z0) / h;
    for (int i = 0; i < nx; i++) AT(S->eps, i, j) = P->eps_s_init * frac;
  }
  /* a small random perturbation breaks the x-uniformity of the initial bed
     (else bubbles stay horizontal layers); GSL mt19937 with run.seed */
  if (P->init_noise > 0) {
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    if (r) {
      gsl_rng_set(r, P->seed);
      for (int j = 0; j < nz; j++)
        for (int i = 0; i < nx; i++)
          if (AT(S->eps, i, j) > 0)
            AT(S->eps, i, j) *= 1.0 + P->init_noise * (2.0 * gsl_rng_uniform(r) - 1.0);
      gsl_rng_free(r);
    }
  }
  /* gas pressure: the gas column, plus the share of the bed weight the gas carries */
  double carry = P->flow.u_mf > 0 ? vfb_min(1.0, U / P->flow.u_mf) : 0.0;
  for (int j = 0; j < nz; j++) {
    double zc = (j + 0.5) * h;
    double above = vfb_max(0.0, P->bed_height - zc) / P->bed_height;
    for (int i = 0; i < nx; i++)
      AT(S->p, i, j) =
          P->rho_g * VFB_G0_EARTH * (P->height - zc) + carry * P->weight_per_area * above;
  }
  if (P->theta_pde)
    for (size_t k = 0; k < vfb_grid2d_size(&S->g, VFB_FIELD_CELL); k++) S->theta[k] = P->theta_init;
  for (int j = 0; j <= nz; j++)
    for (int i = 0; i < nx; i++) {
      double e = j == 0    ? AT(S->eps, i, 0)
                 : j == nz ? AT(S->eps, i, nz - 1)
                           : 0.5 * (AT(S->eps, i, j - 1) + AT(S->eps, i, j));
      AT(S->wg, i, j) = U / (1.0 - e);
      AT(S->jz, i, j) = U;
    }
}

vfb_tfm2d *vfb_tfm2d_create(const vfb_tfm2d_params *P) {
  vfb_tfm2d *S = calloc(1, sizeof *S);
  if (!S) return NULL;
  S->P = *P;
  S->g.nx = P->nx;
  S->g.nz = P->nz;
  S->g.h = P->h;
  S->g.stride = P->nx + 2 * VFB_HALO;
  for (size_t k = 0; k < NFIELDS; k++) {
    double **f = (double **)((char *)S + FIELDS[k].off);
    *f = vfb_grid2d_alloc(&S->g, FIELDS[k].kind);
    if (!*f) goto oom;
  }
  /* eps and p are saved in eps_n and p_start, the velocities and fluxes
     swapped with vel_other (copy_state); S->save holds the rest */
  S->save_n = 0;
  for (int k = 2 + NVEL; k < NSTATE_ALL; k++) {
    vfb_field_kind kind;
    tfm2d_state_field(S, k, &kind);
    S->save_n += vfb_grid2d_size(&S->g, kind);
  }
  S->save = malloc(sizeof(double) * (S->save_n > 0 ? S->save_n : 1));
  for (int k = 0; k < NVEL; k++) {
    vfb_field_kind kind;
    tfm2d_state_field(S, 2 + k, &kind);
    S->vel_other[k] = vfb_grid2d_alloc(&S->g, kind);
    if (!S->vel_other[k]) goto oom;
  }
  S->mg_p = vfb_mg_create(P->nx, P->nz);
  S->mg_phi = vfb_mg_create(P->nx, P->nz);
  S->mg_u = vfb_mg_create(P->nx, P->nz);
  /* the nz - 1 interior z-faces and one decoupled dummy row (x = 0): nz rows
     coarsen as far as the cell grid does (nz - 1 is often odd) */
  S->mg_w = vfb_mg_create(P->nx, P->nz);
  size_t n = (size_t)P->nx * (size_t)(P->nz + 1);
  S->buf_f = calloc(n, sizeof(double));
  S->buf_x = calloc(n, sizeof(double));
  S->buf_f2 = calloc(n, sizeof(double));
  S->row_scratch = calloc(3 * (size_t)P->nz, sizeof(double));
  S->row_pad = calloc((size_t)P->nz * (size_t)(P->nx + 2), sizeof(double));
  S->row_sum = calloc((size_t)P->nz, sizeof(double));
  S->row_check = calloc((size_t)P->nz + 1, sizeof *S->row_check);
  S->buf_x2 = calloc(n, sizeof(double));
  if (!S->save || !S->mg_p || !S->mg_phi || !S->mg_u || !S->mg_w || !S->buf_f || !S->buf_x ||
      !S->buf_f2 || !S->buf_x2 || !S->row_scratch || !S->row_pad || !S->row_sum || !S->row_check)
    goto oom;
  /* the gas pressure needs 8-9 V-cycles per step (rtol 1e-8, 4 mm): a W-cycle
     saves a third to a half of them; the predictor and the Newton need one or
     two V-cycles and keep them (src/tfm2d/README.md) */
  vfb_mg_set_cycle(S->mg_p, P->mg_cycle);
  vfb_mg_set_w_depth(S->mg_p, P->mg_w_depth);
  initial_state(S);
  tfm2d_copy_velocities_to_other(S);
  S->dt = P->dt_init;
  S->solids_volume0 = vfb_tfm2d_solids_volume(S);
  return S;
oom:
  vfb_tfm2d_free(S);
  return NULL;
}

/* Save the state (save = true) or go back to it: eps and p to or from
 * eps_n and p_start, the copies of eps^n and p^n that a try reads (and never
 * writes); theta, where it is state, to or from S->save; the velocities and
 * fluxes are not copied: a try that wrote them (velocities) swapped in their
 * other buffers, and going back swaps again. The copies are shared out among
 * the threads. */
static void copy_state(vfb_tfm2d *S, bool save) {
  if (!save && S->vel_swapped) tfm2d_swap_velocities(S);
  S->vel_swapped = false;
  size_t size[16], total = 0, o = 0; /* o: the doubles kept in S->save so far */
  double *field[16], *copy[16];
  int nf = 0;
  for (int k = 0; k < NSTATE_ALL; k++) {
    if (k >= 2 && k < 2 + NVEL) continue;
    vfb_field_kind kind;
    field[nf] = *tfm2d_state_field(S, k, &kind);
    size[nf] = vfb_grid2d_size(&S->g, kind);
    copy[nf] = k == 0 ? S->eps_n : k == 1 ? S->p_start : S->save + o;
    if (k > 1) o += size[nf];
    total += size[nf++];
  }
  /* each field by rows (ghost rows included), every thread on its static
     block: the rows stay on the thread that reads them next (grid2d.c) */
  const size_t w = (size_t)S->g.stride;
#pragma omp parallel if (total > 2 * VFB_OMP_MIN_WORK)
  for (int k = 0; k < nf; k++) {
    const double *from = save ? field[k] : copy[k];
    double *to = save ? copy[k] : field[k];
    long rows = (long)(size[k] / w);
#pragma omp for schedule(static) nowait
    for (long r = 0; r < rows; r++) memcpy(to + r * w, from + r * w, w * sizeof(double));
  }
}

void tfm2d_save_state(vfb_tfm2d *S) { copy_state(S, true); }
void tfm2d_restore_state(vfb_tfm2d *S) { copy_state(S, false); }

/* ------------------------------------------------------------ accessors */
const vfb_tfm2d_params *vfb_tfm2d_params_of(const vfb_tfm2d *S) { return &S->P; }
vfb_tfm2d_params *vfb_tfm2d_params_edit(vfb_tfm2d *S) { return &S->P; }
const vfb_grid2d *vfb_tfm2d_grid(const vfb_tfm2d *S) { return &S->g; }
double vfb_tfm2d_time(const vfb_tfm2d *S) { return S->t; }

const double *vfb_tfm2d_field_const(const vfb_tfm2d *S, vfb_tfm2d_field_id id) {
  switch (id) {
  case VFB_TFM2D_EPS_S: return S->eps;
  case VFB_TFM2D_EPS_S_OLD: return S->eps_n;
  case VFB_TFM2D_P_G: return S->p;
  case VFB_TFM2D_P_S: return S->ps;
  case VFB_TFM2D_THETA: return S->theta;
  case VFB_TFM2D_FR_RATIO: return S->fr_ratio;
  case VFB_TFM2D_BETA_CELL: return S->beta_c;
  case VFB_TFM2D_WALL_SN: return S->wall_sn;
  case VFB_TFM2D_WALL_KC: return S->wall_kc;
  case VFB_TFM2D_U_S_X: return S->us;
  case VFB_TFM2D_U_G_X: return S->ug;
  case VFB_TFM2D_U_S_Z: return S->ws;
  case VFB_TFM2D_U_G_Z: return S->wg;
  case VFB_TFM2D_FLUX_S_X: return S->xF;
  case VFB_TFM2D_FLUX_S_Z: return S->zF;
  case VFB_TFM2D_WALL_COEF_X: return S->xW;
  case VFB_TFM2D_WALL_COEF_Z: return S->zW;
  }
  return NULL;
}
double *vfb_tfm2d_field(vfb_tfm2d *S, vfb_tfm2d_field_id id) {
  return (double *)vfb_tfm2d_field_const(S, id);
}

vfb_tfm2d_counters vfb_tfm2d_counters_of(const vfb_tfm2d *S) {
  vfb_tfm2d_counters c = {.t = S->t,
                          .dt = S->dt,
                          .dt_prev = S->dt_prev,
                          .steps = S->steps,
                          .rejected = S->rejected,
                          .mg_iterations = S->mg_iterations,
                          .mg_iterations_all = S->mg_iterations_all,
                          .newton_iterations_all = S->newton_iterations_all,
                          .outer_extra = S->outer_extra,
                          .gas_rhs_norm = S->gas_rhs_norm,
                          .solids_volume0 = S->solids_volume0};
  memcpy(c.phase_s, S->phase_s, sizeof c.phase_s);
  memcpy(c.cg_by_phase, S->cg_by_phase, sizeof c.cg_by_phase);
  return c;
}

void vfb_tfm2d_set_note(vfb_tfm2d *S, void (*note)(void *note_ctx, const char *text),
                        void *note_ctx) {
  S->note = note;
  S->note_ctx = note_ctx;
}
void vfb_tfm2d_set_identity(vfb_tfm2d *S, const char *identity) { S->identity = identity; }
