/**
 * # Scene keys of the tfm2d stage
 *
 * Keys of this stage only ([tfm2d]); shared keys (material, gas, closures,
 * bed, domain, grid, vibration, flow, output, run) are in src/core/params.c.
 */
#include "core/params_def.h"
#include "closures/closures.h"
#include "core/run.h"
#include "core/scene.h"
#include "core/stage.h"
#include "stages/registry.h"

#include "core/status.h"

#include <math.h>
#include <string.h>
#include <stddef.h>

static const vfb_param_def tfm2d_defs[] = {
    NUM("tfm2d", "dt_max", "auto", 0, 0, VFB_P_MIN_OPEN | VFB_P_NOMAX | VFB_P_AUTO, "s",
        "largest time step; auto = 1e-4 s x (grid.dx / 1 mm), Table S4's 1e-4 s at 1 mm"),
    NUM("tfm2d", "dt_min", "1e-7", 0, 0, VFB_P_MIN_OPEN | VFB_P_NOMAX, "s",
        "smallest time step: below it a failing step stops the run (MFiX dt_min)"),
    NUM("tfm2d", "dt_init", "1e-5", 0, 0, VFB_P_MIN_OPEN | VFB_P_NOMAX, "s", "first time step"),
    NUM("tfm2d", "cfl", "0.3", 0, 1, VFB_P_MIN_OPEN, "-",
        "target solids Courant number |u_s| dt / dx (TVD transport needs <= 0.5)"),
    NUM("tfm2d", "dt_compaction", "0.5", 0, 1, 0, "-",
        "predictive dt control: the next step may close at most this fraction of the gap "
        "eps_s_cap - eps_s of a cell without frictional support (p_f/p_c < 1/2 in the step just "
        "taken; for Schaeffer any cell), at that step's compaction rate (at most a fourfold cut "
        "per step); spares most overpacking retries at 1 mm (src/tfm2d/README.md); 0: off"),
    NUM("tfm2d", "compaction_reject", "0.9", 0, 1, 0, "-",
        "a step in which a cell without frictional support (as for dt_compaction) closed more "
        "than this fraction of its gap eps_s_cap - eps_s^n is retried with dt/2: the lagged "
        "strain can leave a cell that turns from dilating to compacting without friction for a "
        "whole step, and the momentum it gathers then packs it past eps_s_cap at any later dt "
        "(src/tfm2d/README.md); 0: off"),
    INT("tfm2d", "outer_iterations", "3", 1, 20, 0, "-",
        "most solids-pressure / gas-pressure passes per step (mixture flux updated between); a "
        "pass beyond the first only where the solids fluxes after the gas pressure would overpack "
        "a cell or miss the Newton's p_s by more than 10x its tolerance"),
    INT("tfm2d", "newton_iterations", "8", 1, 50, 0, "-",
        "most Newton iterations of the implicit p_s(eps_s) (converged: p_s mismatch < "
        "tfm2d.newton_tol W); "
        "more: the step is retried with dt/2. It is also the step's accuracy control: with 16, "
        "Schaeffer at 1 mm takes steps of 1e-4 s that a 2.5e-5 s reference does not support "
        "(src/tfm2d/README.md)"),
    NUM("tfm2d", "newton_tol", "1e-3", 0, 1, VFB_P_MIN_OPEN, "-",
        "convergence of the Newton of the implicit p_s(eps_s): the largest p_s mismatch "
        "|p_s(eps_s^(k+1)) - p_s^n - phi| of any cell, as a fraction of the bed weight per area W; "
        "the second solids-pressure pass (tfm2d.outer_iterations) is taken at 10 times it. 1e-2 "
        "takes a quarter fewer Newton iterations, but over the 10 s 1 mm figS5 scene it took 15 % "
        "more steps and 5 % more time (src/tfm2d/README.md)"),
    NUM("tfm2d", "mg_rtol", "1e-6", 0, 1, VFB_P_MIN_OPEN | VFB_P_MAX_OPEN, "-",
        "relative residual of the gas-pressure (div J = 0) and Theta solves; 1e-6 leaves per "
        "step a 1e-5 part of the time-step error and 30 % fewer CG iterations than 1e-8; 1e-5 "
        "shifted the 4 mm bed height (src/tfm2d/README.md)"),
    NUM("tfm2d", "newton_linear_rtol", "1e-4", 0, 1, VFB_P_MIN_OPEN | VFB_P_MAX_OPEN, "-",
        "relative residual of the linear solve in each Newton iteration of the solids pressure (an "
        "inexact Newton: convergence is judged on the p_s mismatch, tfm2d.newton_iterations)"),
    NUM("tfm2d", "mg_rtol_inner", "1e-4", 0, 1, VFB_P_MIN_OPEN | VFB_P_MAX_OPEN, "-",
        "relative residual of the two momentum-predictor solves (1e-4 where 1e-6 was used "
        "before: one CG iteration each at 1 mm instead of 1.5, the bed's w_s 70 times closer to "
        "the converged solve than the time step's error; src/tfm2d/README.md)"),
    CHOICE("tfm2d", "gas_cycle", "W", "W|V",
           "multigrid cycle preconditioning the gas-pressure CG: W needs a third to a half fewer "
           "iterations than V at rtol 1e-8 (about 20 % less time, measured at 4 and 1 mm); at the "
           "default 1e-6 and 1 mm, with gas_w_depth 1, a quarter fewer and 4-7 % less time"),
    CHOICE("tfm2d", "outlet_backflow", "total_pressure", "total_pressure|static_pressure",
           "gas entering through the top outlet: from rest at p_atm (face pressure p_atm - rho_g "
           "w^2/2, as OpenFOAM's totalPressure) or at the static p_atm, which lets inflow jets "
           "grow (61 m/s at 1 mm, src/tfm2d/README.md)"),
    INT("tfm2d", "gas_w_depth", "1", 0, 16, 0, "-",
        "coarse levels the gas-pressure W-cycle visits twice (0: all, the full W; 1: the first, "
        "a V below it, 9 % less gas-pressure time at 1 mm on 2 threads)"),
    INT("tfm2d", "mg_max_iter", "200", 1, 100000, 0, "-", "CG iterations before a solve fails"),
    NUM("tfm2d", "mu_s_max", "100", 0, 0, VFB_P_MIN_OPEN | VFB_P_NOMAX, "Pa s",
        "cap of the total solids shear viscosity (MFiX caps Schaeffer's at 1000 poise)"),
    NUM("tfm2d", "theta_max", "0.1", 0, 0, VFB_P_MIN_OPEN | VFB_P_NOMAX, "m^2/s^2",
        "cap of the granular temperature, algebraic or transported (sqrt = 0.3 m/s, above any "
        "fluctuation of this "
        "bed; keeps a dilute bed surface from running away)"),
    NUM("tfm2d", "init_noise", "0.001", 0, 0.1, 0, "-",
        "relative random perturbation of the initial eps_s (seed run.seed): breaks the "
        "x-uniformity; 0 for an exactly uniform bed"),
    NUM("tfm2d", "eps_cap_factor", "10", 1, 0, VFB_P_NOMAX, "-",
        "eps_s_cap: packing where p_f of a bed at rest is this many bed weights per area"),
    NUM("tfm2d", "eps_cap_stress_min", "5e3", 0, 0, VFB_P_NOMAX, "Pa",
        "eps_s_cap's p_f is at least this: a shallow bed's landing stresses exceed ten bed "
        "weights (below 10 W = 14.3 kPa of every scene in models/tfm2d)"),
    CHOICE("tfm2d", "limiter", "superbee", "superbee|van_leer|upwind",
           "TVD limiter of the eps_s face values (MFiX discretization scheme 2 = Superbee)"),
    BOOL("tfm2d", "implicit_solids_pressure", "true",
         "solids pressure implicit through dp_s/deps_s (false only to show why it is needed)"),
    BOOL("tfm2d", "implicit_viscous", "true",
         "solids viscous stress implicit (false only to show why it is needed)"),
    NUM("tfm2d", "series_interval", "0.002", 0, 0, VFB_P_MIN_OPEN | VFB_P_NOMAX, "s",
        "simulated time between rows of timeseries.dat"),
    NUM("tfm2d", "average_from", "auto", 0, 0, VFB_P_NOMAX | VFB_P_AUTO, "s",
        "start of the time averages of summary.txt; auto = min(1 s, t_end / 2)"),
    CHOICE("tfm2d", "wall_friction", "none", "none|coulomb|johnson_jackson",
           "front/back walls domain.depth apart, depth-averaged (the solids stress on two walls "
           "as a force 2 tau_w / D per volume): coulomb = tan(material.phi_w_deg) p_s; "
           "johnson_jackson = partial slip, (pi sqrt3/6) phi' rho_s (eps_s/eps_s,max) g0 "
           "sqrt(Theta) u_s + tan(phi_w) sigma_f, sigma_f the frictional model's p_c (p_f for "
           "Schaeffer), with the wall's slip work and dissipation in the Theta equation (MFiX "
           "bc_jj_ps = 1); none = free slip (default)"),
    BOOL("tfm2d", "wall_gas_friction", "false",
         "with the walls, also the gas wall stress of plane Poiseuille flow, "
         "eps_g 12 mu_g u_g / D^2 (gas no-slip at the walls)"),
    NUM("tfm2d", "wall_specularity", "0.3", 0, 1, 0, "-",
        "Johnson-Jackson specularity coefficient phi' (the authors' MFiX case: 0.3)"),
    NUM("tfm2d", "wall_restitution", "0.6", 0, 1, 0, "-",
        "Johnson-Jackson particle-wall restitution e_w (the authors' MFiX case: 0.6)"),
    NUM("tfm2d", "wall_slip_velocity", "1e-3", 0, 0, VFB_P_MIN_OPEN | VFB_P_NOMAX, "m/s",
        "regularization of the Coulomb wall stress: below this slip it is proportional to the "
        "slip"),
    {NULL, NULL, 0, NULL, 0, 0, 0, NULL, NULL, NULL},
};

