/**
 * # Schaeffer (1987) frictional stress, MFiX form
 *
 * Schaeffer (1987), J. Differ. Equations 66, 19 (the SI's ref. 6), as coded in
 * MFiX `calc_p_star.f` and `calc_mu_s.f: friction_schaeffer`:
 * $$P^* = A_{pc}\,\max(0, \varepsilon_s - \varepsilon^*)^{n_{pc}},\qquad
 *   \mu_f = \min\Big(\frac{P^*\sin\phi}{\dot\gamma},\ \mu_{max}\Big),\quad
 *   \dot\gamma = \sqrt{2\,\mathbf S:\mathbf S}$$
 * with A_pc = 1e24 Pa (MFiX: 1e25 dyn/cm^2), n_pc = 10, eps* = eps_s,max = 0.63
 * (MFiX; OpenFOAM starts at alphaMinFriction = eps_s,minf: scene option
 * friction.schaeffer_onset) and mu_max = 100 Pa s (MFiX: 1000 poise).
 * MFiX's form P* sin^2(phi) / sqrt(4 sin^2(phi) I2D), I2D = S:S/2, is the same
 * mu_f. The pressure depends on packing alone, not on the strain; Theta is
 * not used. lambda_f = 0.
 */
#include "closures/closures.h"

#include <math.h>

double vfb_p_star_schaeffer(const vfb_friction_params *p, double eps_s, double *dp) {
  double onset = p->schaeffer_onset_minf ? p->eps_s_minf : p->eps_s_max;
  double x = eps_s - onset;
  if (!(x > 0)) {
    if (dp) *dp = 0.0;
    return 0.0;
  }
  double xn1 = vfb_pow_whole(x, p->n_pc - 1.0);
  if (dp) *dp = p->a_pc * p->n_pc * xn1;
  return p->a_pc * xn1 * x;
}

vfb_friction_out vfb_friction_schaeffer(const vfb_friction_params *p, double eps_s,
                                        const vfb_strain *st) {
  vfb_friction_out o = {0};
  o.p_c = o.p_f = vfb_p_star_schaeffer(p, eps_s, &o.dp_f_deps);
  double sin_phi = sin(p->phi);
  double gamma_dot = sqrt(2.0 * fmax(st->sds, 0.0));
  /* mu = P* sin(phi)/gamma_dot, capped; written so that gamma_dot = 0 is safe */
  if (o.p_f * sin_phi >= p->mu_max * gamma_dot)
    o.mu_f = o.p_f > 0 ? p->mu_max : 0.0;
  else
    o.mu_f = o.p_f * sin_phi / gamma_dot;
  return o;
}
