/**
 * # Srivastava & Sundaresan (2003) critical-state pressure, MFiX form
 *
 * Srivastava & Sundaresan (2003), Powder Technol. 129, 72 (the SI's ref. 7),
 * as MFiX `calc_mu_s.f: Friction_princeton` codes it:
 * $$p_c = F_r\frac{(\varepsilon_s - \varepsilon_{s,minf})^r}{(\varepsilon_{s,max} - \varepsilon_s)^s}
 *   \quad (\varepsilon_{s,minf} < \varepsilon_s \le \varepsilon_{s,max} - \delta)$$
 * and beyond eps_s,max - delta the tangent line (value and slope continuous),
 * which removes the singularity at eps_s,max:
 * $$p_c = p_c(\varepsilon_{s,max}-\delta) + p_c'(\varepsilon_{s,max}-\delta)
 *         (\varepsilon_s - \varepsilon_{s,max} + \delta)$$
 * Fr = 0.05 Pa, r = 2, s = 5 (MFiX constant_mod.f). p_c depends on packing
 * alone; p_f and mu_f follow from Eqs. S2-S4 (friction.c) with
 * zeta = sqrt(S:S + Theta/d_p^2) (MFiX SAVAGE = 2).
 */
#include "closures/closures.h"

#include <math.h>

static double pc_branch(const vfb_friction_params *p, double x, double *dp) {
  double a = x - p->eps_s_minf, b = p->eps_s_max - x;
  double pc = p->fr * pow(a, p->r) / pow(b, p->s);
  if (dp)
    *dp = p->fr *
          (p->r * pow(a, p->r - 1.0) / pow(b, p->s) + p->s * pow(a, p->r) / pow(b, p->s + 1.0));
  return pc;
}

double vfb_p_c_srivastava(const vfb_friction_params *p, double eps_s, double *dp) {
  if (!(eps_s > p->eps_s_minf)) {
    if (dp) *dp = 0.0;
    return 0.0;
  }
  double x_lin = p->eps_s_max - p->delta;
  if (eps_s <= x_lin) return pc_branch(p, eps_s, dp);
  double slope;
  double pc0 = pc_branch(p, x_lin, &slope);
  if (dp) *dp = slope;
  return pc0 + slope * (eps_s - x_lin);
}

vfb_friction_out vfb_friction_srivastava(const vfb_friction_params *p, double eps_s,
                                         const vfb_strain *st) {
  double dp_c;
  double p_c = vfb_p_c_srivastava(p, eps_s, &dp_c);
  return vfb_friction_critical_state(p, p_c, dp_c, st);
}
