/**
 * # The proposed critical-state pressure (Guo et al. 2021, SI Eq. S1)
 *
 * $$p_c = \begin{cases}
 *   \dfrac{K}{\delta^2} + A_{pc}(\varepsilon_s + \delta - \varepsilon_{s,max})^{n_{pc}}
 *       & \varepsilon_s > \varepsilon_{s,max} - \delta\\[1ex]
 *   t_1\dfrac{K}{(\varepsilon_{s,max} - \varepsilon_s)^2}
 *       & \varepsilon_{s,minf} \le \varepsilon_s \le \varepsilon_{s,max} - \delta\\[1ex]
 *   0 & \varepsilon_s < \varepsilon_{s,minf}\end{cases}$$
 * $$K = \rho_p\,[(\varepsilon_{s,max} - \varepsilon_{s,minf})\,\dot\gamma\,d_p]^2,\quad
 *   t_1 = \tfrac{2}{\pi}\arctan[10^4(\varepsilon_s - \varepsilon_{s,minf})]$$
 * (SI Eq. S1; Eq. 11 of the main text is the dilatancy law eps_s = eps_s,max -
 * (eps_s,max - eps_s,minf) I, I = gamma_dot d_p / sqrt(p/rho_p), solved for p;
 * Pouliquen et al. 2006). gamma_dot = sqrt(2 S:S), without the Theta term, as
 * the authors' `Friction_guo_boyce` codes it. The pressure grows with the
 * shear rate; a bed at rest has no frictional pressure below eps_s,max - delta.
 * Continuity: at eps_s,minf through t1 (0 there); at eps_s,max - delta the
 * branches differ by the factor 1 - t1 (about 5e-4 relative). The slope of the
 * packing term starts at zero there (a kink). dp_c/deps_s as `calc_k_cp.f`.
 */
#include "closures/closures.h"

#include <math.h>

double vfb_p_c_proposed(const vfb_friction_params *p, double eps_s, double gamma_dot, double *dp) {
  if (!(eps_s >= p->eps_s_minf)) {
    if (dp) *dp = 0.0;
    return 0.0;
  }
  double span = (p->eps_s_max - p->eps_s_minf) * gamma_dot * p->d_p;
  double k = p->rho_p * span * span;
  double x_pack = p->eps_s_max - p->delta;
  if (eps_s > x_pack) {
    double x = eps_s - x_pack;
    double xn1 = vfb_pow_whole(x, p->n_pc - 1.0);
    if (dp) *dp = p->a_pc * p->n_pc * xn1;
    return k / (p->delta * p->delta) + p->a_pc * xn1 * x;
  }
  double u = p->t1_sharpness * (eps_s - p->eps_s_minf);
  double t1 = (2.0 / M_PI) * atan(u);
  double gap = p->eps_s_max - eps_s;
  double pc = t1 * k / (gap * gap);
  if (dp) {
    double dt1 = (2.0 / M_PI) * p->t1_sharpness / (1.0 + u * u);
    *dp = dt1 * k / (gap * gap) + 2.0 * t1 * k / (gap * gap * gap);
  }
  return pc;
}

vfb_friction_out vfb_friction_proposed(const vfb_friction_params *p, double eps_s,
                                       const vfb_strain *st) {
  double dp_c;
  double gamma_dot = sqrt(2.0 * fmax(st->sds, 0.0));
  double p_c = vfb_p_c_proposed(p, eps_s, gamma_dot, &dp_c);
  return vfb_friction_critical_state(p, p_c, dp_c, st);
}