/* Bytes of memory a cell of the solver takes (fields, multigrid levels,
 * the snapshot buffer: 0.92 kB measured at 80 x 100 and 200 x 160 cells). */
#define TFM2D_BYTES_PER_CELL 1000.0

/* The key of the grid to blame: an override before a file's line. */
static const char *grid_key(const vfb_scene *sc) {
  static const char *const keys[] = {"grid.dx", "domain.width", "domain.height"};
  char o[64];
  for (int k = 0; k < 3; k++)
    if (!strncmp(vfb_scene_origin(sc, keys[k], o, sizeof o), "--set", 5)) return keys[k];
  return "grid.dx";
}

static int tfm2d_validate(const vfb_scene *sc) {
  if (!vfb_scene_is(sc, "run.stage", "tfm2d")) return VFB_SUCCESS;
  double dx = vfb_scene_num(sc, "grid.dx");
  double w = vfb_scene_num(sc, "domain.width"), hgt = vfb_scene_num(sc, "domain.height");
  double nx = w / dx, nz = hgt / dx;
  /* the sizes in floating point first: a grid that an int cannot count, or
     that does not fit the machine's memory, is refused before any int is made */
  double mem = vfb_physical_memory();
  double bytes = nx * nz * TFM2D_BYTES_PER_CELL;
  if (!(nx < 1e8 && nz < 1e8) || !(bytes <= mem))
    return vfb_scene_fail(sc, grid_key(sc),
                          "a grid of %.4g x %.4g cells needs about %.3g GB of memory, the machine "
                          "has %.3g GB; allowed: a coarser grid.dx or a smaller domain",
                          nx, nz, bytes / 1e9, mem / 1e9);
  if (fabs(nx - round(nx)) > 1e-6 * nx || round(nx) < 2)
    return vfb_scene_fail(sc, "grid.dx",
                          "domain.width / grid.dx = %g is not a whole number of at least 2 cells; "
                          "allowed: dx dividing the width",
                          nx);
  if (fabs(nz - round(nz)) > 1e-6 * nz || round(nz) < 4)
    return vfb_scene_fail(sc, "grid.dx",
                          "domain.height / grid.dx = %g is not a whole number of at least 4 cells; "
                          "allowed: dx dividing the height",
                          nz);
  if (vfb_scene_bool(sc, "tfm2d.wall_gas_friction") &&
      vfb_scene_is(sc, "tfm2d.wall_friction", "none"))
    return vfb_scene_fail(
        sc, "tfm2d.wall_gas_friction",
        "the gas wall term needs the walls; allowed: tfm2d.wall_friction = coulomb or "
        "johnson_jackson, "
        "or wall_gas_friction = false");
  double dt_min = vfb_scene_num(sc, "tfm2d.dt_min");
  if (!vfb_scene_is_auto(sc, "tfm2d.dt_max") && vfb_scene_num(sc, "tfm2d.dt_max") < dt_min)
    return vfb_scene_fail(sc, "tfm2d.dt_max", "dt_max is below dt_min; allowed: dt_min <= dt_max");
  /* the automatic dt_max: 1e-4 s at 1 mm cells, in proportion (tfm2d_scene.c) */
  if (vfb_scene_is_auto(sc, "tfm2d.dt_max") && 1e-4 * dx / 1e-3 < dt_min)
    return vfb_scene_fail(sc, "tfm2d.dt_min",
                          "dt_min = %g s is above the automatic dt_max = %g s of %g m cells; "
                          "allowed: dt_min <= dt_max",
                          dt_min, 1e-4 * dx / 1e-3, dx);
  /* outputs are written at step ends: an interval shorter than the smallest
     step would force steps below it */
  if (vfb_scene_num(sc, "tfm2d.series_interval") < dt_min)
    return vfb_scene_fail(sc, "tfm2d.series_interval",
                          "series_interval = %g s is below dt_min = %g s; allowed: "
                          "series_interval >= tfm2d.dt_min",
                          vfb_scene_num(sc, "tfm2d.series_interval"), dt_min);
  if (vfb_scene_bool(sc, "output.fields") && vfb_scene_num(sc, "output.interval") < dt_min)
    return vfb_scene_fail(sc, "output.interval",
                          "output.interval = %g s is below tfm2d.dt_min = %g s; allowed: "
                          "interval >= dt_min",
                          vfb_scene_num(sc, "output.interval"), dt_min);
  if (vfb_scene_num(sc, "run.checkpoint_interval") < dt_min)
    return vfb_scene_fail(sc, "run.checkpoint_interval",
                          "checkpoint_interval = %g s is below tfm2d.dt_min = %g s; allowed: "
                          "checkpoint_interval >= dt_min",
                          vfb_scene_num(sc, "run.checkpoint_interval"), dt_min);
  return VFB_SUCCESS;
}

/* A restart may change what and how often the run writes. */
static const char *const tfm2d_restart_keys[] = {"tfm2d.series_interval", "tfm2d.average_from",
                                                 NULL};

const vfb_param_table vfb_params_tfm2d = {"tfm2d", tfm2d_defs, tfm2d_validate, tfm2d_restart_keys};

/* `vfb check` of a tfm2d scene: the closures' numbers, then the grid's. */
static void tfm2d_check_scene(const vfb_scene *sc, FILE *out) {
  vfb_closures_print_derived(sc, out);
  vfb_closures_print_switches(sc, out);
  vfb_stage_tfm2d.check(sc, out);
}

static const char *const tfm2d_sections[] = {"run",      "material", "gas",    "drag", "kinetic",
                                             "friction", "bed",      "domain", "grid", "vibration",
                                             "flow",     "output",   "tfm2d",  NULL};

const vfb_stage_entry vfb_stage_entry_tfm2d = {
    "tfm2d", &vfb_stage_tfm2d, vfb_tfm2d_commands, tfm2d_sections, tfm2d_check_scene, true};
