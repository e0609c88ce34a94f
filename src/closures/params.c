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

/* [material], [gas]: shared by every stage (defaults: SI Tables S2-S4) */
static const vfb_param_def material_defs[] = {
    /* [material] : the particles (Tables S2, S4) */
    NUM("material", "d_p", "238e-6", 0, 0, POS, "m", "particle diameter (Tables S2/S4: 238 um)"),
    NUM("material", "rho_p", "2500", 0, 0, POS, "kg/m^3", "particle density (Tables S2/S4)"),
    NUM("material", "restitution", "0.97", 0, 1, VFB_P_MIN_OPEN, "-",
        "particle-particle restitution coefficient e in (0,1] (Tables S2/S4)"),
    NUM("material", "phi_deg", "28.5", 0, 90, VFB_P_MIN_OPEN | VFB_P_MAX_OPEN, "deg",
        "angle of internal friction (Table S4)"),
    NUM("material", "phi_w_deg", "12.3", 0, 90, VFB_P_MAX_OPEN, "deg",
        "angle of wall friction (Table S4)"),
    NUM("material", "young_modulus", "1e6", 0, 0, POS, "Pa", "Young's modulus E (Table S2, DEM)"),
    NUM("material", "poisson_ratio", "0.22", 0, 0.5, VFB_P_MAX_OPEN, "-",
        "Poisson's ratio (Table S2, DEM)"),
    NUM("material", "friction_coeff", "0.35", 0, 0, NONNEG, "-",
        "particle friction coefficient mu (Table S2, DEM)"),

    /* [gas] */
    NUM("gas", "rho_g", "1.2", 0, 0, POS, "kg/m^3", "gas density (Tables S2/S4)"),
    NUM("gas", "mu_g", "1.8e-5", 0, 0, POS, "Pa s", "gas viscosity (Tables S2/S4)"),
    NUM("gas", "p_atm", "101325", 0, 0, POS, "Pa", "outlet (freeboard) pressure"),

    {NULL, NULL, 0, NULL, 0, 0, 0, NULL, NULL, NULL},
};

/* [vibration], [flow]: the driving. Off unless a scene switches it on: the
 * vibration amplitude and the gas velocity default to 0 ("physics a scene
 * does not switch on costs nothing"); their Table S4 values are in the
 * docs. */
static const vfb_param_def driving_defs[] = {
    /* [vibration] : oscillating gravity g(t) = 9.81 + (2 pi f)^2 A sin(2 pi f t) */
    NUM("vibration", "frequency", "5", 0, 0, NONNEG, "Hz",
        "vibration frequency f (Table S4: 5 Hz)"),
    NUM("vibration", "amplitude", "0", 0, 0, NONNEG, "m",
        "vibration amplitude A, 0 = off (Table S4: 4.5e-3; Table S2: 8e-3)"),

    /* [flow] : superficial gas velocity at the distributor */
    CHOICE("flow", "mode", "constant", "constant|ramp|pulsed",
           "U(t): constant, linear ramp from u_start to u, or pulsed U_avg - U_amp sin(2 pi f t)"),
    NUM("flow", "u", "0", 0, 0, NONNEG, "m/s", "superficial gas velocity U (or U_avg if pulsed)"),
    NUM("flow", "u_over_umf", "0", 0, 0, NONNEG, "-",
        "U as a multiple of U_mf (overrides u when > 0; Table S4 Fig. S5: 1.37)"),
    NUM("flow", "u_amp", "0", 0, 0, NONNEG, "m/s", "pulsation amplitude U_amp"),
    NUM("flow", "u_amp_over_umf", "0", 0, 0, NONNEG, "-",
        "U_amp as a multiple of U_mf (overrides u_amp when > 0; Fig. S6: 1.25)"),
    NUM("flow", "u_start_over_umf", "2", 0, 0, NONNEG, "-", "ramp: U at t = 0 in units of U_mf"),
    NUM("flow", "frequency", "5", 0, 0, NONNEG, "Hz", "pulsation frequency (Fig. S6: 5 Hz)"),
    CHOICE("flow", "u_mf_model", "wen_yu", "wen_yu|ergun|value|auto",
           "what U_mf is: Wen-Yu, Ergun at bed.eps_s_init, flow.u_mf_value, or measured (auto)"),
    NUM("flow", "u_mf_value", "0.0423", 0, 0, POS, "m/s",
        "U_mf when u_mf_model = value (authors' MFiX case: 0.058/1.37)"),

    {NULL, NULL, 0, NULL, 0, 0, 0, NULL, NULL, NULL},
};

/* Cross-key checks of the driving. */
static int driving_validate(const vfb_scene *sc) {
  if (vfb_scene_given(sc, "flow.u") && vfb_scene_given(sc, "flow.u_over_umf") &&
      vfb_scene_num(sc, "flow.u_over_umf") > 0 && vfb_scene_num(sc, "flow.u") > 0)
    return vfb_scene_fail(sc, "flow.u_over_umf",
                          "both flow.u and flow.u_over_umf are given; allowed: one of them");
  if (vfb_scene_num(sc, "vibration.amplitude") > 0 && vfb_scene_num(sc, "vibration.frequency") <= 0)
    return vfb_scene_fail(sc, "vibration.frequency",
                          "vibration needs a frequency > 0; allowed: frequency > 0 Hz");
  return VFB_SUCCESS;
}

const vfb_param_table vfb_params_material = {"material", material_defs, NULL, NULL};
const vfb_param_table vfb_params_driving = {"driving", driving_defs, driving_validate, NULL};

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
