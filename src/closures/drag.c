/**
 * # Gidaspow drag and its parts
 *
 * beta is the interphase momentum-exchange coefficient of the "model A"
 * momentum equations (buoyancy through -eps_s grad p); the force on the solids
 * per unit volume is beta (u_g - u_s). Units: kg/(m^3 s).
 * Source: Gidaspow (1994), *Multiphase Flow and Fluidization*, as coded in MFiX
 * `drag_gs.f: DRAG_GIDASPOW` (Ding & Gidaspow 1990, the SI's ref. 3).
 */
#include "closures/closures.h"

#include "core/constants.h"
#include "core/vectorize.h"
#include "core/vmath.h"

#include <math.h>

static double clamp_eps_g(double eps_g) {
  if (!(eps_g > VFB_EPS_G_FLOOR)) return VFB_EPS_G_FLOOR;
  return eps_g > 1.0 ? 1.0 : eps_g;
}

/**
 * ## Ergun (dense branch, eps_g <= 0.8)
 * $$\beta = 150 \frac{\varepsilon_s^2 \mu_g}{\varepsilon_g d_p^2}
 *          + 1.75 \frac{\varepsilon_s \rho_g |u_g - u_s|}{d_p}$$
 * Ergun (1952), Chem. Eng. Prog. 48, 89; MFiX drag_gs.f. eps_g is floored at
 * VFB_EPS_G_FLOOR so that a fully packed cell stays finite.
 */
double vfb_drag_ergun(const vfb_drag_params *p, double eps_g, double slip) {
  eps_g = clamp_eps_g(eps_g);
  double eps_s = 1.0 - eps_g;
  if (eps_s <= 0) return 0.0;
  slip = fabs(slip);
  return 150.0 * eps_s * eps_s * p->mu_g / (eps_g * p->d_p * p->d_p) +
         1.75 * eps_s * p->rho_g * slip / p->d_p;
}

/**
 * ## Wen-Yu (dilute branch, eps_g > 0.8)
 * $$\beta = \tfrac34 C_d \frac{\varepsilon_s \varepsilon_g \rho_g |u_g - u_s|}{d_p}
 *          \varepsilon_g^{-2.65},\quad
 *   C_d = \frac{24}{Re}(1 + 0.15 Re^{0.687})\ (Re \le 1000),\ 0.44\ \text{above},\quad
 *   Re = \frac{d_p |u_g - u_s| \rho_g \varepsilon_g}{\mu_g}$$
 * Wen & Yu (1966), Chem. Eng. Prog. Symp. Ser. 62, 100; Schiller-Naumann C_d.
 * Written with C_d Re, so that the Stokes limit at zero slip is exact:
 * beta = (3/4) (C_d Re) mu_g eps_s eps_g^-2.65 / d_p^2 (MFiX returns 0 at
 * Re = 0, a singular-limit artefact; we return the limit).
 */
double vfb_drag_wen_yu(const vfb_drag_params *p, double eps_g, double slip) {
  eps_g = clamp_eps_g(eps_g);
  double eps_s = 1.0 - eps_g;
  if (eps_s <= 0) return 0.0;
  double re = p->d_p * fabs(slip) * p->rho_g * eps_g / p->mu_g;
  double cd_re = re <= 1000.0 ? 24.0 * (1.0 + 0.15 * pow(re, 0.687)) : 0.44 * re;
  return 0.75 * cd_re * p->mu_g * eps_s * pow(eps_g, -2.65) / (p->d_p * p->d_p);
}

/**
 * ## Gidaspow: Ergun for eps_g <= 0.8, Wen-Yu above
 * The switch makes beta jump by 2-12 % at eps_g = 0.8 for these particles.
 */
double vfb_drag_gidaspow(const vfb_drag_params *p, double eps_g, double slip) {
  return eps_g <= 0.8 ? vfb_drag_ergun(p, eps_g, slip) : vfb_drag_wen_yu(p, eps_g, slip);
}

/**
 * ## Huilin-Gidaspow blend
 * $$\varphi_{gs} = \frac{\arctan(262.5(\varepsilon_g - 0.8))}{\pi} + \frac12,\quad
 *   \beta = (1 - \varphi_{gs})\beta_{Ergun} + \varphi_{gs}\beta_{Wen-Yu}$$
 * Huilin & Gidaspow (2003), Ind. Eng. Chem. Res. 42, 2390; MFiX GIDASPOW_BLEND.
 */
