/**
 * # Scene keys of the analysis stage
 *
 * Keys of this stage only; shared keys are in src/core/params.c.
 */
#include "core/scene.h"

static const vfb_param_def analysis_defs[] = {
    {NULL, NULL, 0, NULL, 0, 0, 0, NULL, NULL, NULL},
};

const vfb_param_table vfb_params_analysis = {"analysis", analysis_defs, NULL};
