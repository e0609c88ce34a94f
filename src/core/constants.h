/**
 * # Physical and numerical constants
 *
 * One place for every constant that is not a scene parameter. Never type pi by
 * hand: use `M_PI` from <math.h> (needs _GNU_SOURCE or _DEFAULT_SOURCE).
 */
#ifndef VFB_CONSTANTS_H
#define VFB_CONSTANTS_H

#include <math.h>

#define VFB_G0_EARTH 9.81                   /* standard gravity used by the SI [m/s^2] */
#define VFB_SQRT_PI  1.77245385090551602729 /* sqrt(pi) */

/* Guards for degenerate states (named, as in MFiX's SMALL_NUMBER). */
#define VFB_EPS_G_FLOOR   1.0e-3  /* gas fraction floor in drag laws [-] */
#define VFB_EPS_S_RDF_CAP 0.999   /* eps_s at which g0 is frozen (C-S singular at 1) */
#define VFB_EPS_S_TINY    1.0e-12 /* below: treat the solids as absent [-] */
#define VFB_THETA_MAX     100.0   /* algebraic Theta clip, as OpenFOAM [m^2/s^2] */
#define VFB_ZETA_MIN      1.0e-3  /* strain-rate floor in S&S/proposed mu_f [1/s] */

#endif