double vfb_drag_blend_weight(double eps_g) { return atan(262.5 * (eps_g - 0.8)) / M_PI + 0.5; }

double vfb_drag_gidaspow_blend(const vfb_drag_params *p, double eps_g, double slip) {
  double w = vfb_drag_blend_weight(clamp_eps_g(eps_g));
  return (1.0 - w) * vfb_drag_ergun(p, eps_g, slip) + w * vfb_drag_wen_yu(p, eps_g, slip);
}

double vfb_drag_beta(vfb_drag_model model, const vfb_drag_params *p, double eps_g, double slip) {
  switch (model) {
  case VFB_DRAG_GIDASPOW: return vfb_drag_gidaspow(p, eps_g, slip);
  case VFB_DRAG_GIDASPOW_BLEND: return vfb_drag_gidaspow_blend(p, eps_g, slip);
  }
  return NAN; /* unknown model: a programming error the tests catch */
}

/**
 * ## beta of a row of faces or cells (vfb_drag_beta_n)
 * The formulas above, evaluated for n values in blocks on the stack. For
 * Gidaspow, Ergun's values as vfb_drag_ergun's (to the bit); the Wen-Yu
 * values gathered, their powers Re^0.687 and eps_g^-2.65 through libmvec's
 * vector pow (core/vmath.h: each within 1 ulp of pow). The blend keeps the
 * scalar path (its arctan).
 */
void vfb_drag_beta_n(vfb_drag_model model, const vfb_drag_params *p, int n, const double *eps_g,
                     const double *slip, double *beta) {
  if (model != VFB_DRAG_GIDASPOW) {
    for (int i = 0; i < n; i++) beta[i] = vfb_drag_beta(model, p, eps_g[i], slip[i]);
    return;
  }
  enum { BLOCK = 64 };
  const double d2 = p->d_p * p->d_p, d_p = p->d_p, mu_g = p->mu_g, rho_g = p->rho_g;
  for (int i0 = 0; i0 < n; i0 += BLOCK) {
    int m = n - i0 < BLOCK ? n - i0 : BLOCK;
    /* Ergun where eps_g <= 0.8 (the switch on eps_g as given, as
       vfb_drag_gidaspow); the others gathered for the powers */
    double eg[BLOCK], re[BLOCK], re_pow[BLOCK], eg_pow[BLOCK];
    double e_b[BLOCK], re_b[BLOCK];
    double is_dilute[BLOCK];
    int dilute[BLOCK] = {0}, nd = 0;
    /* every cell's Ergun value and Reynolds number in a vector loop (the
       divisions), then the dilute cells gathered: the same numbers as cell
       by cell */
    VFB_SIMD
    for (int b = 0; b < m; b++) {
      double x = eps_g[i0 + b];
      double e = x > VFB_EPS_G_FLOOR ? x : VFB_EPS_G_FLOOR; /* clamp_eps_g as selects */
      e = e > 1.0 ? 1.0 : e;
      double eps_s = 1.0 - e, s = fabs(slip[i0 + b]);
      double ergun =
          150.0 * eps_s * eps_s * mu_g / (e * d_p * d_p) + 1.75 * eps_s * rho_g * s / d_p;
      /* the flags as doubles (as ints or bools, gcc left the loop scalar) */
      double solids = eps_s > 0 ? 1.0 : 0.0, dense = x <= 0.8 ? 1.0 : 0.0;
      beta[i0 + b] = solids * dense > 0 ? ergun : 0.0;
      is_dilute[b] = solids * (1.0 - dense);
      e_b[b] = e;
      re_b[b] = d_p * s * rho_g * e / mu_g;
    }
    for (int b = 0; b < m; b++)
      if (is_dilute[b] > 0) {
        dilute[nd] = i0 + b;
        eg[nd] = e_b[b];
        re[nd] = re_b[b];
        nd++;
      }
    vfb_vpow1(nd, re, 0.687, re_pow);
    vfb_vpow1(nd, eg, -2.65, eg_pow);
    for (int d = 0; d < nd; d++) {
      double cd_re = re[d] <= 1000.0 ? 24.0 * (1.0 + 0.15 * re_pow[d]) : 0.44 * re[d];
      beta[dilute[d]] = 0.75 * cd_re * p->mu_g * (1.0 - eg[d]) * eg_pow[d] / d2;
    }
  }
}
