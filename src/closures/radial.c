/**
 * # Radial distribution function g0 at contact
 */
#include "closures/closures.h"

#include "closures/kinetic_inline.h"
#include "core/constants.h"

#include <math.h>

/**
 * ## Carnahan-Starling
 * $$g_0 = \frac{1 - \varepsilon_s/2}{(1 - \varepsilon_s)^3},\qquad
 *   \frac{dg_0}{d\varepsilon_s} = \frac{2.5 - \varepsilon_s}{(1-\varepsilon_s)^4}$$
 * Carnahan & Starling (1969), J. Chem. Phys. 51, 635; MFiX rdf_mod.f. Finite
 * at eps_s,max (13.5 at 0.63), singular at 1: frozen above VFB_EPS_S_RDF_CAP.
 */
double vfb_g0_carnahan_starling(double eps_s) { return vfb_g0_cs_inline(eps_s); }

double vfb_dg0_carnahan_starling(double eps_s) { return vfb_dg0_cs_inline(eps_s); }

/**
 * ## Ma-Ahmadi
 * $$g_0 = \frac{1 + 2.5x + 4.5094x^2 + 4.515439x^3}{[1 - (x/0.64356)^3]^{0.678021}},
 *   \quad x = \min(\varepsilon_s, 0.643)$$
 * Ma & Ahmadi (1986), J. Chem. Phys. 84, 3449, as coded in MFiX rdf_mod.f
 * (x^2 coefficient 4.5094 there; other write-ups quote 4.5904, which we could
 * not check against the paper, so we keep MFiX's). The clip at 0.643 keeps it
 * finite below its singularity at 0.64356.
 */
double vfb_g0_ma_ahmadi(double eps_s) {
  double x = vfb_rdf_clamp(eps_s);
  if (x > 0.643) x = 0.643;
  double num = 1.0 + 2.5 * x + 4.5094 * x * x + 4.515439 * x * x * x;
  double r = x / 0.64356;
  return num / pow(1.0 - r * r * r, 0.678021);
}

double vfb_g0(vfb_rdf_model model, double eps_s) {
  switch (model) {
  case VFB_RDF_CARNAHAN_STARLING: return vfb_g0_carnahan_starling(eps_s);
  case VFB_RDF_MA_AHMADI: return vfb_g0_ma_ahmadi(eps_s);
  }
  return NAN;
}
