/**
 * # The two-fluid solver (see tfm2d.h for the algorithm)
 */
#include "tfm2d/tfm2d.h"

#include "closures/kinetic_inline.h"

#include "core/constants.h"
#include "core/minmax.h"
#include "core/run.h"
#include "core/status.h"
#include "core/vectorize.h"

#include <gsl/gsl_rng.h>
#include <math.h>
#include <omp.h>

/* loops over fewer cells than this run on one thread (the fork costs more);
   the physics loops do some 100 flops per cell, so they pay from about a
   thousand cells on (the multigrid's sweeps, a few flops per cell, only from
   20,000: multigrid.c) */
#ifndef VFB_OMP_MIN_WORK
#define VFB_OMP_MIN_WORK 1024
#endif
#include <stdlib.h>
#include <string.h>

#define EPS_FLOOR   1e-6 /* solids fraction floor in the face inertia and drag [-] */
#define C_FLOOR     1e-6 /* floor of dp_s/deps_s [Pa] */
#define EPS_NEG_TOL 1e-9 /* most negative eps_s accepted [-] */
#define GAS_CFL     0.3  /* target max |u_g| dt / h (explicit gas advection; rejected above 1.5x) */
#define EPS_DILUTE  1e-5 /* faces with less solids on both sides carry no solids momentum */

/* ------------------------------------------------------------ helpers */
#define AT(f, i, j) (f)[vfb_grid2d_at(&S->g, (i), (j))]

/* The limiters, the TVD face value and the transported face fraction are
 * written without branches (selects, the same values as the branches), so
 * that the face loops that call them vectorize; called with a constant
 * `lim`, the limiter folds to one formula. */
static inline VFB_ALWAYS_INLINE double limiter(vfb_limiter lim, double r) {
  if (lim == VFB_LIMITER_UPWIND) return 0.0;
  if (lim == VFB_LIMITER_VAN_LEER) return (r + fabs(r)) / (1.0 + fabs(r));
  double a = vfb_min(2.0 * r, 1.0), b = vfb_min(r, 2.0); /* Superbee */
  return vfb_max(0.0, vfb_max(a, b));
}

/* TVD face value from upwind-upwind, upwind, downwind cell values (u where
 * the downwind difference is below 1e-14; the division is then by 1, so
 * that the unused branch raises no floating-point exception). */
static inline VFB_ALWAYS_INLINE double tvd_face(vfb_limiter lim, double uu, double u, double d) {
  double den = d - u;
  bool flat = fabs(den) < 1e-14;
  double r = (u - uu) / (flat ? 1.0 : den);
  double v = u + 0.5 * limiter(lim, r) * den;
  return flat ? u : v;
}

/* The transported face fraction: the TVD value upwind of u; below
 * U_BLEND_M_S the two upwind values are blended linearly, so that a face at
 * rest (u = +-0 by round-off, on a symmetry axis) does not pick a side. The
 * flux e u there is below 1e-9 eps_s m/s either way. */
#define U_BLEND_M_S 1e-9
static inline VFB_ALWAYS_INLINE double face_fraction(double u, double e_from_left,
                                                     double e_from_right) {
  double w = 0.5 + 0.5 * u / U_BLEND_M_S;
  double blend = w * e_from_left + (1.0 - w) * e_from_right;
  return u >= U_BLEND_M_S ? e_from_left : u <= -U_BLEND_M_S ? e_from_right : blend;
}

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
static double **state_field(vfb_tfm2d *S, int k, vfb_field_kind *kind) {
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
/* the number of state fields: theta is state only when it has its own equation */
#define NSTATE_ALL (S->P.theta_pde ? 9 : 8)
/* state fields 2 .. 7: the velocities and fluxes, double-buffered (vel_other) */
#define NVEL 6

/* Exchange the velocities and fluxes with their other buffers. */
static void swap_velocities(vfb_tfm2d *S) {
  for (int k = 0; k < NVEL; k++) {
    vfb_field_kind kind;
    double **f = state_field(S, 2 + k, &kind), *t = *f;
    *f = S->vel_other[k];
    S->vel_other[k] = t;
  }
}

/* The other buffers as copies of the state's (at creation and after a
 * checkpoint is read): halo cells that no pass writes stay the same in
 * both. */
static void copy_velocities_to_other(vfb_tfm2d *S) {
  for (int k = 0; k < NVEL; k++) {
    vfb_field_kind kind;
    double *f = *state_field(S, 2 + k, &kind);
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
    state_field(S, k, &kind);
    S->save_n += vfb_grid2d_size(&S->g, kind);
  }
  S->save = malloc(sizeof(double) * (S->save_n > 0 ? S->save_n : 1));
  for (int k = 0; k < NVEL; k++) {
    vfb_field_kind kind;
    state_field(S, 2 + k, &kind);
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
  copy_velocities_to_other(S);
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
  if (!save && S->vel_swapped) swap_velocities(S);
  S->vel_swapped = false;
  size_t size[16], total = 0, o = 0; /* o: the doubles kept in S->save so far */
  double *field[16], *copy[16];
  int nf = 0;
  for (int k = 0; k < NSTATE_ALL; k++) {
    if (k >= 2 && k < 2 + NVEL) continue;
    vfb_field_kind kind;
    field[nf] = *state_field(S, k, &kind);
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

static void save_state(vfb_tfm2d *S) { copy_state(S, true); }
static void restore_state(vfb_tfm2d *S) { copy_state(S, false); }

/* |(a, b)| without hypot's overflow care (velocities are far from overflow;
   hypot costs several times more) */
static inline double fast_hypot(double a, double b) { return sqrt(a * a + b * b); }

/* ------------------------------------------------------------ closures */
/* Strain of a solids velocity field at cell i of a row: tr D, tr(D.D), S:S
 * (u, w: the row's pointers into the x- and z-face fields, s the stride;
 * bottom and top: the row is the first or the last, where du/dz is 0 on the
 * wall, free slip). Written for the closures' vectorized pass. */
static inline VFB_ALWAYS_INLINE void strain_at(const double *u, const double *w, int i, ptrdiff_t s,
                                               double h, bool bottom, bool top, double *tr,
                                               double *tr2, double *sds) {
  double dudx = (u[i + 1] - u[i]) / h;
  double dwdz = (w[i + s] - w[i]) / h;
  /* shear du/dz + dw/dx at the four corners */
  double g = 0;
  for (int a = 0; a <= 1; a++)
    for (int b = 0; b <= 1; b++) {
      const double *uc = u + i + a + b * s, *wc = w + i + a + b * s;
      double dudz = (uc[0] - uc[-s]) / h, dwdx = (wc[0] - wc[-1]) / h;
      dudz = (b == 0 && bottom) || (b == 1 && top) ? 0.0 : dudz; /* free slip */
      g += 0.25 * (dudz + dwdx);
    }
  double dxz = 0.5 * g;
  *tr = dudx + dwdz;
  *tr2 = dudx * dudx + dwdz * dwdz + 2.0 * dxz * dxz;
  *sds = vfb_max(0.0, *tr2 - (*tr) * (*tr) / 3.0);
}

/* the same at cell (i, j) */
static void cell_strain(const vfb_tfm2d *S, const double *u, const double *w, int i, int j,
                        double *tr, double *tr2, double *sds) {
  size_t k = vfb_grid2d_at(&S->g, 0, j);
  strain_at(u + k, w + k, i, S->g.stride, S->P.h, j == 0, j + 1 == S->P.nz, tr, tr2, sds);
}

static inline bool critical_state_model(const vfb_tfm2d_params *P) {
  return P->friction == VFB_FRICTION_SRIVASTAVA || P->friction == VFB_FRICTION_PROPOSED;
}

/* p_f/p_c of a strain part: 0 where the strain dilates past the critical
 * state (X < 0 in Eq. S2) */
static inline double cs_fr_ratio(const vfb_cs_strain *cs) { return cs->x >= 0 ? cs->ratio : 0.0; }

/* p_f/p_c of cell (i, j) for the strain closures() stored. closures()
 * computes it (a power of X, Eq. S2) only where p_c can be positive, eps_s^n
 * > eps_s,minf (below, p_c = 0 for both critical-state models), and leaves
 * NaN elsewhere: half the cells of a bubbling bed. Where a Newton iterate or
 * a check needs it there after all (a cell that crossed eps_s,minf in the
 * step), it is computed here from the same stored strain: the same number.
 * With the Theta equation closures() computes it everywhere, since Theta is
 * updated after the eps_s update. */
static inline double fr_ratio_at(const vfb_tfm2d *S, int i, int j) {
  double r = AT(S->fr_ratio, i, j);
  if (!isnan(r)) return r;
  vfb_cs_strain cs;
  vfb_critical_state_strain_n(&S->P.fric, 1, &AT(S->sds, i, j), &AT(S->divu, i, j),
                              &AT(S->theta, i, j), &cs);
  return cs_fr_ratio(&cs);
}

/* The frictional part of p_s and dp_s/deps_s of cell (i, j) at a packing
 * eps, added to the kinetic pk and dpk given (and mu_f where asked for), with
 * the strain that closures() stored for the cell. The critical-state models
 * take p_c and dp_c/deps_s at eps from row_critical_pressure and use the
 * stored p_f/p_c (fr_ratio): the same numbers as the whole model, without
 * its powers in the Newton loop; closures() passes the strain part cs it
 * computed, from which mu_f follows. The other models ignore p_c, dp_c. */
static inline void cell_friction(const vfb_tfm2d *S, int i, int j, double eps,
                                 const vfb_cs_strain *cs, double p_c, double dp_c, double pk,
                                 double dpk, double *ps, double *c, double *mu_f) {
  const vfb_tfm2d_params *P = &S->P;
  if (critical_state_model(P)) {
    double r = p_c > 0 ? fr_ratio_at(S, i, j) : 0.0; /* p_f = 0 where p_c = 0 */
    *ps = pk + p_c * r;
    *c = vfb_max(dpk + dp_c * r, C_FLOOR);
    if (mu_f) *mu_f = vfb_friction_critical_state_at(p_c, dp_c, cs).mu_f;
    return;
  }
  vfb_strain st = {AT(S->sds, i, j), AT(S->divu, i, j), AT(S->theta, i, j)};
  vfb_friction_out fo = vfb_friction(P->friction, &P->fric, eps, &st);
  *ps = pk + fo.p_f;
  *c = vfb_max(dpk + fo.dp_f_deps, C_FLOOR);
  if (mu_f) *mu_f = fo.mu_f;
}

static double face_beta(const vfb_tfm2d *S, double eps_f, double slip);
/* the drag and the critical-state closures of a row in blocks of this many
 * values (vfb_drag_beta_n, vfb_critical_state_strain_n, vfb_p_c_proposed_n:
 * libmvec's pow and atan) */
enum { DRAG_BLOCK = 64 };

/* p_c and dp_c/deps_s of the critical-state models for the n <= DRAG_BLOCK
 * cells i0 .. i0+n-1 of row j at the packings eps (the proposed model's row
 * version: its arctangents through libmvec), gamma_dot = sqrt(2 S:S) of the
 * strain closures() stored */
static void row_critical_pressure(const vfb_tfm2d *S, int j, int i0, int n, const double *eps,
                                  double *pc, double *dpc) {
  const vfb_tfm2d_params *P = &S->P;
  const double *sds = S->sds + vfb_grid2d_at(&S->g, i0, j);
  double gamma_dot[DRAG_BLOCK];
  VFB_SIMD
  for (int b = 0; b < n; b++) gamma_dot[b] = sqrt(2.0 * vfb_max(sds[b], 0.0));
  if (P->friction == VFB_FRICTION_PROPOSED) {
    vfb_p_c_proposed_n(&P->fric, n, eps, gamma_dot, pc, dpc);
  } else {
    for (int b = 0; b < n; b++)
      pc[b] = vfb_critical_pressure(P->friction, &P->fric, eps[b], gamma_dot[b], &dpc[b]);
  }
}
/* the gas fraction the drag sees at a face or cell of solids fraction eps_f */
static inline VFB_ALWAYS_INLINE double face_eps_g(double eps_f) {
  return 1.0 - vfb_max(eps_f, EPS_FLOOR);
}

/* The closures of row j in three passes: the strain, Theta, the kinetic
 * pressure and bulk viscosity and the cell slip; the friction and the drag
 * (in blocks of DRAG_BLOCK cells: their powers and arctangents through
 * libmvec, then cell by cell); the shear viscosity. With
 * Carnahan-Starling's g0 (`cs`, the default) the first and the last pass
 * are pure arithmetic (kinetic_inline.h) and vectorize; with Ma-Ahmadi's
 * (a power) they call the library. Scratch: p_kin and its slope in ps and
 * cps, mu_f in mu, the slip and then beta in row j of buf_f2 (free until
 * the predictor). Each value is the one the per-cell code computed before
 * (src/tfm2d/README.md, "Design decisions"). */
static inline VFB_ALWAYS_INLINE void closures_row_rdf(vfb_tfm2d *S, int j, bool cs, bool pde) {
  const vfb_tfm2d_params *P = &S->P;
  const vfb_kinetic_params *kin = &P->kin;
  int nx = P->nx, nz = P->nz;
  const ptrdiff_t s = S->g.stride;
  const size_t k = vfb_grid2d_at(&S->g, 0, j);
  const double h = P->h, theta_max = P->theta_max, mu_s_max = P->mu_s_max;
  const bool bottom = j == 0, top = j + 1 == nz;
  const double *eps = S->eps + k, *us = S->us + k, *ws = S->ws + k, *ug = S->ug + k;
  const double *wg = S->wg + k;
  double *theta = S->theta + k, *sds_ = S->sds + k, *divu = S->divu + k, *ps = S->ps + k;
  double *cps = S->cps + k, *lam_ = S->lam + k, *mu = S->mu + k;
  double *slip_beta = S->buf_f2 + (size_t)j * (size_t)nx;
  VFB_SIMD
  for (int i = 0; i < nx; i++) {
    double e = eps[i];
    double tr, tr2, sds; /* the strain of u_s^n */
    strain_at(us, ws, i, s, h, bottom, top, &tr, &tr2, &sds);
    double g0 = cs ? vfb_g0_cs_inline(e) : 0.0;
    double th;
    if (pde) {
      th = theta[i]; /* Theta^n of its own equation (>= 0, capped there) */
    } else {
      /* 0 at eps_s <= VFB_EPS_S_TINY */
      th = cs ? vfb_theta_algebraic_g0(kin, e, tr, tr2, g0) : vfb_theta_algebraic(kin, e, tr, tr2);
      th = th >= 0 ? th : 0.0;
      th = th > theta_max ? theta_max : th;
    }
    theta[i] = th;
    sds_[i] = sds;
    divu[i] = tr;
    double dpk;
    ps[i] = cs ? vfb_lun_pressure_slope_g0(kin, e, th, g0, vfb_dg0_cs_inline(e), &dpk)
               : vfb_lun_pressure_slope(kin, e, th, &dpk);
    cps[i] = dpk;
    /* 0 without kinetic stress */
    double lam =
        cs ? vfb_lun_bulk_viscosity_g0(kin, e, th, g0) : vfb_lun_bulk_viscosity(kin, e, th);
    lam_[i] = vfb_min(lam, mu_s_max);
    /* the slip from the cell-centred velocities (the drag that damps the
       dilute viscosity, MFiX SWITCH = 1, and Theta's) */
    double su = 0.5 * (ug[i] + ug[i + 1] - us[i] - us[i + 1]);
    double sw = 0.5 * (wg[i] + wg[i + s] - ws[i] - ws[i + s]);
    slip_beta[i] = fast_hypot(su, sw);
  }
  const bool cs_model = critical_state_model(P);
  for (int i0 = 0; i0 < nx; i0 += DRAG_BLOCK) {
    int m = nx - i0 < DRAG_BLOCK ? nx - i0 : DRAG_BLOCK;
    /* the strain part of the critical-state models (a power of X) and the
       cell drag (Wen-Yu's powers) of the block, with libmvec's pow */
    vfb_cs_strain cstr_b[DRAG_BLOCK];
    double eg[DRAG_BLOCK], beta_b[DRAG_BLOCK], pc_b[DRAG_BLOCK], dpc_b[DRAG_BLOCK];
    if (cs_model)
      row_critical_pressure(S, j, i0, m, eps + i0, pc_b, dpc_b);
    else
      for (int b = 0; b < m; b++) pc_b[b] = dpc_b[b] = 0.0; /* unused */
    int at[DRAG_BLOCK] = {0}, nc = 0; /* the cells whose p_c can be positive, gathered */
    if (cs_model) {
      double sds_c[DRAG_BLOCK], div_c[DRAG_BLOCK], th_c[DRAG_BLOCK];
      for (int b = 0; b < m; b++)
        if (eps[i0 + b] > P->fric.eps_s_minf || pde) {
          at[b] = nc;
          sds_c[nc] = sds_[i0 + b], div_c[nc] = divu[i0 + b], th_c[nc] = theta[i0 + b];
          nc++;
        }
      vfb_critical_state_strain_n(&P->fric, nc, sds_c, div_c, th_c, cstr_b);
    }
    VFB_SIMD
    for (int b = 0; b < m; b++) eg[b] = face_eps_g(eps[i0 + b]);
    vfb_drag_beta_n(P->drag, &P->dragp, m, eg, slip_beta + i0, beta_b);
    if (cs_model) {
      /* cell_friction and vfb_friction_critical_state_at for the
         critical-state models, in vector loops: the strain part of each
         counted cell gathered into arrays (a zero strain elsewhere), then
         p_s, its slope and mu_f as selects and masks: the same numbers.
         A cell not counted has eps_s^n <= eps_s,minf, where both models'
         p_c is 0 (p_f = 0, mu_f = 0): its zero strain is never used. */
      double x_b[DRAG_BLOCK], ratio_b[DRAG_BLOCK], n_b[DRAG_BLOCK], zeta_b[DRAG_BLOCK];
      double sin_b[DRAG_BLOCK], open_b[DRAG_BLOCK], counted_b[DRAG_BLOCK];
      for (int b = 0; b < m; b++) {
        bool counted = eps[i0 + b] > P->fric.eps_s_minf || pde;
        vfb_cs_strain c0 = {0}, c = counted ? cstr_b[at[b]] : c0;
        x_b[b] = c.x, ratio_b[b] = c.ratio, n_b[b] = c.n, zeta_b[b] = c.zeta;
        sin_b[b] = c.sin_phi, open_b[b] = c.capped ? 0.0 : 1.0;
        counted_b[b] = counted ? 1.0 : 0.0;
      }
      double *fr_row = S->fr_ratio + k, *ps_n = S->ps_n + k, *beta_c = S->beta_c + k;
      VFB_SIMD
      for (int b = 0; b < m; b++) {
        int i = i0 + b;
        double e = eps[i], th = theta[i], x = x_b[b];
        double stored = x >= 0 ? ratio_b[b] : 0.0;
        fr_row[i] = counted_b[b] > 0 ? stored : NAN; /* NaN: fr_ratio_at if needed */
        double p_c = pc_b[b], dp_c = dpc_b[b];
        double r = p_c > 0 ? stored : 0.0; /* p_f = 0 where p_c = 0 */
        double p_s = ps[i] + p_c * r;
        double c = vfb_max(cps[i] + dp_c * r, C_FLOOR);
        /* mu_f where p_c > 0 and X >= 0, not capped (else 0); the
           denominator 1 elsewhere (zeta = 0 in a zero strain) */
        double on = p_c > 0 && x >= 0 ? 1.0 : 0.0;
        double p_f = p_c * ratio_b[b];
        double den = 2.0 * zeta_b[b] * on + (1.0 - on);
        double mu_f = M_SQRT2 * p_f * sin_b[b] * (n_b[b] - (n_b[b] - 1.0) * x) / den;
        mu_f = on * open_b[b] > 0 ? mu_f : 0.0;
        mu_f = mu_f < 0 ? 0.0 : mu_f;
        ps[i] = p_s;
        ps_n[i] = p_s;
        cps[i] = c;
        mu[i] = mu_f;
        bool drag = e > VFB_EPS_S_TINY && (pde || th > 0);
        double beta = drag ? beta_b[b] : 0.0;
        if (pde) beta_c[i] = beta; /* the cell drag coefficient for the damping of Theta */
        slip_beta[i] = beta;
      }
      continue;
    }
    /* the other models (Schaeffer), cell by cell */
    for (int b = 0; b < m; b++) {
      int i = i0 + b;
      double e = eps[i], th = theta[i];
      vfb_cs_strain cstr = {0}; /* unused by these models */
      double p_s, c, mu_f;
      cell_friction(S, i, j, e, &cstr, pc_b[b], dpc_b[b], ps[i], cps[i], &p_s, &c, &mu_f);
      ps[i] = p_s;
      AT(S->ps_n, i, j) = p_s;
      cps[i] = c;
      mu[i] = mu_f;
      bool drag = e > VFB_EPS_S_TINY && (pde || th > 0);
      double beta = drag ? beta_b[b] : 0.0;
      if (pde) AT(S->beta_c, i, j) = beta; /* the cell drag coefficient for the damping of Theta */
      slip_beta[i] = beta;
    }
  }
  VFB_SIMD
  for (int i = 0; i < nx; i++) {
    double e = eps[i], th = theta[i];
    double mu_k = cs ? vfb_lun_shear_viscosity_g0(kin, e, th, slip_beta[i], vfb_g0_cs_inline(e))
                     : vfb_lun_shear_viscosity(kin, e, th, slip_beta[i]);
    mu[i] = vfb_min(mu_k + mu[i], mu_s_max);
  }
}

static void closures_row(vfb_tfm2d *S, int j) {
  bool cs = S->P.kin.rdf == VFB_RDF_CARNAHAN_STARLING;
  if (S->P.theta_pde)
    cs ? closures_row_rdf(S, j, true, true) : closures_row_rdf(S, j, false, true);
  else
    cs ? closures_row_rdf(S, j, true, false) : closures_row_rdf(S, j, false, false);
}

/* The Johnson-Jackson wall of row j (tfm2d.wall_friction = johnson_jackson,
 * MFiX bc_jj_ps = 1 as calc_grbdry.f applies it, docs/closures.md section
 * 5b): per cell the frictional normal stress on the walls, sigma_f = p_c of
 * the critical-state models at the cell's strain (the authors' MFiX put the
 * proposed p_c there), Schaeffer's p_f, 0 without friction; and the
 * collisional coefficient F2 = (pi sqrt3 / 6) phi' rho_s (eps_s /
 * eps_s,max) g0 sqrt(Theta), whose wall shear stress is F2 u_s. */
static void jj_wall_row(vfb_tfm2d *S, int j) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx;
  const size_t k = vfb_grid2d_at(&S->g, 0, j);
  const double *eps = S->eps + k, *theta = S->theta + k;
  double *sn = S->wall_sn + k, *kc = S->wall_kc + k;
  const double c2 = M_PI * sqrt(3.0) / 6.0 * P->specularity * P->rho_s / P->fric.eps_s_max;
  for (int i0 = 0; i0 < nx; i0 += DRAG_BLOCK) {
    int m = nx - i0 < DRAG_BLOCK ? nx - i0 : DRAG_BLOCK;
    double e_b[DRAG_BLOCK], pc_b[DRAG_BLOCK], dpc_b[DRAG_BLOCK];
    for (int b = 0; b < m; b++) e_b[b] = vfb_min(vfb_max(eps[i0 + b], 0.0), 1.0);
    if (critical_state_model(P)) {
      row_critical_pressure(S, j, i0, m, e_b, pc_b, dpc_b);
    } else {
      for (int b = 0; b < m; b++) {
        int i = i0 + b;
        vfb_strain st = {AT(S->sds, i, j), AT(S->divu, i, j), theta[i]};
        pc_b[b] = P->friction == VFB_FRICTION_NONE
                      ? 0.0
                      : vfb_friction(P->friction, &P->fric, e_b[b], &st).p_f;
      }
    }
    for (int b = 0; b < m; b++) {
      int i = i0 + b;
      double e = e_b[b];
      sn[i] = vfb_max(pc_b[b], 0.0);
      kc[i] = e > VFB_EPS_S_TINY
                  ? c2 * e * vfb_g0(P->kin.rdf, vfb_min(e, P->fric.eps_s_max - 1e-6)) *
                        sqrt(vfb_max(theta[i], 0.0))
                  : 0.0;
    }
  }
}

static void closures(vfb_tfm2d *S) {
  const vfb_tfm2d_params *P = &S->P;
  int nz = P->nz;
  /* contiguous halves, as the loops that wrote the velocities: in chunks
     of 4 rows (round robin), which balanced the dilute rows' powers, half
     of each thread's rows came from the other core's cache: at 1 mm the
     closures took 0.70-1.07 s against 0.66-0.79 s in halves over the same
     677 tries (four interleaved pairs; src/tfm2d/README.md) */
#pragma omp parallel for schedule(static) if (nz * P->nx > VFB_OMP_MIN_WORK)
  for (int j = 0; j < nz; j++) closures_row(S, j);
  if (P->wall_jj) {
#pragma omp parallel for schedule(static) if (nz * P->nx > VFB_OMP_MIN_WORK)
    for (int j = 0; j < nz; j++) jj_wall_row(S, j);
    vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->wall_sn, VFB_HALO_EVEN, VFB_HALO_EVEN);
    vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->wall_kc, VFB_HALO_EVEN, VFB_HALO_EVEN);
  }
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->ps, VFB_HALO_EVEN, VFB_HALO_EVEN);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->ps_n, VFB_HALO_EVEN, VFB_HALO_EVEN);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->cps, VFB_HALO_EVEN, VFB_HALO_EVEN);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->mu, VFB_HALO_EVEN, VFB_HALO_EVEN);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->lam, VFB_HALO_EVEN, VFB_HALO_EVEN);
}

