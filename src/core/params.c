/**
 * # The common parameter tables
 *
 * Keys that the stages share and that are no physics: the run, the bed and
 * domain, the grid and the output. The physics keys (the material and the
 * gas, SI Tables S2-S4; the driving: vibration and gas flow; the closures'
 * drag, kinetic, friction, closures) are in src/closures/params.c, a stage's own keys in src/<stage>/params.c and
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

    {NULL, NULL, 0, NULL, 0, 0, 0, NULL, NULL, NULL},
};

/* The material and the gas, then the closures' [drag], [kinetic] and
   [friction] follow (src/closures/params.c). */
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

    {NULL, NULL, 0, NULL, 0, 0, 0, NULL, NULL, NULL},
};

/* The vibration and the gas flow follow (src/closures/params.c). */
static const vfb_param_def output_defs[] = {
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

/* Cross-key checks of the bed and the domain. */
static int common_bed_validate(const vfb_scene *sc) {
  const vfb_stage_entry *stage = vfb_stage_entry_find(vfb_scene_str(sc, "run.stage"));
  if (stage && stage->bed_in_domain &&
      vfb_scene_num(sc, "bed.height") > vfb_scene_num(sc, "domain.height"))
    return vfb_scene_fail(sc, "bed.height",
                          "the bed (%g m) is taller than the domain (%g m); allowed: bed.height "
                          "<= domain.height",
                          vfb_scene_num(sc, "bed.height"), vfb_scene_num(sc, "domain.height"));
  return VFB_SUCCESS;
}

/* A restart may run longer, under another name, and write otherwise. */
static const char *const common_restart_keys[] = {"run.t_end", "run.name",
                                                  "run.checkpoint_interval", "run.progress", NULL};
static const char *const output_restart_keys[] = {"output.*", NULL};

const vfb_param_table vfb_params_common = {"common", common_defs, common_validate,
                                           common_restart_keys};
const vfb_param_table vfb_params_common_bed = {"common_bed", common_bed_defs, common_bed_validate,
                                               NULL};
const vfb_param_table vfb_params_output = {"output", output_defs, NULL, output_restart_keys};
