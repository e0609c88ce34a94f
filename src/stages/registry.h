/**
 * # The stages by name
 *
 * Each stage folder defines its `vfb_stage_entry` (the registry entry: its
 * solver, subcommands, the sections it reads and its `vfb check` printer),
 * its parameter tables, and, for the stages that run, its `vfb_stage` and
 * its subcommands; src/stages/registry.c lists them. A program that calls a
 * stage directly (a notebook, a test) finds its name here.
 */
#ifndef VFB_STAGES_REGISTRY_H
#define VFB_STAGES_REGISTRY_H

#include "core/scene.h"
#include "core/stage.h"

extern const vfb_stage_entry vfb_stage_entry_closures, vfb_stage_entry_column1d,
    vfb_stage_entry_tfm2d, vfb_stage_entry_analysis, vfb_stage_entry_dem;
extern const vfb_stage vfb_stage_closures, vfb_stage_column1d, vfb_stage_tfm2d, vfb_stage_dem;
extern const vfb_command vfb_closures_commands[], vfb_column1d_commands[], vfb_tfm2d_commands[],
    vfb_analysis_commands[], vfb_dem_commands[];
extern const vfb_param_table vfb_params_run_stage, vfb_params_common, vfb_params_material,
    vfb_params_driving, vfb_params_output, vfb_params_closure_models, vfb_params_common_bed,
    vfb_params_closures, vfb_params_dem_steps, vfb_params_column1d, vfb_params_tfm2d,
    vfb_params_analysis, vfb_params_dem;

#endif