/* corner viscosity at (x_i, z_j): mean of the four cells around it */
static inline VFB_ALWAYS_INLINE double mu_corner(const vfb_tfm2d *S, int i, int j) {
  return 0.25 *
         (AT(S->mu, i - 1, j - 1) + AT(S->mu, i, j - 1) + AT(S->mu, i - 1, j) + AT(S->mu, i, j));
}
/* normal-stress coefficient 2 mu + lambda' = 4/3 mu + lambda_b at a cell */
static inline VFB_ALWAYS_INLINE double k_normal(const vfb_tfm2d *S, int i, int j) {
  return 4.0 / 3.0 * AT(S->mu, i, j) + AT(S->lam, i, j);
}
static inline VFB_ALWAYS_INLINE double lam_prime(const vfb_tfm2d *S, int i, int j) {
  return AT(S->lam, i, j) - 2.0 / 3.0 * AT(S->mu, i, j);
}

/* Solids viscous force per volume on x-face (i, j) and z-face (i, j) of (u, w):
 * div of tau = 2 mu D + (lambda_b - 2/3 mu) tr D I, all derivatives of (u,
 * w) (the explicit form, tfm2d.implicit_viscous = false). The implicit form
 * splits it: the predictor's row kernels take the cross derivatives of u_s^n
 * (pred_x_row, pred_z_row), the face systems' the normal and shear
 * derivatives of the face's own component of u_s* (face_x_row, face_z_row). */
static inline VFB_ALWAYS_INLINE double visc_x(const vfb_tfm2d *S, const double *u, const double *w,
                                              int i, int j) {
  double h = S->P.h;
  double txx[2], txz[2];
  for (int a = 0; a < 2; a++) {
    int c = i - 1 + a;
    double dudx = (AT(u, c + 1, j) - AT(u, c, j)) / h, dwdz = (AT(w, c, j + 1) - AT(w, c, j)) / h;
    txx[a] = k_normal(S, c, j) * dudx + lam_prime(S, c, j) * dwdz;
  }
  for (int b = 0; b < 2; b++) {
    int cj = j + b;
    if (cj == 0 || cj == S->P.nz) {
      txz[b] = 0.0;
      continue;
    }
    double dudz = (AT(u, i, cj) - AT(u, i, cj - 1)) / h,
           dwdx = (AT(w, i, cj) - AT(w, i - 1, cj)) / h;
    txz[b] = mu_corner(S, i, cj) * (dudz + dwdx);
  }
  return (txx[1] - txx[0]) / h + (txz[1] - txz[0]) / h;
}
static inline VFB_ALWAYS_INLINE double visc_z(const vfb_tfm2d *S, const double *u, const double *w,
                                              int i, int j) {
  double h = S->P.h;
  double tzz[2], txz[2];
  for (int b = 0; b < 2; b++) {
    int c = j - 1 + b;
    double dudx = (AT(u, i + 1, c) - AT(u, i, c)) / h, dwdz = (AT(w, i, c + 1) - AT(w, i, c)) / h;
    tzz[b] = k_normal(S, i, c) * dwdz + lam_prime(S, i, c) * dudx;
  }
  for (int a = 0; a < 2; a++) {
    int ci = i + a;
    double dudz = (AT(u, ci, j) - AT(u, ci, j - 1)) / h,
           dwdx = (AT(w, ci, j) - AT(w, ci - 1, j)) / h;
    txz[a] = mu_corner(S, ci, j) * (dudz + dwdx);
  }
  return (tzz[1] - tzz[0]) / h + (txz[1] - txz[0]) / h;
}

/* face drag coefficient from the face packing and the slip (the outlet
 * faces; the rows of faces and cells take vfb_drag_beta_n, face_eps_g) */
static double face_beta(const vfb_tfm2d *S, double eps_f, double slip) {
  return vfb_drag_beta(S->P.drag, &S->P.dragp, face_eps_g(eps_f), slip);
}

/* Depth-averaged Coulomb friction of the front/back walls (tfm2d.h): the
 * implicit coefficient k_w = 2 tan(phi_w) p_s / (D max(|u_s|, u_reg)) of a
 * face with normal solids stress ps_face and solids speed `speed`. */
static inline double wall_coef(const vfb_tfm2d_params *P, double ps_face, double speed) {
  return 2.0 * P->tan_phi_w * vfb_max(ps_face, 0.0) / (P->depth * vfb_max(speed, P->wall_slip));
}
/* Johnson-Jackson's (jj_wall_row): 2 (F2 + tan(phi_w) sigma_f / max(|u_s|,
 * u_reg)) / D, with F2 and sigma_f the means of the face's two cells */
static inline double wall_coef_jj(const vfb_tfm2d_params *P, double kc_face, double sn_face,
                                  double speed) {
  return wall_coef(P, sn_face, speed) + 2.0 * kc_face / P->depth;
}
/* the gas's: plane Poiseuille flow in a gap D, eps_g 12 mu_g / D^2 */
static inline double wall_coef_gas(const vfb_tfm2d_params *P, double eps_g) {
  return P->wall_gas_friction ? eps_g * 12.0 * P->mu_g / (P->depth * P->depth) : 0.0;
}

static void fill_velocity_halos(vfb_tfm2d *S) {
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_XFACE, S->us, VFB_HALO_EVEN, VFB_HALO_EVEN);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_XFACE, S->ug, VFB_HALO_EVEN, VFB_HALO_EVEN);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_ZFACE, S->ws, VFB_HALO_WALL, VFB_HALO_WALL);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_ZFACE, S->wg, VFB_HALO_WALL, VFB_HALO_WALL);
}

/* ------------------------------------------------------------ one try */
typedef struct {
  double g, U, dt;
  int fail_i, fail_j;
  const char *fail_var;
} step_ctx;

/* One multigrid-CG solve of mg with right-hand side f; the CG iterations are
 * added to *iterations (not to S: the predictor runs two solves at once). */
static int mg_solve_setup(const vfb_tfm2d *S, vfb_mg *mg, const char *what, const double *f,
                          double *x, double rtol, long *iterations, double *fnorm, bool diag_only) {
  vfb_mg_report rep = {0, 0, 0, 0};
  VFB_TRY(diag_only ? vfb_mg_setup_diag(mg) : vfb_mg_setup(mg));
  int st = vfb_mg_solve(mg, f, x, rtol, 0.0, S->P.mg_max_iter, &rep);
  *iterations += rep.iterations;
  if (fnorm) *fnorm = rep.fnorm;
  if (st) {
    char msg[300];
    snprintf(msg, sizeof msg, "%s solve: %s", what, vfb_last_error());
    vfb_error_set("%s", msg);
  }
  return st;
}

static int mg_solve_f(const vfb_tfm2d *S, vfb_mg *mg, const char *what, const double *f, double *x,
                      double rtol, long *iterations, double *fnorm) {
  return mg_solve_setup(S, mg, what, f, x, rtol, iterations, fnorm, false);
}

static int mg_solve(vfb_tfm2d *S, vfb_mg *mg, const char *what, double *x, double rtol) {
  return mg_solve_f(S, mg, what, S->buf_f, x, rtol, &S->mg_iterations, NULL);
}

/* The predictor's x-face rows (i-1, j | i, j) and z-face rows (i, j-1 |
 * i, j), written for the vectorizer: row pointers (k the row's first cell,
 * neighbours at +-1 and +-s), no calls but inlined helpers, and the flags of
 * the scene (implicit viscous terms, wall friction) as constants of each
 * instance. The drag takes a pass of its own over the row first, in blocks
 * (vfb_drag_beta_n: Wen-Yu's powers through libmvec). Each other value is
 * the one the per-face code computed before (src/tfm2d/README.md,
 * "Design decisions"). */
