/**
 * # Scene keys of the closures
 *
 * The closures' models and their parameters: [drag], [kinetic] (Lun et al.
 * 1984) and [friction] (Table S3; MFiX forms), and the inputs of the closure
 * table of `vfb closures` ([closures], Fig. 6G). Every stage that uses a
 * closure reads them through vfb_*_from_scene (src/closures/closures_scene.c).
 */
#include "core/params_def.h"
#include "core/scene.h"

#include "core/status.h"

#include <stddef.h>

#define POS           (VFB_P_MIN_OPEN | VFB_P_NOMAX)    /* > 0 */
#define NONNEG        (VFB_P_NOMAX)                     /* >= 0 */
#define ANY           (VFB_P_NOMIN | VFB_P_NOMAX)       /* any finite number */
#define FRACTION_OPEN (VFB_P_MIN_OPEN | VFB_P_MAX_OPEN) /* (0,1) */

static const vfb_param_def closure_model_defs[] = {
    /* [drag] */
    CHOICE("drag", "model", "gidaspow", "gidaspow|gidaspow_blend",
           "Gidaspow (Ergun below eps_g 0.8, Wen-Yu above) or the Huilin-Gidaspow atan blend"),

    /* [kinetic] : Lun et al. (1984) kinetic theory */
    CHOICE("kinetic", "model", "lun", "lun",
           "kinetic theory of the solids stress (Table S4: Lun et al. 1984, MFiX LUN_1984)"),
    CHOICE("kinetic", "radial", "carnahan_starling", "carnahan_starling|ma_ahmadi",
           "radial distribution function g0"),
    CHOICE("kinetic", "theta", "algebraic", "algebraic|pde",
           "granular temperature: local equilibrium (algebraic) or its transport equation"),
    NUM("kinetic", "theta_init", "1e-4", 0, 0, NONNEG, "m^2/s^2",
        "initial granular temperature (pde)"),

    /* [friction] : frictional solids stress (Table S3; MFiX forms) */
    CHOICE("friction", "model", "proposed", "none|schaeffer|srivastava|proposed",
           "frictional model: none, Schaeffer, Srivastava-Sundaresan, proposed (SI Eq. S1)"),
    NUM("friction", "eps_s_max", "0.63", 0, 1, FRACTION_OPEN, "-",
        "maximum packing eps_s,max (Table S3; MFiX 1 - ep_star)"),
    NUM("friction", "eps_s_minf", "0.5", 0, 1, FRACTION_OPEN, "-",
        "onset of friction eps_s,minf (Table S3)"),
    NUM("friction", "a_pc", "1e24", 0, 0, NONNEG, "Pa",
        "packing-pressure constant A_pc (Table S3; MFiX 1e25 dyn/cm^2)"),
    NUM("friction", "n_pc", "10", 0, 0, POS, "-", "packing-pressure exponent n_pc (Table S3)"),
    NUM("friction", "delta", "0.01", 0, 1, FRACTION_OPEN, "-",
        "delta of Eq. S1 and of the S&S linear extension (Table S3)"),
    NUM("friction", "fr", "0.05", 0, 0, POS, "Pa",
        "S&S critical-pressure constant Fr (MFiX 0.5 dyn/cm^2)"),
    NUM("friction", "r", "2", 0, 0, POS, "-", "S&S numerator exponent r (MFiX N_Pc)"),
    NUM("friction", "s", "5", 0, 0, POS, "-", "S&S denominator exponent s (MFiX D_Pc)"),
    NUM("friction", "n_compaction", "1.03", 1, 0, VFB_P_MIN_OPEN | VFB_P_NOMAX, "-",
        "n of Eq. S3 when div(u_s) < 0 (compaction)"),
    NUM("friction", "t1_sharpness", "1e4", 0, 0, POS, "-",
        "slope of the transition factor t1 = (2/pi) atan(k (eps_s - eps_s,minf)) (Eq. S1)"),
    NUM("friction", "mu_max", "100", 0, 0, POS, "Pa s",
        "Schaeffer viscosity cap (MFiX: 1000 poise)"),
    NUM("friction", "zeta_min", "1e-3", 0, 0, POS, "1/s",
        "floor of zeta = sqrt(S:S + Theta/d_p^2) in Eqs. S2, S4 (MFiX has none: 1/0 at rest)"),
    CHOICE("friction", "schaeffer_onset", "eps_s_max", "eps_s_max|eps_s_minf",
           "where Schaeffer's 1e24 (eps_s - eps*)^10 starts: MFiX (eps_s_max) or OpenFOAM "
           "(alphaMinFriction = eps_s_minf)"),

    {NULL, NULL, 0, NULL, 0, 0, 0, NULL, NULL, NULL},
};

