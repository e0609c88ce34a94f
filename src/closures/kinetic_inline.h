/**
 * # Lun et al. kinetic theory at a given g0, inline (for vectorized loops)
 *
 * The formulas of kinetic.c (its header comments have the equations and the
 * sources), written for a radial distribution value g0 (and its slope dg0)
 * computed by the caller, and with Carnahan-Starling's g0 inline, so that a
 * loop over the cells of a row that calls them has no call left and the
 * compiler vectorizes it (src/tfm2d/cell_closures.c). kinetic.c and radial.c define
 * the library's functions through these: one copy of each formula, the same
 * numbers either way. Every function returns 0 for Theta <= 0 or eps_s <=
 * VFB_EPS_S_TINY, where the kinetic stresses vanish.
 */
#ifndef VFB_CLOSURES_KINETIC_INLINE_H
#define VFB_CLOSURES_KINETIC_INLINE_H

#include "closures/closures.h"
#include "core/constants.h"
#include "core/vectorize.h"

#include <math.h>

#define VFB_LUN_ALPHA 1.6 /* MFiX constant_mod.f: (2+alpha)/3 = 1.2 */

static inline VFB_ALWAYS_INLINE int vfb_kin_dead(double eps_s, double theta) {
  return !(eps_s > VFB_EPS_S_TINY) || !(theta > 0);
}

static inline VFB_ALWAYS_INLINE double vfb_rdf_clamp(double eps_s) {
  if (!(eps_s > 0)) return 0.0;
  return eps_s > VFB_EPS_S_RDF_CAP ? VFB_EPS_S_RDF_CAP : eps_s;
}

/* Carnahan-Starling g0 and dg0/deps_s (radial.c) */
static inline VFB_ALWAYS_INLINE double vfb_g0_cs_inline(double eps_s) {
  eps_s = vfb_rdf_clamp(eps_s);
  double eg = 1.0 - eps_s;
  return (1.0 - 0.5 * eps_s) / (eg * eg * eg);
}
static inline VFB_ALWAYS_INLINE double vfb_dg0_cs_inline(double eps_s) {
  bool frozen = eps_s > VFB_EPS_S_RDF_CAP;
  eps_s = vfb_rdf_clamp(eps_s);
  double eg = 1.0 - eps_s;
  double d = (2.5 - eps_s) / (eg * eg * eg * eg);
  return frozen ? 0.0 : d;
}

/* p_kin and its slope at fixed Theta (kinetic.c: vfb_lun_pressure_slope) */
static inline VFB_ALWAYS_INLINE double vfb_lun_pressure_slope_g0(const vfb_kinetic_params *p,
                                                                 double eps_s, double theta,
                                                                 double g0, double dg0,
                                                                 double *dp_deps) {
  double eta = 0.5 * (1.0 + p->e);
  double pk = p->rho_s * eps_s * theta * (1.0 + 4.0 * eta * eps_s * g0);
  double dpk =
      p->rho_s * theta * (1.0 + (1.0 + p->e) * (4.0 * eps_s * g0 + 2.0 * eps_s * eps_s * dg0));
  bool dead = vfb_kin_dead(eps_s, theta);
  *dp_deps = dead ? 0.0 : dpk;
  return dead ? 0.0 : pk;
}

/* eta mu_b (kinetic.c: vfb_lun_bulk_viscosity) */
static inline VFB_ALWAYS_INLINE double
vfb_lun_bulk_viscosity_g0(const vfb_kinetic_params *p, double eps_s, double theta, double g0) {
  bool dead = vfb_kin_dead(eps_s, theta);
  double th = dead ? 0.0 : theta; /* no sqrt of a negative Theta in the unused branch */
  double mu = (4.0 / 3.0) * (1.0 + p->e) * p->rho_s * p->d_p * eps_s * eps_s * g0 * sqrt(th / M_PI);
  return dead ? 0.0 : mu;
}

/* mu_kin with the gas-modified dilute viscosity (kinetic.c: vfb_lun_shear_viscosity) */
static inline VFB_ALWAYS_INLINE double vfb_lun_shear_viscosity_g0(const vfb_kinetic_params *p,
                                                                  double eps_s, double theta,
                                                                  double beta, double g0) {
  bool dead = vfb_kin_dead(eps_s, theta);
  double th = dead ? 1.0 : theta, es = dead ? 1.0 : eps_s; /* finite in the unused branch */
  double eta = 0.5 * (1.0 + p->e);
  double mu_dil = (5.0 / 96.0) * p->rho_s * p->d_p * sqrt(M_PI * th);
  double a = p->rho_s * es * g0 * th;
  double beta_pos = beta > 0 ? beta : 0.0; /* fmax(beta, 0), NaN to 0 (fmax does not vectorize) */
  double mu_star = a * mu_dil / (a + 2.0 * beta_pos * mu_dil / (p->rho_s * es));
  double mu_b = (8.0 / 3.0) * p->rho_s * p->d_p * es * es * g0 * sqrt(th / M_PI);
  double eg = eta * es * g0;
  double mu =
      ((2.0 + VFB_LUN_ALPHA) / 3.0) * (mu_star / (g0 * eta * (2.0 - eta)) * (1.0 + 1.6 * eg) *
                                           (1.0 + 1.6 * (3.0 * eta - 2.0) * eg) +
                                       0.6 * eta * mu_b);
  return dead ? 0.0 : mu;
}

/* local-equilibrium Theta (kinetic.c: vfb_theta_algebraic) */
static inline VFB_ALWAYS_INLINE double vfb_theta_algebraic_g0(const vfb_kinetic_params *p,
                                                              double eps_s, double tr_d,
                                                              double tr_d2, double g0) {
  double e = p->e;
  double k1 = 2.0 * (1.0 + e) * p->rho_s * g0;
  double k3 = 0.5 * p->d_p * p->rho_s *
              (VFB_SQRT_PI / (3.0 * (3.0 - e)) *
                   (0.5 * (3.0 * e + 1.0) + 0.4 * (1.0 + e) * (3.0 * e - 1.0) * eps_s * g0) +
               8.0 * eps_s * g0 * (1.0 + e) / (5.0 * VFB_SQRT_PI));
  double k2 =
      4.0 * p->d_p * p->rho_s * (1.0 + e) * eps_s * g0 / (3.0 * VFB_SQRT_PI) - 2.0 / 3.0 * k3;
  double k4 = 12.0 * (1.0 - e * e) * p->rho_s * g0 / (p->d_p * VFB_SQRT_PI);
  double a = k4 * eps_s, b = k1 * eps_s * tr_d;
  double c = -(k2 * tr_d * tr_d + 2.0 * k3 * tr_d2);
  c = c > 0 ? 0.0 : c; /* round-off: production is non-negative */
  bool no_dissipation = !(a > 0);
  double disc = b * b - 4.0 * a * c;
  double root =
      (-b + sqrt(disc > 0 ? disc : 0)) / (2.0 * (no_dissipation ? 1.0 : a)); /* sqrt(Theta) */
  double theta = root * root;
  theta = theta > VFB_THETA_MAX ? VFB_THETA_MAX : theta;
  theta = root > 0 ? theta : 0.0;
  theta = no_dissipation ? (c < 0 ? VFB_THETA_MAX : 0.0) : theta;
  return eps_s > VFB_EPS_S_TINY ? theta : 0.0;
}

#endif
