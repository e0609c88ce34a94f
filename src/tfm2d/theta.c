/**
 * # tfm2d: Step 7, the granular-temperature equation (kinetic.theta = pde)
 * (the algorithm: tfm2d.h)
 */
#include "tfm2d/tfm2d_internal.h"

#include "closures/kinetic_inline.h"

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
  VFB_TRY(tfm2d_mg_solve(S, S->mg_phi, "granular temperature", S->buf_x, P->mg_rtol));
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
