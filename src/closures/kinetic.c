/**
 * # Lun et al. (1984) kinetic theory, as MFiX codes it (KT_TYPE = LUN_1984)
 *
 * Lun, Savage, Jeffrey & Chepurniy (1984), J. Fluid Mech. 140, 223 (the SI's
 * ref. 8), in the form of MFiX `calc_mu_s.f: gt_pde_lun` with
 * eta = (1 + e)/2 and the Johnson-Jackson factor (2 + alpha)/3, alpha = 1.6.
 * Theta is the granular temperature [m^2/s^2]; every function returns 0 for
 * Theta <= 0 or eps_s <= VFB_EPS_S_TINY, where the kinetic stresses vanish.
 */
#include "closures/closures.h"

#include "closures/kinetic_inline.h"
#include "core/constants.h"

#include <math.h>

/* the formulas themselves: kinetic_inline.h (one copy, also inlined by the
   two-fluid solver's vectorized loops) */

/* dg0/deps_s: Carnahan-Starling's, or a central difference (Ma-Ahmadi) */
static double dg0_at(const vfb_kinetic_params *p, double eps_s) {
  if (p->rdf == VFB_RDF_CARNAHAN_STARLING) return vfb_dg0_carnahan_starling(eps_s);
  double h = 1e-6;
  return (vfb_g0(p->rdf, eps_s + h) - vfb_g0(p->rdf, eps_s - h)) / (2 * h);
}

/**
 * ## Granular pressure
 * $$p_{kin} = \rho_s \varepsilon_s \Theta\,(1 + 4\eta\,\varepsilon_s g_0),
 *   \quad \eta = (1+e)/2$$
 */
static double p_kin_at(const vfb_kinetic_params *p, double eps_s, double theta, double g0) {
  double dp;
  return vfb_lun_pressure_slope_g0(p, eps_s, theta, g0, 0.0, &dp);
}

double vfb_lun_pressure(const vfb_kinetic_params *p, double eps_s, double theta) {
  if (vfb_kin_dead(eps_s, theta)) return 0.0;
  return p_kin_at(p, eps_s, theta, vfb_g0(p->rdf, eps_s));
}

/**
 * ## d p_kin / d eps_s at fixed Theta
 * $$\rho_s\Theta\,[1 + (1+e)(4\varepsilon_s g_0 + 2\varepsilon_s^2 g_0')]$$
 * (OpenFOAM's `granularPressureCoeffPrime`); g0' from Carnahan-Starling, or a
 * central difference for Ma-Ahmadi.
 */
static double dp_kin_at(const vfb_kinetic_params *p, double eps_s, double theta, double g0) {
  double dp;
  vfb_lun_pressure_slope_g0(p, eps_s, theta, g0, dg0_at(p, eps_s), &dp);
  return dp;
}

double vfb_lun_dpressure_deps(const vfb_kinetic_params *p, double eps_s, double theta) {
  if (vfb_kin_dead(eps_s, theta)) return 0.0;
  return dp_kin_at(p, eps_s, theta, vfb_g0(p->rdf, eps_s));
}

/* p_kin and d p_kin / d eps_s together, with one g0 (the Newton of the
 * two-fluid solver evaluates both in every cell of every iteration). */
double vfb_lun_pressure_slope(const vfb_kinetic_params *p, double eps_s, double theta,
                              double *dp_deps) {
  *dp_deps = 0.0;
  if (vfb_kin_dead(eps_s, theta)) return 0.0;
  double g0 = vfb_g0(p->rdf, eps_s);
  return vfb_lun_pressure_slope_g0(p, eps_s, theta, g0, dg0_at(p, eps_s), dp_deps);
}

/**
 * ## Bulk viscosity
 * $$\eta\mu_b = \tfrac43 (1+e)\,\rho_s d_p \varepsilon_s^2 g_0 \sqrt{\Theta/\pi}$$
 * (MFiX: mu_b = (256/(5 pi)) mu_dil eps_s^2 g0 with mu_dil = (5/96) rho_s d_p
 * sqrt(pi Theta); the stress carries eta mu_b.)
 */
double vfb_lun_bulk_viscosity(const vfb_kinetic_params *p, double eps_s, double theta) {
  if (vfb_kin_dead(eps_s, theta)) return 0.0;
  return vfb_lun_bulk_viscosity_g0(p, eps_s, theta, vfb_g0(p->rdf, eps_s));
}

/**
 * ## Shear viscosity
 * $$\mu_{dil} = \tfrac{5}{96}\rho_s d_p\sqrt{\pi\Theta},\quad
 *   \mu^* = \frac{\rho_s\varepsilon_s g_0\Theta\,\mu_{dil}}
 *               {\rho_s\varepsilon_s g_0\Theta + 2\beta\mu_{dil}/(\rho_s\varepsilon_s)}$$
 * $$\mu_{kin} = \frac{2+\alpha}{3}\Big[\frac{\mu^*}{g_0\eta(2-\eta)}
 *   (1 + \tfrac85\eta\varepsilon_s g_0)(1 + \tfrac85\eta(3\eta-2)\varepsilon_s g_0)
 *   + \tfrac35\eta\mu_b\Big],\quad \mu_b = \tfrac83\rho_s d_p\varepsilon_s^2 g_0\sqrt{\Theta/\pi}$$
 * beta is the drag coefficient [kg/(m^3 s)] (mu* is the gas-modified dilute
 * viscosity of Gidaspow 1994; beta = 0 gives the plain Lun viscosity).
 */
