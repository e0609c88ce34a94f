/**
 * # The common parameter tables
 *
 * Keys that the stages share: the run, the material (SI Tables S2-S4), the
 * gas, the bed and domain, the grid, the driving (vibration, gas flow) and
 * the output. Defaults are the SI's continuum case (Table S4) except the
 * driving, which a scene must switch on: the vibration amplitude and the gas
 * velocity default to 0 ("physics a scene does not switch on costs
 * nothing"); their Table S4 values are given in the docs.
 *
 * The closures' keys (drag, kinetic, friction, closures) are in
 * src/closures/params.c, a stage's own keys in src/<stage>/params.c and
 * `[run] stage` with the stages' registry (src/stages/registry.c), which
 * lists every table.
 */
#include "core/params_def.h"
#include "core/scene.h"

#include "core/stage.h"
#include "core/status.h"

#include <math.h>
#include <string.h>

#define POS           (VFB_P_MIN_OPEN | VFB_P_NOMAX)    /* > 0 */
#define NONNEG        (VFB_P_NOMAX)                     /* >= 0 */
#define FRACTION_OPEN (VFB_P_MIN_OPEN | VFB_P_MAX_OPEN) /* (0,1) */

static const vfb_param_def common_defs[] = {
    /* [run] (its first key, stage, is the registry's) */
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

    {NULL, NULL, 0, NULL, 0, 0, 0, NULL, NULL, NULL},
};

/* The closures' [drag], [kinetic] and [friction] follow (src/closures/params.c). */
static const vfb_param_def common_bed_defs[] = {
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

    {NULL, NULL, 0, NULL, 0, 0, 0, NULL, NULL, NULL},
};

/* Cross-key checks of [run]. */
static int common_validate(const vfb_scene *sc) {
  /* run.name names the folder runs/<name>/: one plain file name */
  const char *nm = vfb_scene_str(sc, "run.name");
  if (nm[0] && (nm[0] == '.' || nm[strspn(nm, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "0123456789._+-")] != 0))
    return vfb_scene_fail(sc, "run.name",
                          "run.name '%s' is not a plain folder name; allowed: letters, digits and "
                          "._+- (not starting with a dot)",
                          nm);
  return VFB_SUCCESS;
}

/* Cross-key checks of the bed, the domain and the driving. */
static int common_bed_validate(const vfb_scene *sc) {
  const vfb_stage_entry *stage = vfb_stage_entry_find(vfb_scene_str(sc, "run.stage"));
  if (stage && stage->bed_in_domain &&
      vfb_scene_num(sc, "bed.height") > vfb_scene_num(sc, "domain.height"))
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

/* A restart may run longer, under another name, and write otherwise. */
static const char *const common_restart_keys[] = {"run.t_end", "run.name",
                                                  "run.checkpoint_interval", "run.progress", NULL};
static const char *const common_bed_restart_keys[] = {"output.*", NULL};

const vfb_param_table vfb_params_common = {"common", common_defs, common_validate,
                                           common_restart_keys};
const vfb_param_table vfb_params_common_bed = {"common_bed", common_bed_defs, common_bed_validate,
                                               common_bed_restart_keys};