static const vfb_param_def closures_defs[] = {
    /* [closures] : the closure table of `vfb closures` (Fig. 6G inputs) */
    NUM("closures", "gamma_dot", "65", 0, 0, NONNEG, "1/s", "shear rate (Fig. 6G: 65 1/s)"),
    NUM("closures", "theta", "1e-4", 0, 0, NONNEG, "m^2/s^2",
        "granular temperature (Fig. 6G: 1e-4)"),
    NUM("closures", "div_u_s", "-10", 0, 0, ANY, "1/s",
        "solids velocity divergence (Fig. 6G: -10, compaction, so n = 1.03)"),
    NUM("closures", "eps_s_from", "0.45", 0, 1, VFB_P_MAX_OPEN, "-", "first eps_s of the table"),
    NUM("closures", "eps_s_to", "0.66", 0, 1, VFB_P_MAX_OPEN, "-", "last eps_s of the table"),
    INT("closures", "points", "421", 2, 100000, 0, "-", "rows of the table"),
    NUM("closures", "slip", "0.05", 0, 0, NONNEG, "m/s", "gas-solid slip speed for the drag table"),

    {NULL, NULL, 0, NULL, 0, 0, 0, NULL, NULL, NULL},
};

/* Cross-key checks of the closures' keys. */
static int closure_models_validate(const vfb_scene *sc) {
  /* a bed starts below the random close packing (the closure table has no bed) */
  if (!vfb_scene_is(sc, "run.stage", "closures") &&
      !(vfb_scene_num(sc, "bed.eps_s_init") < vfb_scene_num(sc, "friction.eps_s_max")))
    return vfb_scene_fail(sc, "bed.eps_s_init",
                          "eps_s_init = %g is not below eps_s_max = %g (the random close "
                          "packing); allowed: eps_s_init < friction.eps_s_max",
                          vfb_scene_num(sc, "bed.eps_s_init"),
                          vfb_scene_num(sc, "friction.eps_s_max"));
  double eps_max = vfb_scene_num(sc, "friction.eps_s_max");
  double eps_minf = vfb_scene_num(sc, "friction.eps_s_minf");
  double delta = vfb_scene_num(sc, "friction.delta");
  if (!(eps_minf < eps_max - delta))
    return vfb_scene_fail(sc, "friction.eps_s_minf",
                          "eps_s_minf = %g must lie below eps_s_max - delta = %g; allowed: "
                          "eps_s_minf < eps_s_max - delta",
                          eps_minf, eps_max - delta);
  if (vfb_scene_num(sc, "closures.eps_s_from") >= vfb_scene_num(sc, "closures.eps_s_to"))
    return vfb_scene_fail(sc, "closures.eps_s_to",
                          "eps_s_to must exceed eps_s_from; allowed: eps_s_from < eps_s_to < 1");
  return VFB_SUCCESS;
}

/* The closure table is no part of a run's physics: a restart may change it. */
static const char *const closures_restart_keys[] = {"closures.*", NULL};

const vfb_param_table vfb_params_closure_models = {"closure_models", closure_model_defs,
                                                   closure_models_validate, NULL};
const vfb_param_table vfb_params_closures = {"closures", closures_defs, NULL,
                                             closures_restart_keys};