static inline VFB_ALWAYS_INLINE void pred_x_row(vfb_tfm2d *S, const step_ctx *C, int j,
                                                bool implicit, bool wall) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx, nz = P->nz;
  const ptrdiff_t s = S->g.stride;
  const size_t k = vfb_grid2d_at(&S->g, 0, j), q = (size_t)j * (size_t)nx;
  const double h = P->h, h2 = h * h, dt = C->dt, rho_s = P->rho_s;
  const double *eps = S->eps + k, *us_ = S->us + k, *ug_ = S->ug + k, *ws_ = S->ws + k;
  const double *wg_ = S->wg + k, *p = S->p + k, *ps = S->ps + k, *mu = S->mu + k;
  const double *lam = S->lam + k;
  double *xB = S->xB + k, *xA = S->xA + k, *xVc = S->xVc + k, *xW = S->xW + k;
  const bool jj = P->wall_jj;
  const double *sn = S->wall_sn + k, *kc = S->wall_kc + k;
  double *bf = S->buf_f + q, *bx = S->buf_x + q;
  double *tx = vfb_mg_tx(S->mg_u) + q, *tz = vfb_mg_tz(S->mg_u) + q;
  double *dg = vfb_mg_diag(S->mg_u) + q;
  for (int i0 = 0; i0 < nx; i0 += DRAG_BLOCK) {
    int m = nx - i0 < DRAG_BLOCK ? nx - i0 : DRAG_BLOCK;
    double eg[DRAG_BLOCK], slip[DRAG_BLOCK];
    VFB_SIMD
    for (int b = 0; b < m; b++) {
      int i = i0 + b;
      double ea = 0.5 * (eps[i - 1] + eps[i]), dus = ug_[i] - us_[i];
      double dw = 0.25 * (wg_[i - 1] + wg_[i] + wg_[i - 1 + s] + wg_[i + s]) -
                  0.25 * (ws_[i - 1] + ws_[i] + ws_[i - 1 + s] + ws_[i + s]);
      eg[b] = face_eps_g(ea);
      slip[b] = sqrt(dus * dus + dw * dw);
    }
    vfb_drag_beta_n(P->drag, &P->dragp, m, eg, slip, xB + i0);
  }
  const bool bottom = j == 0, top = j + 1 == nz;
  VFB_SIMD
  for (int i = 0; i < nx; i++) {
    double ea = 0.5 * (eps[i - 1] + eps[i]);
    double a_s = vfb_max(ea, EPS_FLOOR) * rho_s / dt;
    double us = us_[i], ug = ug_[i], beta = xB[i];
    /* the solids advection term (upwind, adv_x), kept for the face systems */
    double wv = 0.25 * (ws_[i - 1] + ws_[i] + ws_[i - 1 + s] + ws_[i + s]);
    double dqx = us > 0 ? us - us_[i - 1] : us_[i + 1] - us;
    double dqz = wv > 0 ? us - us_[i - s] : us_[i + s] - us;
    double adv = vfb_max(ea, EPS_FLOOR) * rho_s * ((us * dqx + wv * dqz) / h);
    xA[i] = adv;
    double rhs = a_s * us + beta * ug - adv - ea * (p[i] - p[i - 1]) / h - (ps[i] - ps[i - 1]) / h;
    if (implicit) {
      /* visc_x part 1: the cross derivatives of u_s^n, explicit */
      double txx0 =
          0.0 + (lam[i - 1] - 2.0 / 3.0 * mu[i - 1]) * ((ws_[i - 1 + s] - ws_[i - 1]) / h);
      double txx1 = 0.0 + (lam[i] - 2.0 / 3.0 * mu[i]) * ((ws_[i + s] - ws_[i]) / h);
      double mc0 = 0.25 * (mu[i - 1 - s] + mu[i - s] + mu[i - 1] + mu[i]);
      double mc1 = 0.25 * (mu[i - 1] + mu[i] + mu[i - 1 + s] + mu[i + s]);
      double txz0 = bottom ? 0.0 : mc0 * (0.0 + (ws_[i] - ws_[i - 1]) / h);
      double txz1 = top ? 0.0 : mc1 * (0.0 + (ws_[i + s] - ws_[i - 1 + s]) / h);
      double vc = (txx1 - txx0) / h + (txz1 - txz0) / h;
      xVc[i] = vc;
      rhs += vc;
      tx[i] = 4.0 / 3.0 * mu[i - 1] + lam[i - 1]; /* k_normal(i - 1, j) */
      tz[i] = bottom ? 0.0 : mc0;                 /* mu_corner(i, j) */
    } else {
      rhs += visc_x(S, S->us, S->ws, i, j);
      tx[i] = 0;
      tz[i] = 0;
    }
    dg[i] = (a_s + beta) * h2;
    if (wall) {
      double kw = jj ? wall_coef_jj(P, 0.5 * (kc[i - 1] + kc[i]), 0.5 * (sn[i - 1] + sn[i]),
                                    fast_hypot(us, wv))
                     : wall_coef(P, 0.5 * (ps[i - 1] + ps[i]), fast_hypot(us, wv));
      xW[i] = kw;
      dg[i] += kw * h2;
    }
    bool dilute = (eps[i - 1] < EPS_DILUTE) & (eps[i] < EPS_DILUTE);
    bf[i] = dilute ? 0.0 : rhs * h2;
    bx[i] = dilute ? 0.0 : us;
  }
}

static inline VFB_ALWAYS_INLINE void pred_z_row(vfb_tfm2d *S, const step_ctx *C, int j,
                                                bool implicit, bool wall) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx;
  const ptrdiff_t s = S->g.stride;
  /* interior z-faces j = 1 .. nz-1 -> rows 0 .. nz-2 of the solve */
  const size_t k = vfb_grid2d_at(&S->g, 0, j), q = (size_t)(j - 1) * (size_t)nx;
  const double h = P->h, h2 = h * h, dt = C->dt, rho_s = P->rho_s, g = C->g;
  const double *eps = S->eps + k, *us_ = S->us + k, *ug_ = S->ug + k, *ws_ = S->ws + k;
  const double *wg_ = S->wg + k, *p = S->p + k, *ps = S->ps + k, *mu = S->mu + k;
  const double *lam = S->lam + k;
  double *zB = S->zB + k, *zA = S->zA + k, *zVc = S->zVc + k, *zW = S->zW + k;
  const bool jj = P->wall_jj;
  const double *sn = S->wall_sn + k, *kc = S->wall_kc + k;
  double *bf = S->buf_f2 + q, *bx = S->buf_x2 + q;
  double *tx = vfb_mg_tx(S->mg_w) + q, *tz = vfb_mg_tz(S->mg_w) + q;
  double *dg = vfb_mg_diag(S->mg_w) + q;
  for (int i0 = 0; i0 < nx; i0 += DRAG_BLOCK) {
    int m = nx - i0 < DRAG_BLOCK ? nx - i0 : DRAG_BLOCK;
    double eg[DRAG_BLOCK], slip[DRAG_BLOCK];
    VFB_SIMD
    for (int b = 0; b < m; b++) {
      int i = i0 + b;
      double ea = 0.5 * (eps[i - s] + eps[i]), dws = wg_[i] - ws_[i];
      double du = 0.25 * (ug_[i - s] + ug_[i + 1 - s] + ug_[i] + ug_[i + 1]) -
                  0.25 * (us_[i - s] + us_[i + 1 - s] + us_[i] + us_[i + 1]);
      eg[b] = face_eps_g(ea);
      slip[b] = sqrt(dws * dws + du * du);
    }
    vfb_drag_beta_n(P->drag, &P->dragp, m, eg, slip, zB + i0);
  }
  VFB_SIMD
  for (int i = 0; i < nx; i++) {
    double ea = 0.5 * (eps[i - s] + eps[i]);
    double a_s = vfb_max(ea, EPS_FLOOR) * rho_s / dt;
    double ws = ws_[i], wg = wg_[i], beta = zB[i];
    /* the solids advection term (upwind, adv_z), kept for the face systems */
    double uv = 0.25 * (us_[i - s] + us_[i + 1 - s] + us_[i] + us_[i + 1]);
    double dqx = uv > 0 ? ws - ws_[i - 1] : ws_[i + 1] - ws;
    double dqz = ws > 0 ? ws - ws_[i - s] : ws_[i + s] - ws;
    double adv = vfb_max(ea, EPS_FLOOR) * rho_s * ((uv * dqx + ws * dqz) / h);
    zA[i] = adv;
    double rhs = a_s * ws + beta * wg - adv - ea * (p[i] - p[i - s]) / h - (ps[i] - ps[i - s]) / h -
                 ea * rho_s * g;
    if (implicit) {
      /* visc_z part 1: the cross derivatives of u_s^n, explicit */
      double tzz0 =
          0.0 + (lam[i - s] - 2.0 / 3.0 * mu[i - s]) * ((us_[i + 1 - s] - us_[i - s]) / h);
      double tzz1 = 0.0 + (lam[i] - 2.0 / 3.0 * mu[i]) * ((us_[i + 1] - us_[i]) / h);
      double mc0 = 0.25 * (mu[i - 1 - s] + mu[i - s] + mu[i - 1] + mu[i]);
      double mc1 = 0.25 * (mu[i - s] + mu[i + 1 - s] + mu[i] + mu[i + 1]);
      double txz0 = mc0 * ((us_[i] - us_[i - s]) / h + 0.0);
      double txz1 = mc1 * ((us_[i + 1] - us_[i + 1 - s]) / h + 0.0);
      double vc = (tzz1 - tzz0) / h + (txz1 - txz0) / h;
      zVc[i] = vc;
      rhs += vc;
      tx[i] = mc0;                                /* mu_corner(i, j) */
      tz[i] = 4.0 / 3.0 * mu[i - s] + lam[i - s]; /* k_normal(i, j - 1) */
    } else {
      rhs += visc_z(S, S->us, S->ws, i, j);
      tx[i] = 0;
      tz[i] = 0;
    }
    dg[i] = (a_s + beta) * h2;
    if (wall) {
      double kw = jj ? wall_coef_jj(P, 0.5 * (kc[i - s] + kc[i]), 0.5 * (sn[i - s] + sn[i]),
                                    fast_hypot(ws, uv))
                     : wall_coef(P, 0.5 * (ps[i - s] + ps[i]), fast_hypot(ws, uv));
      zW[i] = kw;
      dg[i] += kw * h2;
    }
    bool dilute = (eps[i - s] < EPS_DILUTE) & (eps[i] < EPS_DILUTE);
    bf[i] = dilute ? 0.0 : rhs * h2;
    bx[i] = dilute ? 0.0 : ws;
  }
}

/* one instance of a row kernel per combination of the scene's flags */
#define VFB_FLAG_DISPATCH(call, implicit, wall)                                                    \
  do {                                                                                             \
    if ((implicit) && !(wall))                                                                     \
      call(true, false);                                                                           \
    else if (implicit)                                                                             \
      call(true, true);                                                                            \
    else if (!(wall))                                                                              \
      call(false, false);                                                                          \
    else                                                                                           \
      call(false, true);                                                                           \
  } while (0)

/* The x-momentum system of the predictor: its rows, then the top row's
   tz (no face above). */
static void predictor_x_system(vfb_tfm2d *S, const step_ctx *C) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx, nz = P->nz;
  bool implicit = P->implicit_viscous, wall = P->wall_friction;
  for (int j = 0; j < nz; j++) {
#define PRED_X(a, b) pred_x_row(S, C, j, a, b)
    VFB_FLAG_DISPATCH(PRED_X, implicit, wall);
#undef PRED_X
  }
  double *tz = vfb_mg_tz(S->mg_u);
  for (int i = 0; i < nx; i++) tz[nz * nx + i] = 0.0;
}

/* The z-momentum system of the predictor: the interior z-faces' rows, then
   the top wall (w = 0 at face nz), a Dirichlet neighbour of the last
   interior row: its conductance goes on that row's diagonal; the dummy row
   nz - 1 is decoupled (x = 0 exactly). */
static void predictor_z_system(vfb_tfm2d *S, const step_ctx *C) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx, nz = P->nz;
  bool implicit = P->implicit_viscous, wall = P->wall_friction;
  for (int j = 1; j < nz; j++) {
#define PRED_Z(a, b) pred_z_row(S, C, j, a, b)
    VFB_FLAG_DISPATCH(PRED_Z, implicit, wall);
#undef PRED_Z
  }
  double *tz = vfb_mg_tz(S->mg_w), *dg = vfb_mg_diag(S->mg_w);
  for (int i = 0; i < nx; i++) {
    dg[(nz - 2) * nx + i] += implicit ? k_normal(S, i, nz - 1) : 0.0;
    tz[(nz - 1) * nx + i] = 0.0;
    tz[nz * nx + i] = 0.0;
    dg[(nz - 1) * nx + i] = 1.0;
    S->buf_f2[(nz - 1) * nx + i] = 0.0;
    S->buf_x2[(nz - 1) * nx + i] = 0.0;
  }
}

/* Predictor u_s*, w_s* (implicit viscous, implicit drag to u_g^n). The x
 * and z systems are independent: on two threads each thread assembles one
 * and solves it (the solve then runs on that thread, its Gauss-Seidel
 * colours in one pass), so that a solve reads the rows its own thread just
 * wrote, with no barrier between the assembly and the solve; on one thread
 * the two in turn. The arithmetic is the same either way. */
static int predictor(vfb_tfm2d *S, const step_ctx *C) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx, nz = P->nz;
  int st_x = 0, st_z = 0;
  long it_x = 0, it_z = 0;
  char msg_x[320] = "", msg_z[320] = "";
#pragma omp parallel if (nx * nz > VFB_OMP_MIN_WORK)
  {
    int id = omp_get_thread_num(), nt = omp_get_num_threads();
    if (id == 0) {
      predictor_x_system(S, C);
      st_x = mg_solve_f(S, S->mg_u, "solids x-momentum", S->buf_f, S->buf_x, P->mg_rtol_inner,
                        &it_x, NULL);
      if (st_x) snprintf(msg_x, sizeof msg_x, "%s", vfb_last_error());
    }
    if (id == 1 || nt == 1) {
      predictor_z_system(S, C);
      st_z = mg_solve_f(S, S->mg_w, "solids z-momentum", S->buf_f2, S->buf_x2, P->mg_rtol_inner,
                        &it_z, NULL);
      if (st_z) snprintf(msg_z, sizeof msg_z, "%s", vfb_last_error());
    }
  }
  S->mg_iterations += it_x + it_z;
  if (st_x) VFB_ERROR(st_x, "%s", msg_x);
  if (st_z) VFB_ERROR(st_z, "%s", msg_z);
  vfb_grid2d_unpack(&S->g, VFB_FIELD_XFACE, S->buf_x, S->us_star);
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 1; j < nz; j++)
    for (int i = 0; i < nx; i++) AT(S->ws_star, i, j) = S->buf_x2[(j - 1) * nx + i];
  for (int i = 0; i < nx; i++) AT(S->ws_star, i, 0) = AT(S->ws_star, i, nz) = 0.0;
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_XFACE, S->us_star, VFB_HALO_EVEN, VFB_HALO_EVEN);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_ZFACE, S->ws_star, VFB_HALO_WALL, VFB_HALO_WALL);
  return VFB_SUCCESS;
}

/* The 2 x 2 system of a face (partial elimination of drag): solids and gas
 * momentum with inertia a_s, a_g, drag beta, wall terms kw_s, kw_g (where
 * `wall`), right-hand sides bs, bg; the face's transported fraction e. Its
 * results at index i of the face rows: the velocities without pressure
 * gradients (s_hat, g_hat), their responses to grad p (Gs, Gg) and to grad
 * phi (Hs, Hg), and the mixture flux's Jhat, K, L. A face without solids
 * on either side (`dilute`) carries the gas alone, u_s = 0. */
static inline VFB_ALWAYS_INLINE void
face_eliminate(double ea, double a_s, double a_g, double beta, double bs, double bg, double kw_s,
               double kw_g, bool wall, bool dilute, double e, int i, double *ef, double *s_hat,
               double *g_hat, double *Gs_, double *Gg_, double *Hs, double *Hg, double *Jhat,
               double *K, double *L) {
  double eg = 1.0 - ea;
  double A11 = a_s + beta, A22 = a_g + beta;
  if (wall) {
    A11 += kw_s;
    A22 += kw_g;
  }
  double det = A11 * A22 - beta * beta;
  double Mss = A22 / det, Msg = beta / det, Mgg = A11 / det;
  double sh = Mss * bs + Msg * bg, gh = Msg * bs + Mgg * bg;
  double Gs = Mss * ea + Msg * eg, Gg = Msg * ea + Mgg * eg;
  double gh_alone = bg / A22, Gg_alone = eg / A22;
  sh = dilute ? 0.0 : sh;
  Gs = dilute ? 0.0 : Gs;
  Mss = dilute ? 0.0 : Mss;
  Msg = dilute ? 0.0 : Msg;
  gh = dilute ? gh_alone : gh;
  Gg = dilute ? Gg_alone : Gg;
  ef[i] = e;
  s_hat[i] = sh;
  g_hat[i] = gh;
  Gs_[i] = Gs;
  Gg_[i] = Gg;
  Hs[i] = Mss;
  Hg[i] = Msg;
  Jhat[i] = e * sh + (1 - e) * gh;
  K[i] = e * Gs + (1 - e) * Gg;
  L[i] = e * Mss + (1 - e) * Msg;
}

/* The per-face 2x2 systems (partial elimination of drag): x-face row j and
 * interior z-face row j, written for the vectorizer as the predictor's rows
 * (the limiter and the scene's flags constants of each instance). */
