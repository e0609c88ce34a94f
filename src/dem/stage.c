/**
 * # The dem stage (placeholder until the stage lands)
 */
#include "core/stage.h"

static int dem_run(const vfb_scene *sc, vfb_run *run, const vfb_run_options *opt) {
  (void)sc;
  (void)opt;
  vfb_run_fail(run, "the dem stage is not implemented yet");
  return 5;
}

const vfb_stage vfb_stage_dem = {"dem", dem_run, NULL};
const vfb_command vfb_dem_commands[] = {{NULL, NULL, NULL}};
