/**
 * # tfm2d: Step 2, the solids momentum predictor u_s* (two multigrid solves)
 * (the algorithm: tfm2d.h)
 */
#include "tfm2d/tfm2d_internal.h"

/* The predictor's x-face rows (i-1, j | i, j) and z-face rows (i, j-1 |
 * i, j), written for the vectorizer: row pointers (k the row's first cell,
 * neighbours at +-1 and +-s), no calls but inlined helpers, and the flags of
 * the scene (implicit viscous terms, wall friction) as constants of each
 * instance. The drag takes a pass of its own over the row first, in blocks
 * (vfb_drag_beta_n: Wen-Yu's powers through libmvec). Each other value is
 * the one the per-face code computed before (src/tfm2d/README.md,
 * "Design decisions"). The x and z kernels stay twins, written out: in each
 * every neighbour's offset (+-1 along a row, +-s across rows) and the
 * boundary rows are fixed at compile time, which is what lets the loop
 * vectorize; a kernel with the direction as a parameter would index with
 * a run-time stride. A change to one twin is a change to both. */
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
int tfm2d_predictor(vfb_tfm2d *S, const step_ctx *C) {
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
      st_x = tfm2d_mg_solve_f(S, S->mg_u, "solids x-momentum", S->buf_f, S->buf_x, P->mg_rtol_inner,
                              &it_x, NULL);
      if (st_x) snprintf(msg_x, sizeof msg_x, "%s", vfb_last_error());
    }
    if (id == 1 || nt == 1) {
      predictor_z_system(S, C);
      st_z = tfm2d_mg_solve_f(S, S->mg_w, "solids z-momentum", S->buf_f2, S->buf_x2,
                              P->mg_rtol_inner, &it_z, NULL);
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
