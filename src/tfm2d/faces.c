/**
 * # tfm2d: Step 3, the 2 x 2 momentum system of both phases per face (drag implicit, partial elimination)
 * (the algorithm: tfm2d.h)
 */
#include "tfm2d/tfm2d_internal.h"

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
 * (the limiter and the scene's flags constants of each instance; twins
 * for the vectorizer, as the predictor's: predictor.c). */
static inline VFB_ALWAYS_INLINE void face_x_row(vfb_tfm2d *S, const step_ctx *C, int j,
                                                vfb_limiter lim, bool implicit, bool wall) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx, nz = P->nz;
  const ptrdiff_t s = S->g.stride;
  const size_t k = vfb_grid2d_at(&S->g, 0, j);
  const double h = P->h, dt = C->dt, rho_s = P->rho_s, rho_g = P->rho_g, mu_g = P->mu_g;
  const double depth = P->depth;
  const bool gas_wall = P->wall_gas_friction;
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
                   wall ? wall_coef_gas_of(gas_wall, mu_g, depth, eg) : 0.0, wall, dilute, e, i, ex,
                   xs_hat, xg_hat, xGs, xGg, xHs, xHg, xJhat, xK, xL);
  }
}

static inline VFB_ALWAYS_INLINE void face_z_row(vfb_tfm2d *S, const step_ctx *C, int j,
                                                vfb_limiter lim, bool implicit, bool wall) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx;
  const ptrdiff_t s = S->g.stride;
  const size_t k = vfb_grid2d_at(&S->g, 0, j);
  const double h = P->h, dt = C->dt, rho_s = P->rho_s, rho_g = P->rho_g, mu_g = P->mu_g;
  const double depth = P->depth;
  const bool gas_wall = P->wall_gas_friction;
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
                   wall ? wall_coef_gas_of(gas_wall, mu_g, depth, eg) : 0.0, wall, dilute, e, i, ez,
                   zs_hat, zg_hat, zGs, zGg, zHs, zHg, zJhat, zK, zL);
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

void tfm2d_face_systems(vfb_tfm2d *S, const step_ctx *C) {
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
