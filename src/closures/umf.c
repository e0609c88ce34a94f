/**
 * # Minimum fluidization and particle time scales
 */
#include "closures/closures.h"

#include "core/constants.h"

#include <math.h>

/**
 * ## Archimedes number
 * $$Ar = \frac{\rho_g(\rho_p - \rho_g) g d_p^3}{\mu_g^2}$$
 */
double vfb_archimedes(const vfb_umf_params *p) {
  return p->rho_g * (p->rho_p - p->rho_g) * p->g * p->d_p * p->d_p * p->d_p / (p->mu_g * p->mu_g);
}

/**
 * ## Wen-Yu correlation
 * $$Re_{mf} = \sqrt{33.7^2 + 0.0408\,Ar} - 33.7,\quad U_{mf} = \frac{Re_{mf}\mu_g}{\rho_g d_p}$$
 * Wen & Yu (1966), AIChE J. 12, 610; Kunii & Levenspiel (1991) ch. 3.
 * Written as 0.0408 Ar / (sqrt(33.7^2 + 0.0408 Ar) + 33.7) to avoid
 * cancellation for fine particles.
 */
double vfb_umf_wen_yu(const vfb_umf_params *p) {
  double ar = vfb_archimedes(p);
  double c1 = 33.7, c2 = 0.0408;
  double re = c2 * ar / (sqrt(c1 * c1 + c2 * ar) + c1);
  return re * p->mu_g / (p->rho_g * p->d_p);
}

/**
 * ## Ergun force balance at eps_s,mf
 * Gidaspow's dense drag (Ergun) equal to the buoyant weight of a bed at rest,
 * U = eps_g u_g:
 * $$(1-\varepsilon)(\rho_p - \rho_g) g = 150\frac{(1-\varepsilon)^2\mu_g U}{\varepsilon^3 d_p^2}
 *   + 1.75\frac{(1-\varepsilon)\rho_g U^2}{\varepsilon^3 d_p},\quad \varepsilon = \varepsilon_g$$
 * a quadratic A U^2 + B U + C = 0 solved as U = -2C / (B + sqrt(B^2 - 4AC)).
 */
double vfb_umf_ergun(const vfb_umf_params *p, double eps_s_mf) {
  double eg = 1.0 - eps_s_mf, eg3 = eg * eg * eg;
  double a = 1.75 * p->rho_g / (eg3 * p->d_p);
  double b = 150.0 * eps_s_mf * p->mu_g / (eg3 * p->d_p * p->d_p);
  double c = -(p->rho_p - p->rho_g) * p->g;
  return -2.0 * c / (b + sqrt(b * b - 4.0 * a * c));
}

/** ## Stokes relaxation time  $\tau_p = \rho_p d_p^2/(18\mu_g)$ */
double vfb_particle_relaxation_time(const vfb_umf_params *p) {
  return p->rho_p * p->d_p * p->d_p / (18.0 * p->mu_g);
}

/**
 * ## Terminal velocity (Schiller-Naumann drag of a single sphere)
 * Solves (pi/6) d^3 (rho_p - rho_g) g = (pi/8) C_d rho_g d^2 u^2 by bisection
 * on u, C_d = 24/Re (1 + 0.15 Re^0.687) (0.44 above Re = 1000).
 */
double vfb_terminal_velocity(const vfb_umf_params *p) {
  double lo = 0.0, hi = 100.0;
  for (int it = 0; it < 200; it++) {
    double u = 0.5 * (lo + hi);
    double re = p->rho_g * u * p->d_p / p->mu_g;
    double cd_re = re <= 1000 ? 24.0 * (1.0 + 0.15 * pow(re, 0.687)) : 0.44 * re;
    /* drag = (pi/8) Cd rho u^2 d^2 = (pi/8) (Cd Re) mu u d */
    double drag = M_PI / 8.0 * cd_re * p->mu_g * u * p->d_p;
    double weight = M_PI / 6.0 * p->d_p * p->d_p * p->d_p * (p->rho_p - p->rho_g) * p->g;
    if (drag > weight)
      hi = u;
    else
      lo = u;
  }
  return 0.5 * (lo + hi);
}
