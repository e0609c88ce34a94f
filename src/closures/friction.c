/**
 * # Frictional stress from a critical-state pressure (SI Eqs. S2-S4)
 *
 * Shared by Srivastava-Sundaresan and the proposed model, which differ only
 * in p_c. MFiX `calc_mu_s.f: Friction_princeton` (SAVAGE = 2):
 * $$\zeta = \sqrt{\mathbf S:\mathbf S + \Theta/d_p^2},\quad
 *   X = 1 - \frac{\nabla\cdot\mathbf u_s}{n\sqrt2\sin\phi\,\zeta},\quad
 *   \frac{p_f}{p_c} = X^{\,n-1}\ \text{(S2)}$$
 * $$n = \frac{\sqrt3}{2\sin\phi}\ (\nabla\cdot\mathbf u_s \ge 0),\quad
 *   n = 1.03\ (\nabla\cdot\mathbf u_s < 0)\ \text{(S3)}$$
 * $$\mu_f = \frac{\sqrt2\,p_f\sin\phi}{2\zeta}\Big[n - (n-1)\Big(\frac{p_f}{p_c}\Big)^{1/(n-1)}\Big]
 *   \ \text{(S4)}$$
 * Guards as MFiX: X < 0 (strong dilation) gives p_f = 0; p_f/p_c is capped
 * at (n/(n-1))^(n-1), where mu_f := 0; at div u_s = 0, p_f = p_c. We use
 * X for (p_f/p_c)^(1/(n-1)) (the power 1/(n-1) = 33 overflows) and floor zeta
 * at zeta_min (MFiX has no guard: a resting bed with Theta = 0 divides by 0).
 * dp_f/deps_s = (p_f/p_c) dp_c/deps_s at fixed strain. lambda_f = -(2/3) mu_f.
 */
#include "closures/closures.h"

#include "core/constants.h"
#include "core/vectorize.h"
#include "core/vmath.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <math.h>

/* sin(phi) and the two caps (n / (n - 1))^(n - 1) depend on the constants
   only: remembered per thread for the last constants seen (the same numbers
   as computing them each call, at a fraction of the cost) */
static _Thread_local double memo_phi = NAN, memo_sin_phi;
static _Thread_local double memo_n[2] = {NAN, NAN}, memo_cap[2];
static _Thread_local int memo_next;
static double sin_phi_of(const vfb_friction_params *p) {
  if (p->phi != memo_phi) {
    memo_phi = p->phi;
    memo_sin_phi = sin(p->phi);
  }
  return memo_sin_phi;
}
/* the cap of each of the two exponents of Eq. S3 (two entries) */
static double cap_of(double n) {
  if (n == memo_n[0]) return memo_cap[0];
  if (n == memo_n[1]) return memo_cap[1];
  int k = memo_next;
  memo_next = 1 - k;
  memo_n[k] = n;
  memo_cap[k] = pow(n / (n - 1.0), n - 1.0);
  return memo_cap[k];
}

/* The strain part up to the power: zeta, n, X; returns true where the ratio
 * is X^(n-1) (X >= 0 and div u_s != 0), else sets the ratio (1 at div u_s
 * = 0, 0 in strong dilation). */
static inline bool cs_strain_base(const vfb_friction_params *p, double sin_phi, double sds,
                                  double div, double theta, vfb_cs_strain *c) {
  vfb_cs_strain z = {0};
  *c = z;
  c->sin_phi = sin_phi;
  c->zeta = sqrt(fmax(sds, 0.0) + fmax(theta, 0.0) / (p->d_p * p->d_p));
  if (c->zeta < p->zeta_min) c->zeta = p->zeta_min;
  c->n = div >= 0 ? sqrt(3.0) / (2.0 * c->sin_phi) : p->n_compaction;
  if (div == 0) {
    c->ratio = 1.0;
    c->x = 1.0;
    return false;
  }
  c->x = 1.0 - div / (c->n * M_SQRT2 * c->sin_phi * c->zeta);
  if (c->x < 0) { /* strong dilation: no frictional stress */
    c->ratio = 0.0;
    return false;
  }
  return true;
}
/* the ratio X^(n-1) = `power`, capped */
static inline void cs_strain_cap(vfb_cs_strain *c, double power) {
  double cap = cap_of(c->n);
  c->ratio = power;
  if (c->ratio > cap) {
    c->ratio = cap;
    c->capped = true;
  }
}

