/**
 * # The tfm2d stage (placeholder until the stage lands)
 */
#include "core/stage.h"

static int tfm2d_run(const vfb_scene *sc, vfb_run *run, const vfb_run_options *opt) {
  (void)sc;
  (void)opt;
  vfb_run_fail(run, "the tfm2d stage is not implemented yet");
  return 5;
}

const vfb_stage vfb_stage_tfm2d = {"tfm2d", tfm2d_run, NULL};
const vfb_command vfb_tfm2d_commands[] = {{NULL, NULL, NULL}};
