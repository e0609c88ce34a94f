/**
 * # The core parameter table
 *
 * Keys shared by every stage: the run, the material (SI Tables S2-S4), the gas,
 * the closures (Table S3), the bed and domain, the driving (vibration, gas
 * flow), the grid and the output. Defaults are the SI's continuum case
 * (Table S4) except the driving, which a scene must switch on: the vibration
 * amplitude and the gas velocity default to 0 ("physics a scene does not switch
 * on costs nothing"); their Table S4 values are given in the docs.
 *
 * A stage's own keys sit in its own table (src/<stage>/params.c), listed in
 * `vfb_param_tables` at the end of this file.
 */
#include "core/params_def.h"
#include "core/scene.h"

#include "core/status.h"

#include <math.h>
#include <string.h>

#define POS           (VFB_P_MIN_OPEN | VFB_P_NOMAX)    /* > 0 */
#define NONNEG        (VFB_P_NOMAX)                     /* >= 0 */
#define ANY           (VFB_P_NOMIN | VFB_P_NOMAX)       /* any finite number */
#define FRACTION_OPEN (VFB_P_MIN_OPEN | VFB_P_MAX_OPEN) /* (0,1) */

static const vfb_param_def core_defs[] = {
    /* [run] */
    CHOICE("run", "stage", "closures", "closures|column1d|tfm2d|dem",
           "which solver `vfb run` uses"),
    NUM("run", "t_end", "1", 0, 0, POS, "s", "simulated time"),
    STR("run", "name", "", "run name (default: the scene file's stem); names runs/<name>/"),
    INT("run", "seed", "1", 0, 0, NONNEG, "-", "random seed (GSL mt19937) where a stage draws"),
    NUM("run", "checkpoint_interval", "1", 0, 0, POS, "s", "simulated time between checkpoints"),
    BOOL("run", "progress", "true", "show a progress line with ETA on a terminal"),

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

    /* [bed] and [domain] */
    NUM("bed", "height", "0.106", 0, 0, POS, "m", "initial bed height H_B (Table S4: 106 mm)"),
    NUM("bed", "eps_s_init", "0.55", 0, 1, FRACTION_OPEN, "-",
        "initial solids fraction (Table S4: 0.55)"),
    NUM("domain", "width", "0.2", 0, 0, POS, "m", "domain width L_x (Table S4: 200 mm)"),
    NUM("domain", "height", "0.16", 0, 0, POS, "m", "domain height L_z (Table S4: 160 mm)"),
    NUM("domain", "depth", "0.002", 0, 0, POS, "m", "domain depth L_y (Table S4: 2 mm)"),

    /* [grid] */
    NUM("grid", "dx", "1e-3", 0, 0, POS, "m", "cell size (Table S4: 1 mm)"),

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

    /* [output] */
    NUM("output", "interval", "0.02", 0, 0, POS, "s",
        "simulated time between snapshots (50 per second, the paper's camera rate)"),
    BOOL("output", "fields", "true", "write field snapshots (VTK) where a stage has fields"),
    CHOICE("output", "format", "vti", "vti|vtk-legacy",
           "snapshots as VTK XML (.vti fields, .vtp particles: binary, zlib, with a .pvd "
           "collection of their times) or legacy ASCII VTK (.vtk, readable by eye)"),
    CHOICE("output", "precision", "float64", "float64|float32",
           "output.format = vti: values as Float64 (read back to the bit) or Float32 (half)"),
    CHOICE("output", "compression", "rle", "rle|zlib|none",
           "output.format = vti: deflate's run-length strategy (fast), deflate's default "
           "(level 6: 3 % smaller, 2-3x slower), or none"),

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

    /* [dem] : Table S2 numbers shared with `vfb check` (stage keys in src/dem/params.c) */
    NUM("dem", "dt", "2e-6", 0, 0, POS, "s", "DEM time step (Table S2)"),
    NUM("dem", "dt_cfd", "1e-4", 0, 0, POS, "s", "CFD (gas) time step (Table S2)"),
    NUM("dem", "dt_max_rayleigh", "0.2", 0, 1, VFB_P_MIN_OPEN, "-",
        "largest allowed dt as a fraction of the Rayleigh time"),
    {NULL, NULL, 0, NULL, 0, 0, 0, NULL, NULL, NULL},
};

/* Cross-key checks of the core table. */
static int core_validate(const vfb_scene *sc) {
  /* run.name names the folder runs/<name>/: one plain file name */
  const char *nm = vfb_scene_str(sc, "run.name");
  if (nm[0] && (nm[0] == '.' || nm[strspn(nm, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "0123456789._+-")] != 0))
    return vfb_scene_fail(sc, "run.name",
                          "run.name '%s' is not a plain folder name; allowed: letters, digits and "
                          "._+- (not starting with a dot)",
                          nm);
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
  if (vfb_scene_num(sc, "bed.height") > vfb_scene_num(sc, "domain.height") &&
      !vfb_scene_is(sc, "run.stage", "closures") && !vfb_scene_is(sc, "run.stage", "column1d"))
    return vfb_scene_fail(sc, "bed.height",
                          "the bed (%g m) is taller than the domain (%g m); allowed: bed.height "
                          "<= domain.height",
                          vfb_scene_num(sc, "bed.height"), vfb_scene_num(sc, "domain.height"));
  if (vfb_scene_given(sc, "flow.u") && vfb_scene_given(sc, "flow.u_over_umf") &&
      vfb_scene_num(sc, "flow.u_over_umf") > 0 && vfb_scene_num(sc, "flow.u") > 0)
    return vfb_scene_fail(sc, "flow.u_over_umf",
                          "both flow.u and flow.u_over_umf are given; allowed: one of them");
  if (vfb_scene_num(sc, "vibration.amplitude") > 0 && vfb_scene_num(sc, "vibration.frequency") <= 0)
    return vfb_scene_fail(sc, "vibration.frequency",
                          "vibration needs a frequency > 0; allowed: frequency > 0 Hz");
  return VFB_SUCCESS;
}

static const vfb_param_table core_table = {"core", core_defs, core_validate};

extern const vfb_param_table vfb_params_column1d;
extern const vfb_param_table vfb_params_tfm2d;
extern const vfb_param_table vfb_params_analysis;
extern const vfb_param_table vfb_params_dem;

const vfb_param_table *const vfb_param_tables[] = {
    &core_table,          &vfb_params_column1d, &vfb_params_tfm2d,
    &vfb_params_analysis, &vfb_params_dem,      NULL,
};