double vfb_lun_shear_viscosity(const vfb_kinetic_params *p, double eps_s, double theta,
                               double beta) {
  if (vfb_kin_dead(eps_s, theta)) return 0.0;
  return vfb_lun_shear_viscosity_g0(p, eps_s, theta, beta, vfb_g0(p->rdf, eps_s));
}

/**
 * ## Granular conductivity
 * $$\kappa_{dil} = \frac{75\rho_s d_p\sqrt{\pi\Theta}}{48\eta(41-33\eta)},\quad
 *   \kappa^* = \frac{\rho_s\varepsilon_s g_0\Theta\,\kappa_{dil}}
 *               {\rho_s\varepsilon_s g_0\Theta + \tfrac65\beta\kappa_{dil}/(\rho_s\varepsilon_s)}$$
 * $$k_s = \frac{\kappa^*}{g_0}\Big[(1+\tfrac{12}{5}\eta\varepsilon_s g_0)
 *   (1+\tfrac{12}{5}\eta^2(4\eta-3)\varepsilon_s g_0)
 *   + \tfrac{64}{25\pi}(41-33\eta)(\eta\varepsilon_s g_0)^2\Big]$$
 */
double vfb_lun_conductivity(const vfb_kinetic_params *p, double eps_s, double theta, double beta) {
  if (vfb_kin_dead(eps_s, theta)) return 0.0;
  double eta = 0.5 * (1.0 + p->e), g0 = vfb_g0(p->rdf, eps_s);
  double k_dil = 75.0 * p->rho_s * p->d_p * sqrt(M_PI * theta) / (48.0 * eta * (41.0 - 33.0 * eta));
  double a = p->rho_s * eps_s * g0 * theta;
  double k_star = a * k_dil / (a + 1.2 * fmax(beta, 0.0) * k_dil / (p->rho_s * eps_s));
  double eg = eta * eps_s * g0;
  return (k_star / g0) *
         ((1.0 + 2.4 * eg) * (1.0 + 2.4 * eta * eta * (4.0 * eta - 3.0) * eps_s * g0) +
          (64.0 / (25.0 * M_PI)) * (41.0 - 33.0 * eta) * eg * eg);
}

/**
 * ## Collisional dissipation
 * $$\gamma = \frac{12(1-e^2)\rho_s\varepsilon_s^2 g_0\Theta^{3/2}}{d_p\sqrt\pi}$$
 */
double vfb_lun_dissipation(const vfb_kinetic_params *p, double eps_s, double theta) {
  if (vfb_kin_dead(eps_s, theta)) return 0.0;
  double g0 = vfb_g0(p->rdf, eps_s);
  return 12.0 * (1.0 - p->e * p->e) * p->rho_s * eps_s * eps_s * g0 * theta * sqrt(theta) /
         (p->d_p * VFB_SQRT_PI);
}

/**
 * ## Algebraic (local-equilibrium) Theta
 * Production = dissipation (Syamlal 1987; MFiX `gt_algebraic`):
 * $$K_1 = 2(1+e)\rho_s g_0,\ 
 *   K_3 = \frac{d_p\rho_s}{2}\Big\{\frac{\sqrt\pi}{3(3-e)}\big[\tfrac{3e+1}{2}
 *        + \tfrac25(1+e)(3e-1)\varepsilon_s g_0\big] + \frac{8\varepsilon_s g_0(1+e)}{5\sqrt\pi}\Big\}$$
 * $$K_2 = \frac{4 d_p\rho_s(1+e)\varepsilon_s g_0}{3\sqrt\pi} - \tfrac23 K_3,\ 
 *   K_4 = \frac{12(1-e^2)\rho_s g_0}{d_p\sqrt\pi}$$
 * $$\sqrt\Theta = \frac{-K_1\varepsilon_s\,\mathrm{tr}D
 *   + \sqrt{K_1^2\varepsilon_s^2(\mathrm{tr}D)^2 + 4K_4\varepsilon_s
 *     [K_2(\mathrm{tr}D)^2 + 2K_3\,\mathrm{tr}(D^2)]}}{2K_4\varepsilon_s}$$
 * tr_d2 = tr(D.D) [1/s^2]. Clipped to [0, VFB_THETA_MAX]; e = 1 (no
 * dissipation, K4 = 0) returns VFB_THETA_MAX wherever there is shear.
 */
double vfb_theta_algebraic(const vfb_kinetic_params *p, double eps_s, double tr_d, double tr_d2) {
  if (!(eps_s > VFB_EPS_S_TINY)) return 0.0;
  return vfb_theta_algebraic_g0(p, eps_s, tr_d, tr_d2, vfb_g0(p->rdf, eps_s));
}
