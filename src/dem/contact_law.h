/**
 * # Hertz-Mindlin contact, LIGGGHTS form
 *
 * LIGGGHTS 3.x `model hertz tangential history` (normal_model_hertz.h,
 * tangential_model_history.h; reference: docs/closures.md section 9). For a pair
 * with effective radius R*, mass m*, overlap delta and normal n:
 *
 * $$S_n = 2 Y^* \sqrt{R^*\delta},\quad S_t = 8 G^* \sqrt{R^*\delta},\quad
 *   k_n = \tfrac43 Y^* \sqrt{R^*\delta},\quad k_t = S_t$$
 * $$\gamma_n = -2\sqrt{5/6}\,\beta\sqrt{S_n m^*},\quad
 *   \gamma_t = -2\sqrt{5/6}\,\beta\sqrt{S_t m^*},\quad
 *   \beta = \frac{\ln e}{\sqrt{\ln^2 e + \pi^2}}$$
 * $$F_n = (k_n \delta - \gamma_n v_n) n$$ with v_n = v_rel . n (negative on
 * approach); no `limitForce`, so F_n may be slightly attractive as the
 * particles separate, as in LIGGGHTS by default.
 *
 * Tangential: xi += v_t dt, projected back onto the tangent plane;
 * F_t = -k_t xi - gamma_t v_t, capped at mu |F_n|. One deviation from
 * LIGGGHTS 3.x, which tests only the spring part k_t |xi| against mu |F_n|
 * and so lets the damped force exceed the Coulomb limit by gamma_t |v_t|: we
 * cap the whole force as LAMMPS' gran/hooke/history does (see below), so that
 * |F_t| <= mu |F_n| holds at every step. At e = 0.97, gamma_t |v_t| is ~1 % of
 * k_t |xi| and the two forms differ only in sticking contacts near the limit.
 */
#ifndef VFB_DEM_CONTACT_LAW_H
#define VFB_DEM_CONTACT_LAW_H

#include "dem/dem.h"

#include <math.h>

/* The body of vfb_dem_contact, inlined into the force loop (see dem.h for
 * the arguments). Square roots: sqrt(R* delta), its square root (the damping
 * goes as delta^(1/4)), sqrt(m*) and |F_t| only when the Coulomb test needs
 * it. */
static inline double vfb_dem_contact_inline(const vfb_dem_law *law, double y_star, double g_star,
                                            double delta, double r_eff, double m_eff,
                                            const double n[3], const double v_rel[3], double xi[3],
                                            double dt, double f_n[3], double f_t[3]) {
  double sq = sqrt(r_eff * delta);
  double k_n = (4.0 / 3.0) * y_star * sq, k_t = 8.0 * g_star * sq;
  /* gamma = -2 sqrt(5/6) beta sqrt(S m*), S_n = 2 Y* sq, S_t = 8 G* sq */
  double root = sqrt(sq * m_eff);
  double gamma_n =
      root * (y_star == law->y_star ? law->damp_n
                                    : -2.0 * sqrt(5.0 / 6.0) * law->beta * sqrt(2.0 * y_star));
  double gamma_t =
      root * (g_star == law->g_star ? law->damp_t
                                    : -2.0 * sqrt(5.0 / 6.0) * law->beta * sqrt(8.0 * g_star));
  double v_n = v_rel[0] * n[0] + v_rel[1] * n[1] + v_rel[2] * n[2];
  double fn = k_n * delta - gamma_n * v_n;
  for (int k = 0; k < 3; k++) f_n[k] = fn * n[k];

  double v_t[3];
  for (int k = 0; k < 3; k++) v_t[k] = v_rel[k] - v_n * n[k];
  /* shear history: add this step's tangential displacement, then project onto
   * the current tangent plane (the normal turns during the contact) */
  for (int k = 0; k < 3; k++) xi[k] += v_t[k] * dt;
  double xn = xi[0] * n[0] + xi[1] * n[1] + xi[2] * n[2];
  for (int k = 0; k < 3; k++) xi[k] -= xn * n[k];

  /* Coulomb limit on the whole tangential force, damping included (LAMMPS
   * gran/hooke/history form): when |F_t| > mu |F_n| the force is scaled down
   * to mu |F_n| and the spring is reset to what that force implies,
   * xi = -(F_t + gamma_t v_t) / k_t, so that |F_t| <= mu |F_n| at every step. */
  double ft_limit = law->friction * fabs(fn);
  for (int k = 0; k < 3; k++) f_t[k] = -k_t * xi[k] - gamma_t * v_t[k];
  double ft2 = f_t[0] * f_t[0] + f_t[1] * f_t[1] + f_t[2] * f_t[2];
  if (ft2 > ft_limit * ft_limit) {
    double ft_mag = sqrt(ft2);
    double scale = ft_limit / ft_mag;
    for (int k = 0; k < 3; k++) {
      f_t[k] *= scale;
      xi[k] = k_t > 0 ? -(f_t[k] + gamma_t * v_t[k]) / k_t : 0.0;
    }
  }
  /* elastic energy: normal (8/15) Y* sqrt(R*) delta^(5/2) = (2/5) k_n delta^2,
   * tangential k_t |xi|^2 / 2 */
  return 0.4 * k_n * delta * delta + 0.5 * k_t * (xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]);
}

#endif