static inline VFB_ALWAYS_INLINE void face_x_row(vfb_tfm2d *S, const step_ctx *C, int j,
                                                vfb_limiter lim, bool implicit, bool wall) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx, nz = P->nz;
  const ptrdiff_t s = S->g.stride;
  const size_t k = vfb_grid2d_at(&S->g, 0, j);
  const double h = P->h, dt = C->dt, rho_s = P->rho_s, rho_g = P->rho_g, mu_g = P->mu_g;
  const double *eps = S->eps + k, *us_ = S->us + k, *ug_ = S->ug + k, *wg_ = S->wg + k;
  const double *xB = S->xB + k, *xA = S->xA + k, *xVc = S->xVc + k, *xW = S->xW + k;
  const double *ps = S->ps + k, *usr_ = S->us_star + k, *mu = S->mu + k, *lam = S->lam + k;
  double *ex = S->ex + k, *xs_hat = S->xs_hat + k, *xg_hat = S->xg_hat + k, *xGs = S->xGs + k;
  double *xGg = S->xGg + k, *xHs = S->xHs + k, *xHg = S->xHg + k, *xJhat = S->xJhat + k;
  double *xK = S->xK + k, *xL = S->xL + k;
  const bool bottom = j == 0, top = j + 1 == nz;
  VFB_SIMD
  for (int i = 0; i < nx; i++) {
    double ea = 0.5 * (eps[i - 1] + eps[i]), eg = 1.0 - ea;
    double a_s = vfb_max(ea, EPS_FLOOR) * rho_s / dt, a_g = eg * rho_g / dt;
    double us = us_[i], ug = ug_[i];
    double beta = xB[i]; /* the predictor's, from the same u^n */
    double bs = a_s * us - xA[i] - (ps[i] - ps[i - 1]) / h;
    if (implicit) {
      /* visc_x part 2: the normal and shear derivatives of u_s*, the cross
         ones as the predictor had them */
      double txx0 = (4.0 / 3.0 * mu[i - 1] + lam[i - 1]) * ((usr_[i] - usr_[i - 1]) / h) + 0.0;
      double txx1 = (4.0 / 3.0 * mu[i] + lam[i]) * ((usr_[i + 1] - usr_[i]) / h) + 0.0;
      double mc0 = 0.25 * (mu[i - 1 - s] + mu[i - s] + mu[i - 1] + mu[i]);
      double mc1 = 0.25 * (mu[i - 1] + mu[i] + mu[i - 1 + s] + mu[i + s]);
      double txz0 = bottom ? 0.0 : mc0 * ((usr_[i] - usr_[i - s]) / h + 0.0);
      double txz1 = top ? 0.0 : mc1 * ((usr_[i + s] - usr_[i]) / h + 0.0);
      bs += ((txx1 - txx0) / h + (txz1 - txz0) / h) + xVc[i];
    } else {
      bs += visc_x(S, S->us_star, S->ws_star, i, j);
    }
    double lap = (ug_[i + 1] + ug_[i - 1] + ug_[i + s] + ug_[i - s] - 4.0 * ug) / (h * h);
    /* the gas advection term (upwind, adv_x) */
    double wv = 0.25 * (wg_[i - 1] + wg_[i] + wg_[i - 1 + s] + wg_[i + s]);
    double dqx = ug > 0 ? ug - ug_[i - 1] : ug_[i + 1] - ug;
    double dqz = wv > 0 ? ug - ug_[i - s] : ug_[i + s] - ug;
    double bg = a_g * ug - eg * rho_g * ((ug * dqx + wv * dqz) / h) + eg * mu_g * lap;
    /* the fraction transported through the face, upwind of u_s* */
    double e = face_fraction(usr_[i], tvd_face(lim, eps[i - 2], eps[i - 1], eps[i]),
                             tvd_face(lim, eps[i + 1], eps[i], eps[i - 1]));
    bool dilute = (eps[i - 1] < EPS_DILUTE) & (eps[i] < EPS_DILUTE);
    face_eliminate(ea, a_s, a_g, beta, bs, bg, wall ? xW[i] : 0.0,
                   wall ? wall_coef_gas(P, eg) : 0.0, wall, dilute, e, i, ex, xs_hat, xg_hat, xGs,
                   xGg, xHs, xHg, xJhat, xK, xL);
  }
}

static inline VFB_ALWAYS_INLINE void face_z_row(vfb_tfm2d *S, const step_ctx *C, int j,
                                                vfb_limiter lim, bool implicit, bool wall) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx;
  const ptrdiff_t s = S->g.stride;
  const size_t k = vfb_grid2d_at(&S->g, 0, j);
  const double h = P->h, dt = C->dt, rho_s = P->rho_s, rho_g = P->rho_g, mu_g = P->mu_g;
  const double g = C->g;
  const double *eps = S->eps + k, *ws_ = S->ws + k, *wg_ = S->wg + k, *ug_ = S->ug + k;
  const double *zB = S->zB + k, *zA = S->zA + k, *zVc = S->zVc + k, *zW = S->zW + k;
  const double *ps = S->ps + k, *wsr_ = S->ws_star + k, *mu = S->mu + k, *lam = S->lam + k;
  double *ez = S->ez + k, *zs_hat = S->zs_hat + k, *zg_hat = S->zg_hat + k, *zGs = S->zGs + k;
  double *zGg = S->zGg + k, *zHs = S->zHs + k, *zHg = S->zHg + k, *zJhat = S->zJhat + k;
  double *zK = S->zK + k, *zL = S->zL + k;
  VFB_SIMD
  for (int i = 0; i < nx; i++) {
    double ea = 0.5 * (eps[i - s] + eps[i]), eg = 1.0 - ea;
    double a_s = vfb_max(ea, EPS_FLOOR) * rho_s / dt, a_g = eg * rho_g / dt;
    double ws = ws_[i], wg = wg_[i];
    double beta = zB[i];
    double bs = a_s * ws - zA[i] - (ps[i] - ps[i - s]) / h - ea * rho_s * g;
    if (implicit) {
      /* visc_z part 2 */
      double tzz0 = (4.0 / 3.0 * mu[i - s] + lam[i - s]) * ((wsr_[i] - wsr_[i - s]) / h) + 0.0;
      double tzz1 = (4.0 / 3.0 * mu[i] + lam[i]) * ((wsr_[i + s] - wsr_[i]) / h) + 0.0;
      double mc0 = 0.25 * (mu[i - 1 - s] + mu[i - s] + mu[i - 1] + mu[i]);
      double mc1 = 0.25 * (mu[i - s] + mu[i + 1 - s] + mu[i] + mu[i + 1]);
      double txz0 = mc0 * (0.0 + (wsr_[i] - wsr_[i - 1]) / h);
      double txz1 = mc1 * (0.0 + (wsr_[i + 1] - wsr_[i]) / h);
      bs += ((tzz1 - tzz0) / h + (txz1 - txz0) / h) + zVc[i];
    } else {
      bs += visc_z(S, S->us_star, S->ws_star, i, j);
    }
    double lap = (wg_[i + 1] + wg_[i - 1] + wg_[i + s] + wg_[i - s] - 4.0 * wg) / (h * h);
    /* the gas advection term (upwind, adv_z) */
    double uv = 0.25 * (ug_[i - s] + ug_[i + 1 - s] + ug_[i] + ug_[i + 1]);
    double dqx = uv > 0 ? wg - wg_[i - 1] : wg_[i + 1] - wg;
    double dqz = wg > 0 ? wg - wg_[i - s] : wg_[i + s] - wg;
    double bg =
        a_g * wg - eg * rho_g * ((uv * dqx + wg * dqz) / h) + eg * mu_g * lap - eg * rho_g * g;
    double e = face_fraction(wsr_[i], tvd_face(lim, eps[i - 2 * s], eps[i - s], eps[i]),
                             tvd_face(lim, eps[i + s], eps[i], eps[i - s]));
    bool dilute = (eps[i - s] < EPS_DILUTE) & (eps[i] < EPS_DILUTE);
    face_eliminate(ea, a_s, a_g, beta, bs, bg, wall ? zW[i] : 0.0,
                   wall ? wall_coef_gas(P, eg) : 0.0, wall, dilute, e, i, ez, zs_hat, zg_hat, zGs,
                   zGg, zHs, zHg, zJhat, zK, zL);
  }
}

/* a face row kernel for the scene's limiter and flags */
#define VFB_LIMITER_DISPATCH(call, lim, implicit, wall)                                            \
  do {                                                                                             \
    if ((lim) == VFB_LIMITER_UPWIND) {                                                             \
      VFB_FLAG_DISPATCH(call##_UPWIND, implicit, wall);                                            \
    } else if ((lim) == VFB_LIMITER_VAN_LEER) {                                                    \
      VFB_FLAG_DISPATCH(call##_VAN_LEER, implicit, wall);                                          \
    } else {                                                                                       \
      VFB_FLAG_DISPATCH(call##_SUPERBEE, implicit, wall);                                          \
    }                                                                                              \
  } while (0)

static void face_systems(vfb_tfm2d *S, const step_ctx *C) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx, nz = P->nz;
  double h = P->h, dt = C->dt;
  vfb_limiter lim = P->limiter;
  bool implicit = P->implicit_viscous, wall = P->wall_friction;
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 0; j < nz; j++) {
#define FACE_X_UPWIND(a, b)   face_x_row(S, C, j, VFB_LIMITER_UPWIND, a, b)
#define FACE_X_VAN_LEER(a, b) face_x_row(S, C, j, VFB_LIMITER_VAN_LEER, a, b)
#define FACE_X_SUPERBEE(a, b) face_x_row(S, C, j, VFB_LIMITER_SUPERBEE, a, b)
    VFB_LIMITER_DISPATCH(FACE_X, lim, implicit, wall);
  }
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 1; j < nz; j++) {
#define FACE_Z_UPWIND(a, b)   face_z_row(S, C, j, VFB_LIMITER_UPWIND, a, b)
#define FACE_Z_VAN_LEER(a, b) face_z_row(S, C, j, VFB_LIMITER_VAN_LEER, a, b)
#define FACE_Z_SUPERBEE(a, b) face_z_row(S, C, j, VFB_LIMITER_SUPERBEE, a, b)
    VFB_LIMITER_DISPATCH(FACE_Z, lim, implicit, wall);
  }
  {
    int j = nz;
    for (int i = 0; i < nx; i++) {
      /* outlet: gas only, solids wall */
      double es = AT(S->eps, i, nz - 1), eg = 1.0 - es;
      double a_g = eg * P->rho_g / dt;
      double beta = face_beta(S, es, fabs(AT(S->wg, i, j)));
      if (P->wall_friction) beta += wall_coef_gas(P, eg);
      /* backflow (tfm2d.outlet_backflow = total_pressure): gas that enters
         through the outlet comes from rest at p_atm, so the face pressure
         is p_atm - rho_g w^2 / 2 (OpenFOAM's totalPressure); its force
         -eg (p_face - p)/(h/2) is, linearized about w^n < 0, the implicit
         resistance eg rho_g |w^n| / h */
      if (P->outlet_total_pressure && AT(S->wg, i, j) < 0)
        beta += eg * P->rho_g * -AT(S->wg, i, j) / h;
      double bg = a_g * AT(S->wg, i, j) - eg * P->rho_g * C->g;
      double Gg = eg / (a_g + beta);
      AT(S->ez, i, j) = es;
      AT(S->zs_hat, i, j) = 0;
      AT(S->zg_hat, i, j) = bg / (a_g + beta);
      AT(S->zGs, i, j) = 0;
      AT(S->zGg, i, j) = Gg;
      AT(S->zHs, i, j) = 0;
      AT(S->zHg, i, j) = 0;
      AT(S->zJhat, i, j) = eg * bg / (a_g + beta);
      AT(S->zK, i, j) = eg * Gg;
      AT(S->zL, i, j) = 0;
    }
  }
#undef FACE_X_UPWIND
#undef FACE_X_VAN_LEER
#undef FACE_X_SUPERBEE
#undef FACE_Z_UPWIND
#undef FACE_Z_VAN_LEER
#undef FACE_Z_SUPERBEE
  for (int i = 0; i < nx; i++) {
    AT(S->ez, i, 0) = AT(S->eps, i, 0);
    AT(S->zK, i, 0) = 0;
  }
}

/* Schur flux F0 and mobility E at an x-face / z-face (fixed mixture flux J*). */
static inline VFB_ALWAYS_INLINE void schur(double e, double sh, double Gs, double Hs, double Jhat,
                                           double K, double L, double Jstar, double *F0,
                                           double *E) {
  /* without branches (K = 0 on gas-free faces: the division is then by 1, unused) */
  bool coupled = K > 0;
  double Kd = coupled ? K : 1.0;
  double f = e * sh - e * Gs * (Jhat - Jstar) / Kd;
  double m = vfb_max(0.0, e * (Hs - Gs * L / Kd));
  *F0 = coupled ? f : e * sh;
  *E = coupled ? m : 0.0;
}

/* the Schur fluxes and mobilities of a row of faces (row pointers: the loop vectorizes) */
static inline VFB_ALWAYS_INLINE void schur_row(int nx, const double *e, const double *sh,
                                               const double *Gs, const double *Hs,
                                               const double *Jhat, const double *K, const double *L,
                                               const double *Jstar, double *F0, double *E) {
  VFB_SIMD
  for (int i = 0; i < nx; i++)
    schur(e[i], sh[i], Gs[i], Hs[i], Jhat[i], K[i], L[i], Jstar[i], &F0[i], &E[i]);
}

/* The conservative update eps^{n+1} = eps^n - dt div F, with a positivity
 * limiter: where the outflow of a cell in one step would exceed what it
 * holds, all its outgoing face fluxes are scaled down to empty it exactly
 * (a conservative flux correction: each face flux stays one number seen by
 * both cells; the gas flux takes up the difference, so div J = 0 holds). */
static void update_eps(vfb_tfm2d *S, double dt) {
  int nx = S->P.nx, nz = S->P.nz;
  double h = S->P.h;
  double *r = S->phi; /* scratch: phi is not needed after the velocities */
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++) {
      double out = vfb_max(AT(S->xF, i + 1, j), 0.0) + vfb_max(-AT(S->xF, i, j), 0.0) +
                   vfb_max(AT(S->zF, i, j + 1), 0.0) + vfb_max(-AT(S->zF, i, j), 0.0);
      double have = vfb_max(AT(S->eps_n, i, j), 0.0) * h / dt;
      AT(r, i, j) = out > have ? have / out : 1.0;
    }
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, r, VFB_HALO_EVEN, VFB_HALO_EVEN);
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++) {
      double f = AT(S->xF, i, j);
      AT(S->xF, i, j) = f * (f > 0 ? AT(r, i - 1, j) : AT(r, i, j));
      if (j > 0) {
        double g = AT(S->zF, i, j);
        AT(S->zF, i, j) = g * (g > 0 ? AT(r, i, j - 1) : AT(r, i, j));
      }
    }
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_XFACE, S->xF, VFB_HALO_EVEN, VFB_HALO_EVEN);
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++) {
      double out = AT(S->xF, i + 1, j) - AT(S->xF, i, j) + AT(S->zF, i, j + 1) - AT(S->zF, i, j);
      double e = AT(S->eps_n, i, j) - dt * out / h;
      AT(S->eps, i, j) = e;
    }
  vfb_grid2d_zero(&S->g, VFB_FIELD_CELL, S->phi);
}

/* Row j of the Newton's linear system at the iterate in eps, ps (p_s) and
 * cps (dp_s/deps_s): the diagonal h^2 / (c dt) and the right-hand side
 * -h div F0 + h^2 delta / dt, delta the change of eps_s that the
 * linearized p_s asks for beyond the iterate's. */
static inline VFB_ALWAYS_INLINE void newton_system_row(vfb_tfm2d *S, double dt, int j) {
  const int nx = S->P.nx;
  const ptrdiff_t s = S->g.stride;
  const size_t k = vfb_grid2d_at(&S->g, 0, j), q = (size_t)j * (size_t)nx;
  const double h = S->P.h, h2 = h * h;
  const double *F0x = S->xF + k, *F0z = S->zF + k, *eps = S->eps + k, *eps_n = S->eps_n + k;
  const double *ps = S->ps + k, *cps = S->cps + k, *ps_n = S->ps_n + k;
  double *dg = vfb_mg_diag(S->mg_phi) + q, *bf = S->buf_f + q;
  VFB_SIMD
  for (int i = 0; i < nx; i++) {
    double ck = cps[i];
    double delta = (ps[i] - ps_n[i]) / ck - (eps[i] - eps_n[i]);
    double div0 = F0x[i + 1] - F0x[i] + F0z[i + s] - F0z[i];
    dg[i] = h2 / (ck * dt);
    bf[i] = -h * div0 + h2 * delta / dt;
  }
}

/* The Newton's iterate on row j: eps_s from the fluxes of phi (conservative
 * for any phi), then p_s, dp_s/deps_s and the mismatch |p_s - p_s^n - phi|
 * there; the row's worst cell and largest eps_s change go to row_scratch.
 * Two passes, as the closures: the fluxes, the update and the kinetic
 * pressure (vectorized with Carnahan-Starling's g0), then the friction
 * (p_c of a block through row_critical_pressure) and the mismatch
 * (src/tfm2d/README.md, "Design decisions": vectorized row kernels, vector
 * powers). Scratch: p_kin
 * and its slope in ps and cps, |delta eps_s| in row j of buf_f2. */
