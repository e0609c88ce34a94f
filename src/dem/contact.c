/**
 * # Hertz-Mindlin contact: the law's constants and time scales
 *
 * The contact force itself is vfb_dem_contact_inline (dem/contact_law.h).
 */
#include "dem/dem.h"
#include "dem/contact_law.h"

#include <math.h>

void vfb_dem_law_init(vfb_dem_law *law) {
  double e = law->restitution, nu = law->poisson, E = law->young;
  law->y_star = E / (2.0 * (1.0 - nu * nu));
  law->g_star = E / (4.0 * (2.0 - nu) * (1.0 + nu));
  law->y_star_wall = law->y_star;
  law->g_star_wall = law->g_star;
  law->beta = e >= 1.0 ? 0.0 : log(e) / sqrt(log(e) * log(e) + M_PI * M_PI);
  law->damp_n = -2.0 * sqrt(5.0 / 6.0) * law->beta * sqrt(2.0 * law->y_star);
  law->damp_t = -2.0 * sqrt(5.0 / 6.0) * law->beta * sqrt(8.0 * law->g_star);
}

double vfb_dem_contact(const vfb_dem_law *law, double y_star, double g_star, double delta,
                       double r_eff, double m_eff, const double n[3], const double v_rel[3],
                       double xi[3], double dt, double f_n[3], double f_t[3]) {
  return vfb_dem_contact_inline(law, y_star, g_star, delta, r_eff, m_eff, n, v_rel, xi, dt, f_n,
                                f_t);
}

double vfb_dem_rayleigh_time(double radius, double rho_p, double young, double poisson) {
  double shear_modulus = young / (2.0 * (1.0 + poisson));
  return M_PI * radius * sqrt(rho_p / shear_modulus) / (0.1631 * poisson + 0.8766);
}

double vfb_dem_hertz_time(double m_eff, double r_eff, double y_star, double v) {
  return 2.87 * pow(m_eff * m_eff / (r_eff * y_star * y_star * v), 0.2);
}