vfb_cs_strain vfb_critical_state_strain(const vfb_friction_params *p, const vfb_strain *st) {
  vfb_cs_strain c;
  if (cs_strain_base(p, sin_phi_of(p), st->sds, st->div_u_s, st->theta, &c))
    cs_strain_cap(&c, pow(c.x, c.n - 1.0));
  return c;
}

/* The same for n cells, the powers through vfb_vpow (core/vmath.h: within
 * 1 ulp of pow), in blocks on the stack. */
void vfb_critical_state_strain_n(const vfb_friction_params *p, int n, const double *sds,
                                 const double *div_u_s, const double *theta, vfb_cs_strain *out) {
  enum { BLOCK = 64 };
  double sin_phi = sin_phi_of(p);
  const double d2 = p->d_p * p->d_p, zeta_min = p->zeta_min;
  const double n_dilate = sqrt(3.0) / (2.0 * sin_phi), n_compact = p->n_compaction;
  for (int i0 = 0; i0 < n; i0 += BLOCK) {
    int m = n - i0 < BLOCK ? n - i0 : BLOCK;
    double base[BLOCK], expo[BLOCK], power[BLOCK], zeta[BLOCK], n_b[BLOCK], x_b[BLOCK];
    double need[BLOCK];
    /* cs_strain_base's arithmetic in a vector loop (its square root and
       division; flags as doubles, which gcc vectorizes), then the structs */
    VFB_SIMD
    for (int b = 0; b < m; b++) {
      double sd = sds[i0 + b], th = theta[i0 + b]; /* fmax(., 0) as selects (NaN: 0) */
      double z = sqrt((sd > 0 ? sd : 0.0) + (th > 0 ? th : 0.0) / d2);
      z = z < zeta_min ? zeta_min : z;
      double div = div_u_s[i0 + b];
      double nn = div >= 0 ? n_dilate : n_compact;
      double x = 1.0 - div / (nn * M_SQRT2 * sin_phi * z);
      x = div == 0 ? 1.0 : x;
      double ok = div != 0 ? 1.0 : 0.0;
      ok = x < 0 ? 0.0 : ok;
      zeta[b] = z, n_b[b] = nn, x_b[b] = x, need[b] = ok;
      base[b] = ok > 0 ? x : 1.0;
      expo[b] = ok > 0 ? nn - 1.0 : 1.0;
    }
    for (int b = 0; b < m; b++) {
      vfb_cs_strain *c = out + i0 + b;
      vfb_cs_strain z0 = {0};
      *c = z0;
      c->sin_phi = sin_phi;
      c->zeta = zeta[b];
      c->n = n_b[b];
      c->x = x_b[b];
      /* the ratio where no power is taken: 1 at div u_s = 0, 0 in strong dilation */
      c->ratio = div_u_s[i0 + b] == 0 ? 1.0 : 0.0;
    }
    vfb_vpow(m, base, expo, power);
    for (int b = 0; b < m; b++)
      if (need[b] > 0) cs_strain_cap(out + i0 + b, power[b]);
  }
}

vfb_friction_out vfb_friction_critical_state_at(double p_c, double dp_c, const vfb_cs_strain *c) {
  vfb_friction_out o = {0};
  o.p_c = p_c;
  if (!(p_c > 0) || !(c->x >= 0)) return o;
  o.p_f = p_c * c->ratio;
  o.dp_f_deps = dp_c * c->ratio;
  o.mu_f = c->capped
               ? 0.0
               : M_SQRT2 * o.p_f * c->sin_phi * (c->n - (c->n - 1.0) * c->x) / (2.0 * c->zeta);
  if (o.mu_f < 0) o.mu_f = 0.0;
  return o;
}

