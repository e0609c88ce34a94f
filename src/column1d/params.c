/**
 * # Scene keys of the column1d stage
 *
 * Keys of this stage only ([column1d]); shared keys (material, gas, bed,
 * domain.height = the column height L, vibration, flow) are in
 * src/core/params.c, the closures' (drag, kinetic, friction) in
 * src/closures/params.c. The model is described in src/column1d/column1d.h.
 */
#include "core/scene.h"

#include "core/status.h"

#include <stddef.h>

static const vfb_param_def column1d_defs[] = {
    {"column1d", "cells", VFB_P_INT, "160", 4, 100000, 0, NULL, "-",
     "number of cells N over the column height domain.height (160: dz = 1 mm, Table S4)"},
    {"column1d", "rtol", VFB_P_NUM, "1e-5", 1e-14, 0.1, 0, NULL, "-", "CVODE relative tolerance"},
    {"column1d", "atol", VFB_P_NUM, "1e-6", 0, 0, VFB_P_MIN_OPEN | VFB_P_NOMAX, NULL, "-",
     "CVODE absolute tolerance of eps_s [-] and w_s [m/s]"},
    {"column1d", "max_steps", VFB_P_INT, "200000", 10, 0, VFB_P_NOMAX, NULL, "-",
     "CVODE step limit per sample interval (CVodeSetMaxNumSteps)"},
    {"column1d", "sample_interval", VFB_P_NUM, "2e-3", 0, 0, VFB_P_MIN_OPEN | VFB_P_NOMAX, NULL,
     "s", "simulated time between samples (series.dat, column.dat, the space-time map)"},
    {"column1d", "average_from", VFB_P_NUM, "0.5", 0, 1, VFB_P_MAX_OPEN, NULL, "-",
     "time means (dp_over_weight, ...) over [average_from t_end, t_end]"},
    {"column1d", "eps_s_inertia_floor", VFB_P_NUM, "1e-4", 0, 0.1, VFB_P_MIN_OPEN, NULL, "-",
     "solids inertia of a face uses max(eps_s, floor): empty faces stay regular"},
    {"column1d", "nu_n_max", VFB_P_NUM, "100", 0, 0, VFB_P_MIN_OPEN | VFB_P_NOMAX, NULL, "Pa s",
     "cap of the normal solids viscosity 4/3 mu_kin + eta mu_b + c_f mu_f (MFiX mu_max: 100)"},
    {"column1d", "cap_factor", VFB_P_NUM, "10", 1, 0, VFB_P_MIN_OPEN | VFB_P_NOMAX, NULL, "-",
     "eps_s_cap: packing where p_f of a bed at rest reaches cap_factor times its weight/area"},
    {"column1d", "umf_cells", VFB_P_INT, "40", 4, 100000, 0, NULL, "-",
     "cells of the column that measures U_mf (flow.u_mf_model = auto)"},
    {"column1d", "umf_ramp_time", VFB_P_NUM, "10", 0, 0, VFB_P_MIN_OPEN | VFB_P_NOMAX, NULL, "s",
     "duration of the U ramp from u_start_over_umf U_mf(Wen-Yu) to 0 (auto)"},
    {"column1d", "umf_zeta_min", VFB_P_NUM, "1", 0, 0, VFB_P_MIN_OPEN | VFB_P_NOMAX, NULL, "1/s",
     "floor of zeta in the U_mf column (at least friction.zeta_min; 1e-3 costs 25x, moves U_mf "
     "0.2 %)"},
    {"column1d", "figures", VFB_P_BOOL, "true", 0, 0, 0, NULL, "-",
     "write the run's figures (space-time map, plate pressure, surface) with gnuplot"},
    {NULL, NULL, 0, NULL, 0, 0, 0, NULL, NULL, NULL},
};

static int column1d_validate(const vfb_scene *sc) {
  if (!vfb_scene_is(sc, "run.stage", "column1d")) return VFB_SUCCESS;
  double h = vfb_scene_num(sc, "bed.height"), l = vfb_scene_num(sc, "domain.height");
  if (!(h < l))
    return vfb_scene_fail(sc, "bed.height",
                          "the bed (%g m) must be lower than the column (domain.height = %g m); "
                          "allowed: bed.height < domain.height",
                          h, l);
  long n = vfb_scene_int(sc, "column1d.cells");
  if (h < 2.0 * l / (double)n)
    return vfb_scene_fail(sc, "column1d.cells",
                          "%ld cells leave fewer than 2 cells in the bed; allowed: cells >= %.0f",
                          n, 2.0 * l / h + 1.0);
  if (vfb_scene_is(sc, "flow.mode", "pulsed") && vfb_scene_num(sc, "flow.frequency") <= 0)
    return vfb_scene_fail(sc, "flow.frequency",
                          "pulsed flow needs a frequency; allowed: frequency > 0 Hz");
  return VFB_SUCCESS;
}

/* A restart may change what and how often the run writes. */
static const char *const column1d_restart_keys[] = {
    "column1d.sample_interval", "column1d.average_from", "column1d.figures", NULL};

const vfb_param_table vfb_params_column1d = {"column1d", column1d_defs, column1d_validate,
                                             column1d_restart_keys};
