/**
 * # Scene keys of the analysis stage
 *
 * Keys of this stage only; shared keys are in src/core/params.c.
 */
#include "core/scene.h"
#include "core/stage.h"
#include "stages/registry.h"

#include <stddef.h>

static const vfb_param_def analysis_defs[] = {
    {NULL, NULL, 0, NULL, 0, 0, 0, NULL, NULL, NULL},
};

/* Analysis keys are no part of a run's physics. */
static const char *const analysis_restart_keys[] = {"analysis.*", NULL};

const vfb_param_table vfb_params_analysis = {"analysis", analysis_defs, NULL,
                                             analysis_restart_keys};

/* The analysis runs no scene: its commands only. */
const vfb_stage_entry vfb_stage_entry_analysis = {"analysis", NULL, vfb_analysis_commands,
                                                  NULL,       NULL, false};