static inline VFB_ALWAYS_INLINE void newton_update_row_rdf(vfb_tfm2d *S, double dt, int j,
                                                           bool cs) {
  const vfb_tfm2d_params *P = &S->P;
  const vfb_kinetic_params *kin = &P->kin;
  int nx = P->nx, nz = P->nz;
  const ptrdiff_t s = S->g.stride;
  const size_t k = vfb_grid2d_at(&S->g, 0, j), q = (size_t)j * (size_t)nx;
  const double h = P->h;
  const double *F0x = S->xF + k, *F0z = S->zF + k, *eps_n = S->eps_n + k;
  const double *theta = S->theta + k, *ps_n = S->ps_n + k;
  const double *tx = vfb_mg_tx(S->mg_phi) + q, *tz = vfb_mg_tz(S->mg_phi) + q;
  double *eps = S->eps + k, *ps = S->ps + k, *cps = S->cps + k;
  double *de_row = S->buf_f2 + q;
  const bool bottom = j == 0, top = j + 1 == nz;
  /* phi from the solve's packed solution (buf_x): row j with its periodic
     x ghosts in row_pad, the rows above and below as they are (their own
     row where there is none: the wall's flux is 0 either way) */
  const double *phi_sol = S->buf_x + q;
  double *phi = S->row_pad + (size_t)j * (size_t)(nx + 2) + 1;
  memcpy(phi, phi_sol, sizeof(double) * (size_t)nx);
  phi[-1] = phi_sol[nx - 1];
  phi[nx] = phi_sol[0];
  const double *phi_n = top ? phi : phi_sol + nx, *phi_s = bottom ? phi : phi_sol - nx;
  VFB_SIMD
  for (int i = 0; i < nx; i++) {
    /* the face i of the cell is face i; face nx is face 0 (periodic) */
    double fw = F0x[i] - tx[i] * (phi[i] - phi[i - 1]) / h;
    double fe = F0x[i + 1] - tx[i + 1 < nx ? i + 1 : 0] * (phi[i + 1] - phi[i]) / h;
    double fn = top ? 0.0 : F0z[i + s] - tz[i + nx] * (phi_n[i] - phi[i]) / h;
    double fs = bottom ? 0.0 : F0z[i] - tz[i] * (phi[i] - phi_s[i]) / h;
    double enew = eps_n[i] - dt * (fe - fw + fn - fs) / h;
    de_row[i] = fabs(enew - eps[i]);
    eps[i] = enew;
    double dpk;
    ps[i] = cs ? vfb_lun_pressure_slope_g0(kin, enew, theta[i], vfb_g0_cs_inline(enew),
                                           vfb_dg0_cs_inline(enew), &dpk)
               : vfb_lun_pressure_slope(kin, enew, theta[i], &dpk);
    cps[i] = dpk;
  }
  double row_worst = 0, row_de = 0;
  int row_wi = 0;
  const bool cs_model = critical_state_model(P);
  const double *fr = S->fr_ratio + k;
  for (int i0 = 0; i0 < nx; i0 += DRAG_BLOCK) {
    int m = nx - i0 < DRAG_BLOCK ? nx - i0 : DRAG_BLOCK;
    double pc_b[DRAG_BLOCK], dpc_b[DRAG_BLOCK];
    if (cs_model) {
      /* the critical-state models' cell_friction as vector loops over the
         block: the stored p_f/p_c (where p_c > 0; a ratio not stored, NaN,
         from fr_ratio_at), p_s and its slope, the mismatch; then the row's
         worst cell in cell order as the loop below finds it (a scan only
         where the block can change it) */
      double r_b[DRAG_BLOCK], mis_b[DRAG_BLOCK];
      row_critical_pressure(S, j, i0, m, eps + i0, pc_b, dpc_b);
      int unstored = 0;
#pragma omp simd reduction(| : unstored)
      for (int b = 0; b < m; b++) {
        double r = pc_b[b] > 0 ? fr[i0 + b] : 0.0;
        unstored |= r != r;
        r_b[b] = r;
      }
      if (unstored)
        for (int b = 0; b < m; b++)
          if (isnan(r_b[b])) r_b[b] = fr_ratio_at(S, i0 + b, j);
      double top = 0, de_top = row_de;
      int unordered = 0;
#pragma omp simd reduction(max : top, de_top) reduction(| : unordered)
      for (int b = 0; b < m; b++) {
        int i = i0 + b;
        double psn = ps[i] + pc_b[b] * r_b[b];
        double cn = vfb_max(cps[i] + dpc_b[b] * r_b[b], C_FLOOR);
        ps[i] = psn;
        cps[i] = cn;
        double mis = fabs(psn - ps_n[i] - phi[i]);
        mis_b[b] = mis;
        unordered |= mis != mis;
        top = mis > top ? mis : top;
        de_top = de_row[i] > de_top ? de_row[i] : de_top;
      }
      row_de = de_top;
      if (unordered || top > row_worst)
        for (int b = 0; b < m; b++)
          if (!(mis_b[b] <= row_worst)) row_worst = mis_b[b], row_wi = i0 + b;
      continue;
    }
    for (int b = 0; b < m; b++) pc_b[b] = dpc_b[b] = 0.0; /* unused */
    for (int b = 0; b < m; b++) {
      int i = i0 + b;
      double psn, cn;
      cell_friction(S, i, j, eps[i], NULL, pc_b[b], dpc_b[b], ps[i], cps[i], &psn, &cn, NULL);
      ps[i] = psn;
      cps[i] = cn;
      double mis = fabs(psn - ps_n[i] - phi[i]);
      if (!(mis <= row_worst)) row_worst = mis, row_wi = i;
      if (de_row[i] > row_de) row_de = de_row[i];
    }
  }
  S->row_scratch[3 * j] = row_worst;
  S->row_scratch[3 * j + 1] = row_de;
  S->row_scratch[3 * j + 2] = row_wi;
}

static void newton_update_row(vfb_tfm2d *S, double dt, int j) {
  if (S->P.kin.rdf == VFB_RDF_CARNAHAN_STARLING)
    newton_update_row_rdf(S, dt, j, true);
  else
    newton_update_row_rdf(S, dt, j, false);
}

/* the Newton's linear tolerance after a stall of the inexact one */
#define NEWTON_TIGHT_RTOL 1e-9

/* Solids continuity with implicit p_s (Newton on phi). */
static int solids_pressure_solve(vfb_tfm2d *S, const step_ctx *C) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx, nz = P->nz;
  double dt = C->dt;
  if (!P->implicit_solids_pressure) {
    vfb_grid2d_zero(&S->g, VFB_FIELD_CELL, S->phi);
    return VFB_SUCCESS;
  }
  double *tx = vfb_mg_tx(S->mg_phi), *tz = vfb_mg_tz(S->mg_phi);
  /* face mobilities and Schur fluxes (independent of the Newton iterate) */
  double *F0x = S->xF, *F0z = S->zF;
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 0; j < nz; j++) {
    size_t k = vfb_grid2d_at(&S->g, 0, j);
    schur_row(nx, S->ex + k, S->xs_hat + k, S->xGs + k, S->xHs + k, S->xJhat + k, S->xK + k,
              S->xL + k, S->jx + k, F0x + k, tx + (size_t)j * nx);
  }
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 0; j <= nz; j++) {
    size_t k = vfb_grid2d_at(&S->g, 0, j);
    if (j > 0 && j < nz) {
      schur_row(nx, S->ez + k, S->zs_hat + k, S->zGs + k, S->zHs + k, S->zJhat + k, S->zK + k,
                S->zL + k, S->jz + k, F0z + k, tz + (size_t)j * nx);
    } else {
      for (int i = 0; i < nx; i++) F0z[k + i] = tz[(size_t)j * nx + i] = 0.0;
    }
  }
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_XFACE, F0x, VFB_HALO_EVEN, VFB_HALO_EVEN);
  /* Newton: eps^k starts at eps^n; converged when p_s(eps^{k+1}) matches
     p_s^n + phi within tfm2d.newton_tol W (or eps_s stalls, below, with a tight solve) */
  double tol_p = P->newton_tol * P->weight_per_area, lin_rtol = P->newton_linear_rtol;
  for (int it = 0;; it++) {
    /* the system at the iterate (p_s and its slope: eps^n's at first, then
       those of the mismatch check below); the first guess phi, which later
       iterations find in buf_x, the last solution (written in the update
       pass instead, the system cost 3-4 % more on one thread: the pass also
       built the system of the iteration after the last; src/tfm2d/README.md) */
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
    for (int j = 0; j < nz; j++) {
      newton_system_row(S, dt, j);
      if (it == 0) {
        VFB_SIMD
        for (int i = 0; i < nx; i++) S->buf_x[j * nx + i] = AT(S->phi, i, j);
      }
    }
    /* the face conductances are those of the first iteration: only the
       diagonal is new (vfb_mg_setup_diag) */
    VFB_TRY(mg_solve_setup(S, S->mg_phi, "solids pressure (eps_s)", S->buf_f, S->buf_x, lin_rtol,
                           &S->mg_iterations, NULL, it > 0));
    /* the iterate: conservative eps from these fluxes; the mismatch of p_s */
    double worst = 0, worst_de = 0;
    int wi = 0, wj = 0;
    /* rows in parallel, each row's worst kept, reduced in row order below
       (the same answer on any number of threads) */
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
    for (int j = 0; j < nz; j++) newton_update_row(S, dt, j);
    for (int j = 0; j < nz; j++) {
      double mis = S->row_scratch[3 * j];
      if (!(mis <= worst)) worst = mis, wi = (int)S->row_scratch[3 * j + 2], wj = j;
      if (S->row_scratch[3 * j + 1] > worst_de) worst_de = S->row_scratch[3 * j + 1];
    }
    S->newton_iterations_all++;
    if (worst <= tol_p) break;
    if (worst_de < 1e-10) {
      /* a stall: eps_s no longer moves. With the inexact linear solve that
         is its tolerance (relative to the whole right-hand side) hiding one
         cell's mismatch: go on with a tight solve; a stall at the tight one
         is final (cells whose p_s cannot change) */
      if (lin_rtol <= NEWTON_TIGHT_RTOL) break;
      lin_rtol = NEWTON_TIGHT_RTOL;
    }
    if (it + 1 >= P->newton_iterations)
      VFB_ERROR(VFB_EMAXITER,
                "solids pressure: Newton did not converge in %d iterations (p_s mismatch %.3g Pa "
                "at cell (%d, %d), eps_s %.6f)",
                P->newton_iterations, worst, wi, wj, AT(S->eps, wi, wj));
  }
  /* phi of the last solve, for the velocities */
  vfb_grid2d_unpack(&S->g, VFB_FIELD_CELL, S->buf_x, S->phi);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->phi, VFB_HALO_EVEN, VFB_HALO_EVEN);
  return VFB_SUCCESS;
}

/* The pressure equation: div J = 0. */
static int pressure_solve(vfb_tfm2d *S, const step_ctx *C) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx, nz = P->nz;
  double h = P->h;
  double *tx = vfb_mg_tx(S->mg_p), *tz = vfb_mg_tz(S->mg_p), *dg = vfb_mg_diag(S->mg_p);
  double w = S->dt_prev > 0 ? C->dt / S->dt_prev : 0.0;
  /* x-face and z-face known fluxes J0 = Jhat - L grad phi, kept in xF/zF */
  const ptrdiff_t s = S->g.stride;
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 0; j < nz; j++) {
    size_t k = vfb_grid2d_at(&S->g, 0, j);
    const double *xK = S->xK + k, *xJhat = S->xJhat + k, *xL = S->xL + k, *phi = S->phi + k;
    double *xF = S->xF + k, *txr = tx + (size_t)j * nx;
    VFB_SIMD
    for (int i = 0; i < nx; i++) {
      txr[i] = xK[i];
      xF[i] = xJhat[i] - xL[i] * (phi[i] - phi[i - 1]) / h;
    }
  }
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 0; j <= nz; j++) {
    size_t k = vfb_grid2d_at(&S->g, 0, j);
    const double *zK = S->zK + k, *zJhat = S->zJhat + k, *zL = S->zL + k, *phi = S->phi + k;
    double *zF = S->zF + k, *tzr = tz + (size_t)j * nx;
    if (j == 0) { /* the distributor: the inflow U */
      for (int i = 0; i < nx; i++) tzr[i] = 0, zF[i] = C->U;
    } else if (j == nz) { /* the outlet: p = 0 half a cell above */
      for (int i = 0; i < nx; i++) tzr[i] = 2.0 * zK[i], zF[i] = zJhat[i];
    } else {
      VFB_SIMD
      for (int i = 0; i < nx; i++) {
        tzr[i] = zK[i];
        zF[i] = zJhat[i] - zL[i] * (phi[i] - phi[i - s]) / h;
      }
    }
  }
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_XFACE, S->xF, VFB_HALO_EVEN, VFB_HALO_EVEN);
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 0; j < nz; j++) VFB_SIMD
  for (int i = 0; i < nx; i++) {
    int q = j * nx + i;
    dg[q] = 0;
    double out = AT(S->xF, i + 1, j) - AT(S->xF, i, j) + AT(S->zF, i, j + 1) - AT(S->zF, i, j);
    S->buf_f[q] = -h * out;
    /* first guess: p extrapolated linearly in time from the last two steps
         (measured: a quarter fewer CG iterations at 1 mm than p^n) */
    S->buf_x[q] = AT(S->p, i, j) + w * (AT(S->p, i, j) - AT(S->p_prev, i, j));
  }
  /* ||f|| as the solver measured it: the tolerance's scale (vfb_tfm2d_mixture_imbalance) */
  VFB_TRY(mg_solve_f(S, S->mg_p, "gas pressure", S->buf_f, S->buf_x, P->mg_rtol, &S->mg_iterations,
                     &S->gas_rhs_norm));
  vfb_grid2d_unpack(&S->g, VFB_FIELD_CELL, S->buf_x, S->p);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->p, VFB_HALO_EVEN, VFB_HALO_ODD);
  return VFB_SUCCESS;
}

/* Velocities, fluxes and the mixture flux from p and phi. */
static void velocities(vfb_tfm2d *S, const step_ctx *C) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx, nz = P->nz;
  double h = P->h;
  const ptrdiff_t s = S->g.stride;
  /* the first call of a try writes into the other buffers, leaving those of
     u^n for a retry (copy_state); a later outer pass writes over its own */
  if (!S->vel_swapped) {
    swap_velocities(S);
    S->vel_swapped = true;
  }
  /* row pointers (k: the row's first face), so that the loops vectorize */
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 0; j < nz; j++) {
    size_t k = vfb_grid2d_at(&S->g, 0, j);
    const double *p = S->p + k, *phi = S->phi + k, *xs_hat = S->xs_hat + k, *xGs = S->xGs + k;
    const double *xHs = S->xHs + k, *xg_hat = S->xg_hat + k, *xGg = S->xGg + k;
    const double *xHg = S->xHg + k, *ex = S->ex + k;
    double *us_ = S->us + k, *ug_ = S->ug + k, *xF = S->xF + k, *jx = S->jx + k;
    VFB_SIMD
    for (int i = 0; i < nx; i++) {
      double dp = (p[i] - p[i - 1]) / h;
      double dphi = (phi[i] - phi[i - 1]) / h;
      double us = xs_hat[i] - xGs[i] * dp - xHs[i] * dphi;
      double ug = xg_hat[i] - xGg[i] * dp - xHg[i] * dphi;
      double e = ex[i];
      us_[i] = us;
      ug_[i] = ug;
      xF[i] = e * us;
      jx[i] = e * us + (1 - e) * ug;
    }
  }
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 0; j <= nz; j++) {
    size_t k = vfb_grid2d_at(&S->g, 0, j);
    const double *p = S->p + k, *phi = S->phi + k, *zs_hat = S->zs_hat + k, *zGs = S->zGs + k;
    const double *zHs = S->zHs + k, *zg_hat = S->zg_hat + k, *zGg = S->zGg + k;
    const double *zHg = S->zHg + k, *ez = S->ez + k, *eps = S->eps + k;
    double *ws_ = S->ws + k, *wg_ = S->wg + k, *zF = S->zF + k, *jz = S->jz + k;
    if (j == 0) { /* the distributor: gas in at U, solids wall */
      for (int i = 0; i < nx; i++) {
        ws_[i] = 0;
        wg_[i] = C->U / (1.0 - eps[i]);
        zF[i] = 0;
        jz[i] = C->U;
      }
      continue;
    }
    const bool outlet = j == nz;
    VFB_SIMD
    for (int i = 0; i < nx; i++) {
      double e = ez[i];
      /* the outlet: p = 0 half a cell above the last centre; solids wall */
      double dp = outlet ? (0.0 - p[i - s]) / (0.5 * h) : (p[i] - p[i - s]) / h;
      double dphi = outlet ? 0.0 : (phi[i] - phi[i - s]) / h;
      double ws = zs_hat[i] - zGs[i] * dp - zHs[i] * dphi;
      double wg = zg_hat[i] - zGg[i] * dp - zHg[i] * dphi;
      ws = outlet ? 0.0 : ws;
      ws_[i] = ws;
      wg_[i] = wg;
      zF[i] = e * ws;
      jz[i] = e * ws + (1 - e) * wg;
    }
  }
}

/* ------------------------------------------------------------ Theta PDE */
#define THETA_EVAL_FLOOR                                                                           \
  1e-10 /* Theta at which the production is evaluated when Theta^n is below
                                  it [m^2/s^2]: Theta = 0 is an unstable fixed point (mu ~ sqrt
                                  Theta), a bed sheared from rest must be able to leave it */

