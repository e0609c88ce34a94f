/**
 * # tfm2d: Step 6, the velocities and fluxes from the pressures, and the conservative eps_s update
 * (the algorithm: tfm2d.h)
 */
#include "tfm2d/tfm2d_internal.h"

/* Velocities, fluxes and the mixture flux from p and phi. */
void tfm2d_velocities(vfb_tfm2d *S, const step_ctx *C) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx, nz = P->nz;
  double h = P->h;
  const ptrdiff_t s = S->g.stride;
  /* the first call of a try writes into the other buffers, leaving those of
     u^n for a retry (copy_state); a later outer pass writes over its own */
  if (!S->vel_swapped) {
    tfm2d_swap_velocities(S);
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
/* The conservative update eps^{n+1} = eps^n - dt div F, with a positivity
 * limiter: where the outflow of a cell in one step would exceed what it
 * holds, all its outgoing face fluxes are scaled down to empty it exactly
 * (a conservative flux correction: each face flux stays one number seen by
 * both cells; the gas flux takes up the difference, so div J = 0 holds). */
void tfm2d_update_eps(vfb_tfm2d *S, double dt) {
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
