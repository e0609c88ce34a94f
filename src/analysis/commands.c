/**
 * # Subcommands of the analysis stage (placeholder until the stage lands)
 */
#include "core/stage.h"

const vfb_command vfb_analysis_commands[] = {{NULL, NULL, NULL}};
