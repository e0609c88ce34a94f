/**
 * # The registry of the stages
 *
 * The one place that names every stage: the entries that `vfb run`, `vfb
 * check` and `vfb --help` iterate (src/core/stage.h), the tables of scene
 * keys, and the `[run] stage` key whose choices they are. Each entry and
 * each table is its stage's own (src/<stage>/); a new stage adds a line to
 * each list and its name to `[run] stage`.
 */
#include "stages/registry.h"

#include "core/params_def.h"

#include <stddef.h>

const vfb_stage_entry *const vfb_stage_registry[] = {
    &vfb_stage_entry_closures, &vfb_stage_entry_column1d, &vfb_stage_entry_tfm2d,
    &vfb_stage_entry_analysis, &vfb_stage_entry_dem,      NULL,
};

static const vfb_param_def run_stage_defs[] = {
    CHOICE("run", "stage", "closures", "closures|column1d|tfm2d|dem",
           "which solver `vfb run` uses"),
    {NULL, NULL, 0, NULL, 0, 0, 0, NULL, NULL, NULL},
};

const vfb_param_table vfb_params_run_stage = {"run.stage", run_stage_defs, NULL, NULL};

/* The tables in the order of scene.resolved, of `vfb check` and of the
 * checkpoints' identity (which a restart compares line by line): the common
 * keys and the closures' interleave as the sections always stood. */
const vfb_param_table *const vfb_param_tables[] = {
    &vfb_params_run_stage,  &vfb_params_common,
    &vfb_params_material,   &vfb_params_closure_models,
    &vfb_params_common_bed, &vfb_params_driving,
    &vfb_params_output,     &vfb_params_closures,
    &vfb_params_dem_steps,  &vfb_params_column1d,
    &vfb_params_tfm2d,      &vfb_params_analysis,
    &vfb_params_dem,        NULL,
};