int vfb_tfm2d_theta_solve(vfb_tfm2d *S, double dt) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx, nz = P->nz;
  double h = P->h, h2 = h * h, cap = 1.5 * P->rho_s;
  double *tx = vfb_mg_tx(S->mg_phi), *tz = vfb_mg_tz(S->mg_phi), *dg = vfb_mg_diag(S->mg_phi);
  fill_velocity_halos(S);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->theta, VFB_HALO_EVEN, VFB_HALO_EVEN);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_XFACE, S->xF, VFB_HALO_EVEN, VFB_HALO_EVEN);
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++) {
      int q = j * nx + i;
      double e1 = vfb_max(AT(S->eps, i, j), 0.0), e0 = vfb_max(AT(S->eps_n, i, j), 0.0);
      double th0 = AT(S->theta, i, j), tr, tr2, sds;
      cell_strain(S, S->us, S->ws, i, j, &tr, &tr2, &sds);
      /* advection: outflow implicit (diag), inflow of the upwind Theta^n explicit */
      double fe = AT(S->xF, i + 1, j), fw = AT(S->xF, i, j), fn = AT(S->zF, i, j + 1),
             fs = AT(S->zF, i, j);
      double in = vfb_max(-fe, 0.0) + vfb_max(fw, 0.0) + vfb_max(-fn, 0.0) + vfb_max(fs, 0.0);
      double in_th =
          vfb_max(-fe, 0.0) * AT(S->theta, i + 1, j) + vfb_max(fw, 0.0) * AT(S->theta, i - 1, j) +
          vfb_max(-fn, 0.0) * AT(S->theta, i, j + 1) + vfb_max(fs, 0.0) * AT(S->theta, i, j - 1);
      /* e0 + dt (inflow) / h = e1 + dt (outflow) / h: the mass the cell holds at the new time
         plus what left it */
      double m = vfb_max(e0 + dt * in / h, EPS_FLOOR);
      double diag = cap * m * h2 / dt, rhs = cap * (e0 * th0 * h2 / dt + in_th * h);
      double k = 0;
      if (e1 > VFB_EPS_S_TINY) {
        double the = vfb_max(th0, THETA_EVAL_FLOOR), beta = AT(S->beta_c, i, j);
        double pk = vfb_lun_pressure(&P->kin, e1, the) / the; /* p_kin / Theta */
        double mu_k = vfb_lun_shear_viscosity(&P->kin, e1, the, beta);
        double lam_b = vfb_lun_bulk_viscosity(&P->kin, e1, the);
        double gam = vfb_lun_dissipation(&P->kin, e1, the) / the; /* gamma / Theta */
        /* tau_kin:grad u = 2 mu (D:D - (tr D)^2/3) + lambda_b (tr D)^2 >= 0 */
        double prod = 2.0 * mu_k * sds + lam_b * tr * tr;
        rhs += h2 * (prod + pk * th0 * vfb_max(-tr, 0.0) + 0.5 * gam * th0);
        diag += h2 * (pk * vfb_max(tr, 0.0) + 1.5 * gam + 3.0 * beta);
        if (P->wall_jj) {
          /* the two walls' flux (2 / D) q_w: the slip work F2 |u_s|^2
             (explicit, >= 0) and the dissipation (sqrt3 pi / 4) (1 - e_w^2)
             rho_s (eps_s / eps_s,max) g0 Theta^(3/2), implicit as a
             coefficient of Theta from Theta^n */
          double uc = 0.5 * (AT(S->us, i, j) + AT(S->us, i + 1, j)),
                 wc = 0.5 * (AT(S->ws, i, j) + AT(S->ws, i, j + 1));
          double ec = vfb_min(e1, P->fric.eps_s_max - 1e-6);
          double kc = M_PI * sqrt(3.0) / 6.0 * P->specularity * P->rho_s * e1 / P->fric.eps_s_max *
                      vfb_g0(P->kin.rdf, ec) * sqrt(the);
          double dw = sqrt(3.0) * M_PI / 4.0 * (1.0 - P->e_wall * P->e_wall) * P->rho_s * e1 /
                      P->fric.eps_s_max * vfb_g0(P->kin.rdf, ec) * sqrt(the);
          rhs += h2 * 2.0 / P->depth * kc * (uc * uc + wc * wc);
          diag += h2 * 2.0 / P->depth * dw;
        }
        if (e1 > EPS_DILUTE) k = vfb_lun_conductivity(&P->kin, e1, the, beta);
      }
      AT(S->k_theta, i, j) = k;
      dg[q] = diag;
      S->buf_f[q] = rhs;
      S->buf_x[q] = th0;
    }
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->k_theta, VFB_HALO_EVEN, VFB_HALO_EVEN);
  /* conduction: harmonic mean of the cell conductivities on each face
     (none into a cell without solids); adiabatic plate and top */
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 0; j <= nz; j++)
    for (int i = 0; i < nx; i++) {
      if (j < nz) {
        double a = AT(S->k_theta, i - 1, j), b = AT(S->k_theta, i, j);
        tx[j * nx + i] = a > 0 && b > 0 ? 2.0 * a * b / (a + b) : 0.0;
      }
      double t = 0;
      if (j > 0 && j < nz) {
        double a = AT(S->k_theta, i, j - 1), b = AT(S->k_theta, i, j);
        t = a > 0 && b > 0 ? 2.0 * a * b / (a + b) : 0.0;
      }
      tz[j * nx + i] = t;
    }
  VFB_TRY(mg_solve(S, S->mg_phi, "granular temperature", S->buf_x, P->mg_rtol));
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++) {
      double th = S->buf_x[j * nx + i];
      if (!isfinite(th))
        VFB_ERROR(VFB_ESOLVER, "theta is not finite at cell (%d, %d) (eps_s %.6f)", i, j,
                  AT(S->eps, i, j));
      /* >= 0 by construction (M-matrix, non-negative sources) up to the solver tolerance */
      AT(S->theta, i, j) = vfb_min(vfb_max(th, 0.0), P->theta_max);
    }
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->theta, VFB_HALO_EVEN, VFB_HALO_EVEN);
  return VFB_SUCCESS;
}

/* Whether eps_F = eps^n - dt div F of the present solids fluxes overpacks a
 * cell (above eps_s_cap) or differs from the Newton's eps_N (kept in eps, its
 * slope in cps) by an estimated p_s mismatch c |eps_F - eps_N| above tol. */
static bool flux_inconsistent(vfb_tfm2d *S, double dt, double tol) {
  int nx = S->P.nx, nz = S->P.nz;
  double h = S->P.h, cap = S->P.eps_s_cap;
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 0; j < nz; j++) {
    double bad = 0;
    for (int i = 0; i < nx; i++) {
      double out = AT(S->xF, i + 1, j) - AT(S->xF, i, j) + AT(S->zF, i, j + 1) - AT(S->zF, i, j);
      double ef = AT(S->eps_n, i, j) - dt * out / h;
      if (ef > cap || !(AT(S->cps, i, j) * fabs(ef - AT(S->eps, i, j)) <= tol)) bad = 1;
    }
    S->row_scratch[3 * j] = bad;
  }
  for (int j = 0; j < nz; j++)
    if (S->row_scratch[3 * j] != 0) return true;
  return false;
}

/* One try of a step of size dt; on failure the reason in S->last_note. */
const char *const vfb_tfm2d_phase_names[VFB_TFM2D_NPHASES] = {
    "closures",     "predictor", "face_systems", "solids_pressure",
    "gas_pressure", "update",    "theta",        "checks"};

/* charge the time since *t0 (and the CG iterations since *it0) to phase k */
static void phase_end(vfb_tfm2d *S, int k, double *t0, long *it0) {
  double t1 = vfb_wall_time();
  S->phase_s[k] += t1 - *t0;
  S->cg_by_phase[k] += S->mg_iterations - *it0;
  *t0 = t1;
  *it0 = S->mg_iterations;
}

static int step_try(vfb_tfm2d *S, double dt, step_ctx *C) {
  const vfb_tfm2d_params *P = &S->P;
  double t0 = vfb_wall_time();
  long it0 = 0;
  C->dt = dt;
  C->g = vfb_gravity(&P->vib, S->t + dt);
  C->U = vfb_flow_u(&P->flow, S->t + dt);
  C->fail_var = NULL;
  S->mg_iterations = 0;
  /* eps_n and p_start hold eps^n and p^n (save_state, restore_state) */
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->eps, VFB_HALO_EVEN, VFB_HALO_EVEN);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->eps_n, VFB_HALO_EVEN, VFB_HALO_EVEN);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->p, VFB_HALO_EVEN, VFB_HALO_ODD);
  fill_velocity_halos(S);
  closures(S);
  phase_end(S, 0, &t0, &it0);
  int st = predictor(S, C);
  phase_end(S, 1, &t0, &it0);
  if (st) return st;
  face_systems(S, C);
  phase_end(S, 2, &t0, &it0);
  vfb_grid2d_zero(&S->g, VFB_FIELD_CELL, S->phi);
  /* eps holds eps^n here; later outer iterations go on from the Newton
     iterate (ps and cps hold p_s and dp_s/deps_s there) */
  for (int outer = 0; outer < P->outer_iterations; outer++) {
    st = solids_pressure_solve(S, C);
    phase_end(S, 3, &t0, &it0);
    if (st) return st;
    st = pressure_solve(S, C);
    phase_end(S, 4, &t0, &it0);
    if (st) return st;
    velocities(S, C);
    /* the halos of the buffers just written (else they would hold those of
       two steps before until the next try fills them; a checkpoint holds
       them) */
    fill_velocity_halos(S);
    vfb_grid2d_fill_halo(&S->g, VFB_FIELD_XFACE, S->jx, VFB_HALO_EVEN, VFB_HALO_EVEN);
    vfb_grid2d_fill_halo(&S->g, VFB_FIELD_XFACE, S->xF, VFB_HALO_EVEN, VFB_HALO_EVEN);
    phase_end(S, 5, &t0, &it0);
    /* another pass only where the solids fluxes after the gas pressure (the
       Newton held the old mixture flux) would overpack a cell or miss the
       Newton's p_s by more than ten times its tolerance */
    if (outer + 1 < P->outer_iterations) {
      if (!flux_inconsistent(S, dt, 10.0 * P->newton_tol * P->weight_per_area)) break;
      S->outer_extra++;
    }
  }
  update_eps(S, dt);
  phase_end(S, 5, &t0, &it0);
  if (P->theta_pde) {
    st = vfb_tfm2d_theta_solve(S, dt);
    phase_end(S, 6, &t0, &it0);
  }
  return st;
}

/* Checks after a try: finite, bounded, CFL. Returns 0 when accepted.
 * Rows in parallel; each row keeps its first failure and its largest
 * speeds, and the rows are then read in order: the cell reported is the
 * first in row-major order, as a serial scan finds it, on any number of
 * threads. The largest speeds are kept for cfl_dt (S->v_s_max, v_g_max). */
enum {
  CHK_OK,
  CHK_EPS_NAN,
  CHK_P_NAN,
  CHK_OVERPACK,
  CHK_NEGATIVE,
  CHK_UNSUPPORTED,
  CHK_W_NAN,
  CHK_WG_NAN,
  CHK_U_NAN,
  CHK_UG_NAN
};

/* A cell without frictional support in this step (p_f/p_c < 1/2 from the
 * lagged strain; for Schaeffer, whose p_f has no strain part, any cell): the
 * cells that tfm2d.dt_compaction and tfm2d.compaction_reject watch. */
static inline bool unsupported(const vfb_tfm2d *S, bool strain_part, int i, int j) {
  return !strain_part || fr_ratio_at(S, i, j) < 0.5;
}

/* tfm2d.compaction_reject: did cell (i, j), without frictional support,
 * close more than the fraction P->compaction_reject of its gap to eps_s_cap
 * in this try? Such a cell turned from dilating (no friction: the strain is
 * that of u^n) to compacting within the step; the momentum its compaction
 * gathers unresisted is what, in the next steps, packs it past eps_s_cap at
 * any dt (measured at 1 mm: run.seed 2 stopped so at t = 9.228 s,
 * src/tfm2d/README.md). */
static inline bool compacted_unsupported(const vfb_tfm2d *S, bool strain_part, int i, int j) {
  const vfb_tfm2d_params *P = &S->P;
  double e = AT(S->eps, i, j), en = AT(S->eps_n, i, j), gap = P->eps_s_cap - en;
  return P->compaction_reject > 0 && e > en && gap > 0 && e - en > P->compaction_reject * gap &&
         unsupported(S, strain_part, i, j);
}

static int check_state(vfb_tfm2d *S, const step_ctx *C, char *why, size_t n, int *ci, int *cj,
                       const char **var) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx, nz = P->nz;
  double h = P->h;
  vfb_tfm2d_row_check *rc = S->row_check;
  bool strain_part = critical_state_model(P);
  *ci = *cj = -1;
  *var = NULL;
  const double cap = P->eps_s_cap, reject = P->compaction_reject;
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 0; j <= nz; j++) {
    vfb_tfm2d_row_check r = {CHK_OK, -1, CHK_OK, -1, 0.0, 0.0};
    const size_t k = vfb_grid2d_at(&S->g, 0, j);
    /* a vector pass first: a row with no cell that can fail (not finite,
       out of bounds, or compacting past compaction_reject of its gap, the
       friction test aside) skips the cell-by-cell scan below */
    int suspect = 0;
    if (j < nz) {
      const double *eps = S->eps + k, *eps_n = S->eps_n + k, *p = S->p + k;
#pragma omp simd reduction(| : suspect)
      for (int i = 0; i < nx; i++) {
        double e = eps[i], en = eps_n[i], gap = cap - en;
        int bad = !isfinite(e) | !isfinite(p[i]) | (e > cap) | (e < -EPS_NEG_TOL) |
                  ((reject > 0) & (e > en) & (gap > 0) & (e - en > reject * gap));
        suspect |= bad;
      }
    }
    if (suspect)
      for (int i = 0; i < nx && r.cell == CHK_OK; i++) {
        double e = AT(S->eps, i, j), p = AT(S->p, i, j);
        r.cell = !isfinite(e)                                  ? CHK_EPS_NAN
                 : !isfinite(p)                                ? CHK_P_NAN
                 : e > P->eps_s_cap                            ? CHK_OVERPACK
                 : e < -EPS_NEG_TOL                            ? CHK_NEGATIVE
                 : compacted_unsupported(S, strain_part, i, j) ? CHK_UNSUPPORTED
                                                               : CHK_OK;
        r.cell_i = i;
      }
    /* the faces: the largest speeds in a vector pass (the cell of the
       largest solids speed is found only if the CFL test fails, by
       cfl_cell), the scan face by face only where a value is not finite */
    {
      const double *ws = S->ws + k, *wg = S->wg + k, *ez = S->ez + k;
      const double *us = S->us + k, *ug = S->ug + k, *ex = S->ex + k;
      const bool cells = j < nz;
      double v_s = 0.0, v_g = 0.0;
      int nonfinite = 0;
#pragma omp simd reduction(max : v_s, v_g) reduction(| : nonfinite)
      for (int i = 0; i < nx; i++) {
        double aw = fabs(ws[i]), awg = fabs(wg[i]);
        double au = cells ? fabs(us[i]) : 0.0, aug = cells ? fabs(ug[i]) : 0.0;
        nonfinite |= !isfinite(aw) | !isfinite(awg) | !isfinite(au) | !isfinite(aug);
        double sw = ez[i] > 1e-6 ? aw : 0.0, su = cells && ex[i] > 1e-6 ? au : 0.0;
        double sg = awg > aug ? awg : aug, sm = sw > su ? sw : su;
        v_s = sm > v_s ? sm : v_s;
        v_g = sg > v_g ? sg : v_g;
      }
      r.v_s = v_s;
      r.v_g = v_g;
      if (nonfinite) {
        r.v_s = r.v_g = 0.0;
        for (int i = 0; i < nx && r.face == CHK_OK; i++) {
          double w = AT(S->ws, i, j), wgv = AT(S->wg, i, j);
          r.face_i = i;
          if (!isfinite(w) || !isfinite(wgv)) {
            r.face = !isfinite(w) ? CHK_W_NAN : CHK_WG_NAN;
            break;
          }
          if (AT(S->ez, i, j) > 1e-6 && fabs(w) > r.v_s) r.v_s = fabs(w);
          if (fabs(wgv) > r.v_g) r.v_g = fabs(wgv);
          if (cells) {
            double u = AT(S->us, i, j), ugv = AT(S->ug, i, j);
            if (!isfinite(u) || !isfinite(ugv)) {
              r.face = !isfinite(u) ? CHK_U_NAN : CHK_UG_NAN;
              break;
            }
            if (AT(S->ex, i, j) > 1e-6 && fabs(u) > r.v_s) r.v_s = fabs(u);
            if (fabs(ugv) > r.v_g) r.v_g = fabs(ugv);
          }
        }
      }
    }
    rc[j] = r;
  }
  /* the cells first (a serial scan checked every cell before any face) */
  for (int j = 0; j < nz; j++) {
    const vfb_tfm2d_row_check *r = &rc[j];
    if (r->cell == CHK_OK) continue;
    int i = r->cell_i;
    double e = AT(S->eps, i, j);
    *ci = i, *cj = j;
    *var = r->cell == CHK_P_NAN ? "p_g" : "eps_s";
    if (r->cell == CHK_OVERPACK)
      snprintf(why, n, "eps_s = %.6f exceeds eps_s_cap = %.6f (overpacking)", e, P->eps_s_cap);
    else if (r->cell == CHK_NEGATIVE)
      snprintf(why, n, "eps_s = %.3g is negative", e);
    else if (r->cell == CHK_UNSUPPORTED) {
      double en = AT(S->eps_n, i, j);
      snprintf(why, n,
               "eps_s %.6f -> %.6f closed %.0f %% of its gap to eps_s_cap without frictional "
               "support (compaction_reject %g)",
               en, e, 100 * (e - en) / (P->eps_s_cap - en), P->compaction_reject);
    } else
      snprintf(why, n, "%s is not finite", *var);
    return 1;
  }
  double v_s = 0, v_g = 0;
  int wi = 0, wj = 0;
  for (int j = 0; j <= nz; j++) {
    const vfb_tfm2d_row_check *r = &rc[j];
    if (r->v_s > v_s) v_s = r->v_s, wj = j;
    if (r->v_g > v_g) v_g = r->v_g;
    if (r->face == CHK_OK) continue;
    static const char *const names[] = {[CHK_W_NAN] = "u_s_z",
                                        [CHK_WG_NAN] = "u_g_z",
                                        [CHK_U_NAN] = "u_s_x",
                                        [CHK_UG_NAN] = "u_g_x"};
    *ci = r->face_i, *cj = j, *var = names[r->face];
    snprintf(why, n, "%s is not finite", *var);
    return 1;
  }
  S->v_s_max = v_s;
  S->v_g_max = v_g;
  double cfl_s = v_s * C->dt / h, cfl_g = v_g * C->dt / h;
  if (cfl_s > 1.5 * P->cfl) {
    /* the first face of row wj, in the order z-face then x-face of each i,
       whose speed is the largest (the one a serial scan reports) */
    for (int i = 0; i < nx; i++) {
      if (AT(S->ez, i, wj) > 1e-6 && fabs(AT(S->ws, i, wj)) == v_s) {
        wi = i;
        break;
      }
      if (wj < nz && AT(S->ex, i, wj) > 1e-6 && fabs(AT(S->us, i, wj)) == v_s) {
        wi = i;
        break;
      }
    }
    *ci = wi, *cj = wj, *var = "u_s";
    snprintf(why, n, "solids CFL %.3f above %.3f", cfl_s, 1.5 * P->cfl);
    return 1;
  }
  if (cfl_g > 1.5 * GAS_CFL) {
    *var = "u_g";
    snprintf(why, n, "gas CFL %.3f above %.3f", cfl_g, 1.5 * GAS_CFL);
    return 1;
  }
  return 0;
}

