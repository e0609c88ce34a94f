/**
 * # The column1d stage (placeholder until the stage lands)
 */
#include "core/stage.h"

static int column1d_run(const vfb_scene *sc, vfb_run *run, const vfb_run_options *opt) {
  (void)sc;
  (void)opt;
  vfb_run_fail(run, "the column1d stage is not implemented yet");
  return 5;
}

const vfb_stage vfb_stage_column1d = {"column1d", column1d_run, NULL};
const vfb_command vfb_column1d_commands[] = {{NULL, NULL, NULL}};

#include "closures/flow.h"
#include "core/status.h"

/* U_mf measured by the decreasing-U procedure (flow.u_mf_model = auto). */
int vfb_umf_auto(const vfb_scene *sc, double *u_mf, double *eps_s_mf) {
  (void)u_mf;
  (void)eps_s_mf;
  return vfb_scene_fail(sc, "flow.u_mf_model",
                        "u_mf_model = auto needs the column1d stage, not built yet; allowed: "
                        "wen_yu, ergun, value");
}
