/**
 * # tfm2d: Step 5, the pressure equation div(eps_s u_s + eps_g u_g) = 0 (multigrid)
 * (the algorithm: tfm2d.h)
 */
#include "tfm2d/tfm2d_internal.h"

/* The pressure equation: div J = 0. */
int tfm2d_gas_pressure_solve(vfb_tfm2d *S, const step_ctx *C) {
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
  VFB_TRY(tfm2d_mg_solve_f(S, S->mg_p, "gas pressure", S->buf_f, S->buf_x, P->mg_rtol,
                           &S->mg_iterations, &S->gas_rhs_norm));
  vfb_grid2d_unpack(&S->g, VFB_FIELD_CELL, S->buf_x, S->p);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->p, VFB_HALO_EVEN, VFB_HALO_ODD);
  return VFB_SUCCESS;
}
