/**
 * # tfm2d: Step 1, the cell closures: strain, Theta, Lun et al. pressure and viscosities, the frictional model, the drag; the Johnson-Jackson wall per cell
 * (the algorithm: tfm2d.h)
 */
#include "tfm2d/tfm2d_internal.h"

#include "closures/kinetic_inline.h"

/* p_c and dp_c/deps_s of the critical-state models for the n <= DRAG_BLOCK
 * cells i0 .. i0+n-1 of row j at the packings eps (the proposed model's row
 * version: its arctangents through libmvec), gamma_dot = sqrt(2 S:S) of the
 * strain tfm2d_closures() stored */
void tfm2d_row_critical_pressure(const vfb_tfm2d *S, int j, int i0, int n, const double *eps,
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
      tfm2d_row_critical_pressure(S, j, i0, m, eps + i0, pc_b, dpc_b);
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
      tfm2d_row_critical_pressure(S, j, i0, m, e_b, pc_b, dpc_b);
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

void tfm2d_closures(vfb_tfm2d *S) {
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
