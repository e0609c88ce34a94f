/**
 * # tfm2d: Step 4, the solids continuity with the solids pressure implicit (Newton on phi, one multigrid solve per iteration)
 * (the algorithm: tfm2d.h)
 */
#include "tfm2d/tfm2d_internal.h"

#include "closures/kinetic_inline.h"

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
      tfm2d_row_critical_pressure(S, j, i0, m, eps + i0, pc_b, dpc_b);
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
int tfm2d_solids_pressure_solve(vfb_tfm2d *S, const step_ctx *C) {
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
    VFB_TRY(tfm2d_mg_solve_setup(S, S->mg_phi, "solids pressure (eps_s)", S->buf_f, S->buf_x,
                                 lin_rtol, &S->mg_iterations, NULL, it > 0));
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