/* the CFL limit of the next dt, from the largest speeds check_state found
   in the state it accepted */
static double cfl_dt(const vfb_tfm2d *S) {
  const vfb_tfm2d_params *P = &S->P;
  double vs = vfb_max(1e-12, S->v_s_max), vg = vfb_max(1e-12, S->v_g_max);
  return vfb_min(P->cfl * P->h / vs, GAS_CFL * P->h / vg);
}

bool vfb_tfm2d_compacted_unsupported(const vfb_tfm2d *S, int i, int j) {
  return compacted_unsupported(S, critical_state_model(&S->P), i, j);
}

/* Predictive control of dt by compaction (tfm2d.dt_compaction): the largest
 * next dt at which no cell, compacting at the rate of the step just taken
 * (eps_n holds eps^n), closes more than the fraction P->dt_compaction of its
 * gap to eps_s_cap; never below dt / 4 (the retry with dt/2 stays the
 * guard). Only cells whose frictional pressure was under half its critical-
 * state value in that step count (p_f/p_c = fr_ratio < 1/2; for Schaeffer,
 * whose p_f has no strain part, every compacting cell): with the lagged
 * strain such a cell has nothing to stop it during the next step but its
 * own compaction rate, and on the 1 mm grid it is what packs past the cap
 * (src/tfm2d/README.md, "Design decisions"). A cell held by friction is
 * held by the implicit p_s, and limiting dt there only costs steps (all
 * compacting cells: +53 % steps at 4 mm, measured). */
double vfb_tfm2d_compaction_dt(const vfb_tfm2d *S, double dt) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx, nz = P->nz;
  if (!(P->dt_compaction > 0)) return INFINITY;
  bool strain_part = critical_state_model(P);
  /* min over the counted cells of gap / rate: first over the cells known to
     count (p_f/p_c stored and under 1/2, or no critical-state strain part),
     each cell's gap / rate kept in row j of buf_f2 (free after a step);
     then, where the ratio was not stored (NaN: p_c = 0 at eps^n), the
     friction test of fr_ratio_at for the cells that would lower the first
     minimum, their ratios in one call per block (cell by cell, a thousand
     calls per step at 1 mm took 3 % of a run: src/tfm2d/README.md). The
     same minimum as a test of every cell. */
  double known = INFINITY, gap_time = INFINITY;
  bool team = nz * nx > VFB_OMP_MIN_WORK;
  const double cap = P->eps_s_cap;
  double *t_gap_all = S->buf_f2;
#pragma omp parallel if (team)
  {
#pragma omp for schedule(static) reduction(min : known)
    for (int j = 0; j < nz; j++) {
      const size_t k = vfb_grid2d_at(&S->g, 0, j);
      const double *eps = S->eps + k, *eps_n = S->eps_n + k, *fr = S->fr_ratio + k;
      double *t_gap = t_gap_all + (size_t)j * (size_t)nx, row_known = known;
#pragma omp simd reduction(min : row_known)
      for (int i = 0; i < nx; i++) {
        double e = eps[i], rate = (e - eps_n[i]) / dt;
        double t = rate > 0 ? vfb_max(cap - e, 0.0) / rate : INFINITY;
        t_gap[i] = t;
        bool counts = !strain_part || fr[i] < 0.5; /* NaN: not known here */
        if (counts && t < row_known) row_known = t;
      }
      known = row_known;
    }
    /* the implied barrier: every thread has the first minimum */
    if (strain_part) {
#pragma omp for schedule(static) reduction(min : gap_time)
      for (int j = 0; j < nz; j++) {
        const size_t k = vfb_grid2d_at(&S->g, 0, j);
        const double *fr = S->fr_ratio + k, *t_gap = t_gap_all + (size_t)j * (size_t)nx;
        for (int i0 = 0; i0 < nx; i0 += DRAG_BLOCK) {
          int m = nx - i0 < DRAG_BLOCK ? nx - i0 : DRAG_BLOCK;
          int cand[DRAG_BLOCK] = {0}, nc = 0;
          for (int b = 0; b < m; b++)
            if (t_gap[i0 + b] < known && isnan(fr[i0 + b])) cand[nc++] = i0 + b;
          if (nc == 0) continue;
          double sds_c[DRAG_BLOCK], div_c[DRAG_BLOCK], th_c[DRAG_BLOCK];
          vfb_cs_strain cs[DRAG_BLOCK];
          for (int c = 0; c < nc; c++)
            sds_c[c] = S->sds[k + cand[c]], div_c[c] = S->divu[k + cand[c]],
            th_c[c] = S->theta[k + cand[c]];
          vfb_critical_state_strain_n(&P->fric, nc, sds_c, div_c, th_c, cs);
          for (int c = 0; c < nc; c++) {
            double ratio = cs_fr_ratio(&cs[c]);
            if (ratio < 0.5 && t_gap[cand[c]] < gap_time) gap_time = t_gap[cand[c]];
          }
        }
      }
    }
  }
  gap_time = vfb_min(gap_time, known);
  return vfb_max(P->dt_compaction * gap_time, 0.25 * dt);
}

int vfb_tfm2d_step(vfb_tfm2d *S, double t_stop) {
  const vfb_tfm2d_params *P = &S->P;
  save_state(S);
  S->last_note[0] = 0;
  for (;;) {
    double dt = vfb_min(S->dt, P->dt_max);
    bool last = false;
    if (S->t + dt >= t_stop - 1e-12 * vfb_max(1.0, t_stop)) {
      dt = t_stop - S->t;
      last = true;
    }
    step_ctx C;
    char why[256] = "";
    int ci = -1, cj = -1;
    const char *var = NULL;
    int st = step_try(S, dt, &C);
    double t_check = vfb_wall_time();
    if (st) {
      snprintf(why, sizeof why, "%s", vfb_last_error());
      var = "solver";
    } else if (check_state(S, &C, why, sizeof why, &ci, &cj, &var) == 0) {
      S->phase_s[7] += vfb_wall_time() - t_check;
      S->t = last ? t_stop : S->t + dt;
      /* p^n and dt of this step: the next step's pressure extrapolation
         (p_start is refilled by save_state at the start of every step: the two swap) */
      double *p_n = S->p_start;
      S->p_start = S->p_prev;
      S->p_prev = p_n;
      S->dt_prev = dt;
      S->steps++;
      S->mg_iterations_all += S->mg_iterations;
      double dnext = vfb_min(P->dt_max, vfb_min(1.2 * dt, cfl_dt(S)));
      dnext = vfb_min(dnext, vfb_tfm2d_compaction_dt(S, dt));
      if (!last || dnext < S->dt) S->dt = vfb_max(dnext, P->dt_min);
      return VFB_SUCCESS;
    }
    /* rejected: back off */
    S->phase_s[7] += vfb_wall_time() - t_check;
    restore_state(S);
    S->rejected++;
    snprintf(S->last_note, sizeof S->last_note,
             "t = %.6f s: dt %.3g s rejected (%.120s) at cell (%d, %d); retry with dt/2", S->t, dt,
             why, ci, cj);
    if (S->note) S->note(S->note_ctx, S->last_note);
    if (dt * 0.5 < P->dt_min) {
      VFB_ERROR(VFB_ESOLVER,
                "tfm2d stopped at t = %.6f s: %s at cell (i = %d, j = %d, x = %.4g m, z = %.4g m), "
                "variable %s, with dt = %.3g s at its minimum; hint: %s",
                S->t, why, ci, cj, (ci + 0.5) * P->h, (cj + 0.5) * P->h, var ? var : "?", dt,
                strstr(why, "overpack") ? "the frictional pressure did not hold the packing: check "
                                          "friction.* (eps_s_max, a_pc) and tfm2d.newton_iterations"
                : strstr(why, "frictional support")
                    ? "a cell compacts without friction at every dt: raise "
                      "tfm2d.compaction_reject (at most 1) or set it to 0 (off)"
                : strstr(why, "CFL")
                    ? "velocities grew without bound: check the driving (U, A, f) "
                      "and tfm2d.dt_min"
                    : "lower tfm2d.dt_max, raise tfm2d.mg_max_iter, or check the scene");
    }
    S->dt = 0.5 * dt;
  }
}

int vfb_tfm2d_advance(vfb_tfm2d *S, double t_end) {
  while (S->t < t_end - 1e-12 * vfb_max(1.0, t_end)) VFB_TRY(vfb_tfm2d_step(S, t_end));
  return VFB_SUCCESS;
}

/* ------------------------------------------------------------ diagnostics */
double vfb_tfm2d_solids_volume(const vfb_tfm2d *S) {
  double s = 0;
  for (int j = 0; j < S->P.nz; j++)
    for (int i = 0; i < S->P.nx; i++) s += AT(S->eps, i, j);
  return s * S->P.h * S->P.h;
}

/* The run's per-step diagnostics in one pass over the rows in parallel:
 * the solids volume (row sums added in row order: the same on any number of
 * threads, though not to the last bit the serial sum of
 * vfb_tfm2d_solids_volume) and the largest eps_s. */
void vfb_tfm2d_volume_max(const vfb_tfm2d *S, double *volume, double *max_eps) {
  int nx = S->P.nx, nz = S->P.nz;
  double m = -1, *row = S->row_sum;
#pragma omp parallel for schedule(static) reduction(max : m) if (nz * nx > VFB_OMP_MIN_WORK)
  for (int j = 0; j < nz; j++) {
    const double *e = S->eps + vfb_grid2d_at(&S->g, 0, j);
    double sum = 0, top = -1;
    for (int i = 0; i < nx; i++) {
      sum += e[i];
      top = e[i] > top ? e[i] : top;
    }
    row[j] = sum;
    m = top > m ? top : m;
  }
  double v = 0;
  for (int j = 0; j < nz; j++) v += row[j];
  *volume = v * S->P.h * S->P.h;
  *max_eps = m;
}

double vfb_tfm2d_max_eps(const vfb_tfm2d *S, int *ci, int *cj) {
  double m = -1;
  for (int j = 0; j < S->P.nz; j++)
    for (int i = 0; i < S->P.nx; i++)
      if (AT(S->eps, i, j) > m) {
        m = AT(S->eps, i, j);
        if (ci) *ci = i;
        if (cj) *cj = j;
      }
  return m;
}

double vfb_tfm2d_min_eps(const vfb_tfm2d *S) {
  double m = 2;
  for (int j = 0; j < S->P.nz; j++)
    for (int i = 0; i < S->P.nx; i++) m = vfb_min(m, AT(S->eps, i, j));
  return m;
}

double vfb_tfm2d_max_us(const vfb_tfm2d *S) {
  double m = 0;
  for (int j = 0; j <= S->P.nz; j++)
    for (int i = 0; i < S->P.nx; i++) {
      if (AT(S->ez, i, j) > 1e-3) m = vfb_max(m, fabs(AT(S->ws, i, j)));
      if (j < S->P.nz && AT(S->ex, i, j) > 1e-3) m = vfb_max(m, fabs(AT(S->us, i, j)));
    }
  return m;
}

double vfb_tfm2d_mixture_imbalance(const vfb_tfm2d *S) {
  int nx = S->P.nx, nz = S->P.nz;
  double h = S->P.h, s2 = 0;
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++) {
      double out = AT(S->jx, i + 1, j) - AT(S->jx, i, j) + AT(S->jz, i, j + 1) - AT(S->jz, i, j);
      s2 += (h * out) * (h * out);
    }
  return sqrt(s2);
}

double vfb_tfm2d_plate_dp(const vfb_tfm2d *S) {
  double s = 0;
  for (int i = 0; i < S->P.nx; i++) s += 1.5 * AT(S->p, i, 0) - 0.5 * AT(S->p, i, 1);
  return s / S->P.nx - S->P.rho_g * vfb_gravity(&S->P.vib, S->t) * S->P.height;
}

double vfb_tfm2d_plate_stress(const vfb_tfm2d *S) {
  double s = 0;
  for (int i = 0; i < S->P.nx; i++) s += 1.5 * AT(S->ps, i, 0) - 0.5 * AT(S->ps, i, 1);
  return vfb_tfm2d_plate_dp(S) + s / S->P.nx;
}

double vfb_tfm2d_wall_force(const vfb_tfm2d *S) {
  if (!S->P.wall_friction) return 0.0;
  double s = 0;
  for (int j = 1; j < S->P.nz; j++)
    for (int i = 0; i < S->P.nx; i++) s -= AT(S->zW, i, j) * AT(S->ws, i, j);
  return s * S->P.h * S->P.h / S->P.width;
}

double vfb_tfm2d_weight(const vfb_tfm2d *S) {
  return (S->P.rho_s - S->P.rho_g) * VFB_G0_EARTH * vfb_tfm2d_solids_volume(S) / S->P.width;
}

double vfb_tfm2d_bed_height(const vfb_tfm2d *S) {
  double thr = 0.5 * S->P.eps_s_init, prev = 0;
  for (int j = S->P.nz - 1; j >= 0; j--) {
    double m = 0;
    for (int i = 0; i < S->P.nx; i++) m += AT(S->eps, i, j);
    m /= S->P.nx;
    if (m >= thr) {
      double f = (m - thr) / vfb_max(m - prev, 1e-30);
      return (j + 0.5 + f) * S->P.h;
    }
    prev = m;
  }
  return 0;
}

int vfb_tfm2d_cell_field(const vfb_tfm2d *S, const char *name, double *out) {
  int nx = S->P.nx, nz = S->P.nz;
  /* a cell field is stored as it is; a velocity is the mean of the cell's
     two faces (x periodic: the east face of the last cell is face 0) */
  enum { CELL, FACES_X, FACES_Z } how = CELL;
  const double *f = !strcmp(name, "eps_s")   ? S->eps
                    : !strcmp(name, "p_s")   ? S->ps
                    : !strcmp(name, "theta") ? S->theta
                    : !strcmp(name, "p_g")   ? S->p
                                             : NULL;
  if (!f) {
    how = !strcmp(name, "u_s_x") || !strcmp(name, "u_g_x") ? FACES_X : FACES_Z;
    f = !strcmp(name, "u_s_x")   ? S->us
        : !strcmp(name, "u_g_x") ? S->ug
        : !strcmp(name, "u_s_z") ? S->ws
        : !strcmp(name, "u_g_z") ? S->wg
                                 : NULL;
  }
  if (!f) return -1;
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++)
      out[j * nx + i] = how == CELL      ? AT(f, i, j)
                        : how == FACES_X ? 0.5 * (AT(f, i, j) + AT(f, (i + 1) % nx, j))
                                         : 0.5 * (AT(f, i, j) + AT(f, i, j + 1));
  return 0;
}

/* ------------------------------------------------------------ checkpoints */
#include <errno.h>
#include <stdint.h>
#include <sys/stat.h>

#define CKPT_MAGIC_V3 0x7466326f /* "tf2o": format 3, with the scene identity, size, checksum */
#define CKPT_MAGIC    0x7466326e /* "tf2n": format 2 (the pressure of the previous step), read */
#define CKPT_MAGIC_V1 0x7466326d /* "tf2m": the first format, still read */
#define CKPT_VERSION  3