vfb_friction_out vfb_friction_critical_state(const vfb_friction_params *p, double p_c, double dp_c,
                                             const vfb_strain *st) {
  if (!(p_c > 0)) {
    vfb_friction_out o = {0};
    o.p_c = p_c;
    return o;
  }
  vfb_cs_strain c = vfb_critical_state_strain(p, st);
  return vfb_friction_critical_state_at(p_c, dp_c, &c);
}

double vfb_critical_pressure(vfb_friction_model model, const vfb_friction_params *p, double eps_s,
                             double gamma_dot, double *dp) {
  switch (model) {
  case VFB_FRICTION_SRIVASTAVA: return vfb_p_c_srivastava(p, eps_s, dp);
  case VFB_FRICTION_PROPOSED: return vfb_p_c_proposed(p, eps_s, gamma_dot, dp);
  default:
    if (dp) *dp = 0.0;
    return 0.0;
  }
}

vfb_friction_out vfb_friction(vfb_friction_model model, const vfb_friction_params *p, double eps_s,
                              const vfb_strain *st) {
  switch (model) {
  case VFB_FRICTION_NONE: {
    vfb_friction_out o = {0};
    return o;
  }
  case VFB_FRICTION_SCHAEFFER: return vfb_friction_schaeffer(p, eps_s, st);
  case VFB_FRICTION_SRIVASTAVA: return vfb_friction_srivastava(p, eps_s, st);
  case VFB_FRICTION_PROPOSED: return vfb_friction_proposed(p, eps_s, st);
  }
  vfb_friction_out bad = {NAN, NAN, NAN, NAN};
  return bad;
}

const char *vfb_friction_name(vfb_friction_model model) {
  switch (model) {
  case VFB_FRICTION_NONE: return "none";
  case VFB_FRICTION_SCHAEFFER: return "schaeffer";
  case VFB_FRICTION_SRIVASTAVA: return "srivastava";
  case VFB_FRICTION_PROPOSED: return "proposed";
  }
  return "?";
}

typedef struct {
  vfb_friction_model model;
  const vfb_friction_params *p;
  double target;
} cap_ctx;

static double cap_residual(double eps_s, void *user) {
  const cap_ctx *c = user;
  vfb_strain rest = {0.0, 0.0, 0.0};
  return vfb_friction(c->model, c->p, eps_s, &rest).p_f - c->target;
}

/**
 * ## eps_cap
 * The packing at which the frictional pressure of a bed at rest reaches
 * `factor` times the bed's weight per area: beyond it the solids pressure
 * holds ten beds, so a solver that lets eps_s pass it has lost its implicit
 * pressure. Root of p_f(eps_s) = factor W by GSL's Brent solver.
 */
double vfb_friction_eps_s_cap(vfb_friction_model model, const vfb_friction_params *p,
                              double weight_per_area, double factor) {
  if (model == VFB_FRICTION_NONE) return NAN;
  cap_ctx c = {model, p, factor * weight_per_area};
  gsl_function fn = {cap_residual, &c};
  double lo = p->eps_s_minf, hi = p->eps_s_max;
  while (cap_residual(hi, &c) < 0 && hi < 1.0 - 1e-9) hi = 0.5 * (hi + 1.0);
  if (cap_residual(hi, &c) < 0) return 1.0;
  gsl_error_handler_t *old = gsl_set_error_handler_off();
  gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  double root = NAN;
  if (s && gsl_root_fsolver_set(s, &fn, lo, hi) == GSL_SUCCESS) {
    for (int it = 0; it < 200; it++) {
      if (gsl_root_fsolver_iterate(s) != GSL_SUCCESS) break;
      double a = gsl_root_fsolver_x_lower(s), b = gsl_root_fsolver_x_upper(s);
      root = gsl_root_fsolver_root(s);
      if (gsl_root_test_interval(a, b, 1e-14, 1e-13) == GSL_SUCCESS) break;
    }
  }
  if (s) gsl_root_fsolver_free(s);
  gsl_set_error_handler(old);
  return root;
}