/* Move n items of `size` bytes to (write) or from (read) the file. */
static bool ckpt_xfer(void *p, size_t size, size_t n, FILE *f, bool write) {
  /* a checkpoint file is opened either to read or to write, never both */
  // cppcheck-suppress IOWithoutPositioning
  return (write ? fwrite(p, size, n, f) : fread(p, size, n, f)) == n;
}

/* Everything after the header (magic, dims), in one order for both ways:
 * the clock and counters, the state fields, the face fractions (they decide
 * the CFL of the next step) and the caller's extra bytes. */
static bool ckpt_body(vfb_tfm2d *S, FILE *f, bool write, void *extra, size_t extra_n, bool v1) {
  bool ok = ckpt_xfer(&S->t, sizeof S->t, 1, f, write);
  ok = ok && ckpt_xfer(&S->dt, sizeof S->dt, 1, f, write);
  ok = ok && ckpt_xfer(&S->steps, sizeof S->steps, 1, f, write);
  ok = ok && ckpt_xfer(&S->rejected, sizeof S->rejected, 1, f, write);
  ok = ok && ckpt_xfer(&S->mg_iterations_all, sizeof S->mg_iterations_all, 1, f, write);
  ok = ok && ckpt_xfer(&S->solids_volume0, sizeof S->solids_volume0, 1, f, write);
  for (int k = 0; ok && k < NSTATE_ALL; k++) {
    vfb_field_kind kind;
    double **fp = state_field(S, k, &kind);
    ok = ckpt_xfer(*fp, sizeof(double), vfb_grid2d_size(&S->g, kind), f, write);
  }
  ok = ok && ckpt_xfer(S->ex, sizeof(double), vfb_grid2d_size(&S->g, VFB_FIELD_XFACE), f, write);
  ok = ok && ckpt_xfer(S->ez, sizeof(double), vfb_grid2d_size(&S->g, VFB_FIELD_ZFACE), f, write);
  /* the pressure of the step before and its dt (the extrapolated first
     guess); a checkpoint of the first format (v1) has neither: the next
     step then starts from p^n */
  if (v1) {
    S->dt_prev = 0;
  } else {
    ok = ok && ckpt_xfer(&S->dt_prev, sizeof S->dt_prev, 1, f, write);
    ok = ok &&
         ckpt_xfer(S->p_prev, sizeof(double), vfb_grid2d_size(&S->g, VFB_FIELD_CELL), f, write);
  }
  if (ok && extra_n) ok = ckpt_xfer(extra, 1, extra_n, f, write);
  return ok;
}

/* Format 3: this header, the identity text (id_len bytes), the body of
 * ckpt_body, and the FNV-1a checksum (8 bytes) of everything before it. */
typedef struct {
  uint32_t magic, version;
  int32_t nx, nz;
  uint32_t nstate, id_len;
  uint64_t extra_n, size, id_hash; /* size: of the whole file */
} ckpt_header;

int vfb_tfm2d_checkpoint_write(const vfb_tfm2d *S, const char *path, const void *extra,
                               size_t extra_n) {
  char *body = NULL;
  size_t body_n = 0;
  FILE *m = open_memstream(&body, &body_n);
  if (!m) VFB_ERROR(VFB_ENOMEM, "out of memory writing checkpoint '%s'", path);
  /* the body only reads S when writing: the casts drop const for the shared code */
  bool ok = ckpt_body((vfb_tfm2d *)S, m, true, (void *)extra, extra_n, false);
  if (fclose(m) != 0 || !ok) {
    free(body);
    VFB_ERROR(VFB_ENOMEM, "out of memory writing checkpoint '%s'", path);
  }
  const char *id = S->identity ? S->identity : "";
  ckpt_header h = {CKPT_MAGIC_V3,        CKPT_VERSION, S->P.nx, S->P.nz, (uint32_t)NSTATE_ALL,
                   (uint32_t)strlen(id), extra_n,      0,       0};
  h.size = sizeof h + h.id_len + body_n + sizeof(uint64_t);
  h.id_hash = vfb_hash64(id, h.id_len, VFB_HASH64_INIT);
  uint64_t sum = vfb_hash64(&h, sizeof h, VFB_HASH64_INIT);
  sum = vfb_hash64(id, h.id_len, sum);
  sum = vfb_hash64(body, body_n, sum);
  /* a temporary renamed only when complete: a failed write keeps the last checkpoint */
  char tmp[4200];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *f = fopen(tmp, "wb");
  if (!f) {
    int e = errno;
    free(body);
    VFB_ERROR(VFB_EIO, "cannot write checkpoint '%s': %s", tmp, strerror(e));
  }
  ok = fwrite(&h, sizeof h, 1, f) == 1 && fwrite(id, 1, h.id_len, f) == h.id_len &&
       fwrite(body, 1, body_n, f) == body_n && fwrite(&sum, sizeof sum, 1, f) == 1;
  free(body);
  int e = ok && !ferror(f) ? 0 : (errno ? errno : EIO);
  if (fclose(f) != 0 && !e) e = errno ? errno : EIO;
  if (e) {
    remove(tmp);
    VFB_ERROR(VFB_EIO, "cannot write checkpoint '%s': %s", tmp, strerror(e));
  }
  if (rename(tmp, path)) {
    e = errno;
    remove(tmp);
    VFB_ERROR(VFB_EIO, "cannot rename checkpoint to '%s': %s", path, strerror(e));
  }
  return VFB_SUCCESS;
}

/* The bytes of the body of a grid (v1: without dt_prev and p_prev). */
static size_t ckpt_body_bytes(const vfb_grid2d *g, int nstate, size_t extra_n, bool v1) {
  size_t n = 3 * sizeof(double) + 3 * sizeof(long);
  size_t cell = vfb_grid2d_size(g, VFB_FIELD_CELL), xf = vfb_grid2d_size(g, VFB_FIELD_XFACE),
         zf = vfb_grid2d_size(g, VFB_FIELD_ZFACE);
  n += sizeof(double) * (2 * cell + 3 * xf + 3 * zf + (nstate > 8 ? cell : 0) + xf + zf);
  if (!v1) n += sizeof(double) * (1 + cell);
  return n + extra_n;
}

/* The first interior value of field f (kind k) outside [lo, hi] or not
 * finite: 1 and (i, j, value); 0 if none. */
static int ckpt_bad_value(const vfb_grid2d *g, vfb_field_kind k, const double *f, double lo,
                          double hi, int *bi, int *bj, double *bv) {
  for (int j = 0; j < vfb_grid2d_rows(g, k); j++)
    for (int i = 0; i < g->nx; i++) {
      double v;
      memcpy(&v, f + vfb_grid2d_at(g, i, j), sizeof v);
      if (!isfinite(v) || v < lo || v > hi) {
        *bi = i;
        *bj = j;
        *bv = v;
        return 1;
      }
    }
  return 0;
}

/* Check a checkpoint body in memory: the clock and counters, every state
 * field finite and eps_s, Theta, the face fractions in range. */
static int ckpt_check_body(const char *path, const vfb_grid2d *g, int nstate, const char *b,
                           bool v1, double *t_out) {
  static const char *const names[] = {"eps_s", "p_g", "u_s", "u_g",  "J_x",
                                      "w_s",   "w_g", "J_z", "theta"};
  double t, dt, vol0;
  long cnt[3];
  memcpy(&t, b, sizeof t);
  memcpy(&dt, b + 8, sizeof dt);
  memcpy(cnt, b + 16, sizeof cnt);
  memcpy(&vol0, b + 16 + sizeof cnt, sizeof vol0);
  if (!isfinite(t) || t < 0 || t > 1e9)
    VFB_ERROR(VFB_EINVAL,
              "%s: the checkpoint's time %g s is not a time of a run; allowed: a "
              "finite time >= 0",
              path, t);
  if (!isfinite(dt) || !(dt > 0) || dt > 1e3)
    VFB_ERROR(VFB_EINVAL, "%s: the checkpoint's time step %g s is not finite and > 0", path, dt);
  if (cnt[0] < 0 || cnt[1] < 0 || cnt[2] < 0)
    VFB_ERROR(VFB_EINVAL, "%s: the checkpoint's step counts are negative", path);
  if (!isfinite(vol0) || !(vol0 > 0))
    VFB_ERROR(VFB_EINVAL, "%s: the checkpoint's solids volume %g is not finite and > 0", path,
              vol0);
  const char *p = b + 24 + sizeof cnt;
  vfb_field_kind kinds[9] = {VFB_FIELD_CELL,  VFB_FIELD_CELL,  VFB_FIELD_XFACE,
                             VFB_FIELD_XFACE, VFB_FIELD_XFACE, VFB_FIELD_ZFACE,
                             VFB_FIELD_ZFACE, VFB_FIELD_ZFACE, VFB_FIELD_CELL};
  int bi, bj;
  double bv;
  for (int k = 0; k < nstate + 2; k++) {
    vfb_field_kind kind = k < nstate ? kinds[k] : k == nstate ? VFB_FIELD_XFACE : VFB_FIELD_ZFACE;
    const char *name = k < nstate    ? names[k]
                       : k == nstate ? "eps_s of the x faces"
                                     : "eps_s of the z faces";
    /* eps_s and the face fractions in [0, 1] (the solver's round-off below 0 allowed);
       Theta >= 0; the rest only finite */
    bool frac = k == 0 || k >= nstate;
    double lo = frac ? -1e-6 : k == 8 ? 0 : -INFINITY, hi = frac ? 1 : INFINITY;
    if (ckpt_bad_value(g, kind, (const double *)(const void *)p, lo, hi, &bi, &bj, &bv))
      VFB_ERROR(VFB_EINVAL,
                "%s: the checkpoint's %s = %g at cell (%d, %d) is %s; allowed: a checkpoint "
                "of a healthy run",
                path, name, bv, bi, bj, isfinite(bv) ? "out of range" : "not finite");
    p += sizeof(double) * vfb_grid2d_size(g, kind);
  }
  if (!v1) {
    double dtp;
    memcpy(&dtp, p, sizeof dtp);
    if (!isfinite(dtp) || dtp < 0)
      VFB_ERROR(VFB_EINVAL, "%s: the checkpoint's previous time step %g s is not finite", path,
                dtp);
    p += sizeof dtp;
    if (ckpt_bad_value(g, VFB_FIELD_CELL, (const double *)(const void *)p, -INFINITY, INFINITY, &bi,
                       &bj, &bv))
      VFB_ERROR(VFB_EINVAL, "%s: the checkpoint's previous p_g = %g at cell (%d, %d) is not finite",
                path, bv, bi, bj);
  }
  if (t_out) *t_out = t;
  return VFB_SUCCESS;
}

/* Read a whole checkpoint into memory and check it against the grid, the
 * identity and the extra bytes the caller expects: *buf (free it) holds
 * the file, the body from *body_off; *v1 for the first format. */
static int ckpt_load(const char *path, int nx, int nz, int nstate, const char *identity,
                     size_t extra_n, char **buf, size_t *body_off, bool *v1, double *t_out) {
  *buf = NULL;
  FILE *f = fopen(path, "rb");
  if (!f)
    VFB_ERROR(VFB_EINVAL,
              "%s: cannot read the checkpoint: %s; allowed: a run folder with checkpoint.bin", path,
              strerror(errno));
  struct stat sb;
  vfb_grid2d g = {nx, nz, 0, nx + 2 * VFB_HALO};
  size_t id_max = 1u << 20;
  size_t largest = sizeof(ckpt_header) + id_max + ckpt_body_bytes(&g, nstate, extra_n, false) + 8;
  if (fstat(fileno(f), &sb) != 0 || !S_ISREG(sb.st_mode) || sb.st_size < 12 ||
      (uint64_t)sb.st_size > largest) {
    fclose(f);
    VFB_ERROR(VFB_EINVAL,
              "%s: not a tfm2d checkpoint of this grid (%d x %d; a file of %lld bytes); allowed: "
              "a checkpoint of the same scene",
              path, nx, nz, (long long)sb.st_size);
  }
  size_t n = (size_t)sb.st_size;
  char *b = malloc(n);
  if (!b) {
    fclose(f);
    VFB_ERROR(VFB_ENOMEM, "%s: out of memory reading the checkpoint", path);
  }
  // cppcheck-suppress IOWithoutPositioning
  size_t got = fread(b, 1, n, f);
  fclose(f);
  if (got != n) {
    free(b);
    VFB_ERROR(VFB_EINVAL, "%s: cannot read the checkpoint", path);
  }
  uint32_t magic;
  memcpy(&magic, b, sizeof magic);
  int32_t dims[2];
  size_t off;
  *v1 = magic == CKPT_MAGIC_V1;
  if (magic == CKPT_MAGIC_V3) {
    ckpt_header h;
    if (n < sizeof h + 8) goto truncated;
    memcpy(&h, b, sizeof h);
    if (h.version != CKPT_VERSION) {
      free(b);
      VFB_ERROR(VFB_EINVAL, "%s: checkpoint format version %u; allowed: version %d", path,
                h.version, CKPT_VERSION);
    }
    if (h.size != n) {
      free(b);
      VFB_ERROR(VFB_EINVAL,
                "%s: the checkpoint has %zu bytes, its header says %llu (truncated or with bytes "
                "appended); allowed: a checkpoint as vfb wrote it",
                path, n, (unsigned long long)h.size);
    }
    uint64_t sum, want;
    memcpy(&want, b + n - 8, sizeof want);
    sum = vfb_hash64(b, n - 8, VFB_HASH64_INIT);
    if (sum != want) {
      free(b);
      VFB_ERROR(VFB_EINVAL,
                "%s: the checkpoint's checksum does not match its contents (the file was "
                "changed or damaged); allowed: a checkpoint as vfb wrote it",
                path);
    }
    dims[0] = h.nx;
    dims[1] = h.nz;
    if (h.id_len > id_max || sizeof h + h.id_len > n - 8) goto truncated;
    const char *id = identity ? identity : "";
    if (h.id_hash != vfb_hash64(id, strlen(id), VFB_HASH64_INIT) || h.id_len != strlen(id) ||
        memcmp(b + sizeof h, id, h.id_len) != 0) {
      char *cid = strndup(b + sizeof h, h.id_len);
      char what[1200];
      vfb_identity_diff(cid ? cid : "", id, what, sizeof what);
      free(cid);
      free(b);
      VFB_ERROR(VFB_EINVAL,
                "%s: the checkpoint is of another scene (%s); allowed: a checkpoint of the same "
                "scene",
                path, what);
    }
    if ((int)h.nstate != nstate || h.extra_n != extra_n) {
      free(b);
      VFB_ERROR(VFB_EINVAL,
                "%s: the checkpoint holds %u state fields and %llu stage bytes, this run %d and "
                "%zu; allowed: a checkpoint of the same scene",
                path, h.nstate, (unsigned long long)h.extra_n, nstate, extra_n);
    }
    off = sizeof h + h.id_len;
    n -= 8; /* the checksum */
  } else if (magic == CKPT_MAGIC || *v1) {
    memcpy(dims, b + 4, sizeof dims);
    off = 12;
  } else {
    free(b);
    VFB_ERROR(VFB_EINVAL, "%s: not a tfm2d checkpoint; allowed: a checkpoint.bin of vfb tfm2d",
              path);
  }
  if (dims[0] != nx || dims[1] != nz) {
    free(b);
    VFB_ERROR(VFB_EINVAL,
              "%s: not a tfm2d checkpoint of this grid (the checkpoint %d x %d, the scene %d x "
              "%d); allowed: a checkpoint of the same scene",
              path, dims[0], dims[1], nx, nz);
  }
  if (n - off != ckpt_body_bytes(&g, nstate, extra_n, *v1)) {
  truncated:
    free(b);
    VFB_ERROR(VFB_EINVAL,
              "%s: truncated checkpoint (or bytes appended); allowed: a checkpoint as vfb "
              "wrote it",
              path);
  }
  int st = ckpt_check_body(path, &g, nstate, b + off, *v1, t_out);
  if (st) {
    free(b);
    return st;
  }
  *buf = b;
  *body_off = off;
  return VFB_SUCCESS;
}

int vfb_tfm2d_checkpoint_verify(const char *path, int nx, int nz, bool theta_pde,
                                const char *identity, size_t extra_n, double *t) {
  char *b;
  size_t off;
  bool v1;
  VFB_TRY(ckpt_load(path, nx, nz, theta_pde ? 9 : 8, identity, extra_n, &b, &off, &v1, t));
  free(b);
  return VFB_SUCCESS;
}

int vfb_tfm2d_checkpoint_read(vfb_tfm2d *S, const char *path, void *extra, size_t extra_n) {
  char *b;
  size_t off;
  bool v1;
  VFB_TRY(ckpt_load(path, S->P.nx, S->P.nz, NSTATE_ALL, S->identity, extra_n, &b, &off, &v1, NULL));
  size_t n = ckpt_body_bytes(&S->g, NSTATE_ALL, extra_n, v1);
  FILE *f = fmemopen(b + off, n, "rb");
  if (!f) {
    free(b);
    VFB_ERROR(VFB_ENOMEM, "%s: out of memory reading the checkpoint", path);
  }
  bool body = ckpt_body(S, f, false, extra, extra_n, v1);
  fclose(f);
  free(b);
  if (!body) VFB_ERROR(VFB_EINVAL, "%s: truncated checkpoint", path);
  copy_velocities_to_other(S);
  return VFB_SUCCESS;
}
