/**
 * # Tests of the two-fluid solver (small grids, short times)
 *
 * Physical facts: a bed at rest stays at rest and the plate carries its
 * weight; solids mass is conserved to round-off; at U = 1.5 U_mf the gas
 * carries the bed; mirror symmetry survives; NaN and overpacking stop the
 * run with the time, the cell, the variable and a hint; the extremes run or
 * stop cleanly. The multigrid and the gas step: test_multigrid.c.
 */
#include "tfm2d_fixture.h"
#include "vfb_test.h"

#include "core/constants.h"
#include "core/scene.h"
#include "core/status.h"
#include "tfm2d/tfm2d.h"

#include <stdlib.h>
#include <string.h>

static void all_finite(const vfb_tfm2d *S) {
  size_t n = vfb_grid2d_size(vfb_tfm2d_grid(S), VFB_FIELD_CELL);
  for (size_t k = 0; k < n; k++) {
    if (!isfinite(vfb_tfm2d_field_const(S, VFB_TFM2D_EPS_S)[k]))
      fail_msg("eps_s not finite at %zu", k);
    if (!isfinite(vfb_tfm2d_field_const(S, VFB_TFM2D_P_G)[k])) fail_msg("p_g not finite at %zu", k);
  }
}

/* ---------------------------------------------------------------- bed at rest */
static void settled_bed(const char *model) {
  char sets[128];
  snprintf(sets, sizeof sets, "flow.u=0;friction.model=%s", model);
  vfb_tfm2d *S = make(sets, NULL);
  double v0 = vfb_tfm2d_solids_volume(S);
  if (vfb_tfm2d_advance(S, 0.5)) fail_msg("%s: %s", model, vfb_last_error());
  double umax = 0;
  /* from 0.5 s on, the bed is still */
  while (vfb_tfm2d_time(S) < 0.6 - 1e-12) {
    assert_int_equal(vfb_tfm2d_step(S, 0.6), VFB_SUCCESS);
    umax = fmax(umax, vfb_tfm2d_max_us(S));
  }
  print_message("settled %-10s max |u_s| %.2e m/s, plate stress / W %.5f, max eps_s %.5f\n", model,
                umax, vfb_tfm2d_plate_stress(S) / vfb_tfm2d_weight(S),
                vfb_tfm2d_max_eps(S, NULL, NULL));
  assert_true(umax < 1e-3);
  /* the plate carries the weight, buoyancy included (1 %) */
  assert_rel(vfb_tfm2d_plate_stress(S), vfb_tfm2d_weight(S), 0.01);
  /* solids mass: round-off only */
  assert_rel(vfb_tfm2d_solids_volume(S), v0, 1e-10);
  assert_true(vfb_tfm2d_max_eps(S, NULL, NULL) <= vfb_tfm2d_params_of(S)->eps_s_cap);
  all_finite(S);
  vfb_tfm2d_free(S);
}

static void test_settled_bed_at_rest(void **state) {
  (void)state;
  settled_bed("proposed");
  settled_bed("schaeffer");
  settled_bed("srivastava");
}

/* ---------------------------------------------------------------- fluidized */
static void test_fluidized_dp_equals_weight(void **state) {
  (void)state;
  vfb_tfm2d *S = make("flow.u_over_umf=1.5", NULL);
  double v0 = vfb_tfm2d_solids_volume(S);
  assert_int_equal(vfb_tfm2d_advance(S, 0.5), VFB_SUCCESS);
  double sum = 0, wsum = 0;
  while (vfb_tfm2d_time(S) < 1.5 - 1e-12) {
    double t0 = vfb_tfm2d_time(S);
    assert_int_equal(vfb_tfm2d_step(S, 1.5), VFB_SUCCESS);
    sum += vfb_tfm2d_plate_dp(S) * (vfb_tfm2d_time(S) - t0);
    wsum += vfb_tfm2d_time(S) - t0;
  }
  assert_rel(sum / wsum, vfb_tfm2d_weight(S), 0.02);
  assert_rel(vfb_tfm2d_solids_volume(S), v0, 1e-10);
  assert_true(vfb_tfm2d_max_eps(S, NULL, NULL) <= vfb_tfm2d_params_of(S)->eps_s_cap);
  vfb_tfm2d_free(S);
}

/* ------------------------------------------------------------- Newton tolerance
 * tfm2d.newton_tol bounds the p_s mismatch of the implicit solids pressure
 * (a fraction of W; default 1e-3). A vibrated bed (Table S4's f and A at
 * 4 mm): 1e-2 needs fewer Newton iterations per step than 1e-4, and its
 * time-mean plate dp over the second half of 0.4 s stays within 1e-2 W of
 * the 1e-4 run's (the error the tolerance allows a cell's p_s). */
static void newton_run(const char *tol, double *iters, double *dp_mean) {
  char sets[256];
  snprintf(sets, sizeof sets,
           "vibration.frequency=5;vibration.amplitude=4.5e-3;flow.u_over_umf=1.37;"
           "tfm2d.newton_tol=%s",
           tol);
  vfb_tfm2d *S = make(sets, NULL);
  double sum = 0, wsum = 0;
  while (vfb_tfm2d_time(S) < 0.4 - 1e-12) {
    double t0 = vfb_tfm2d_time(S);
    if (vfb_tfm2d_step(S, 0.4)) fail_msg("newton_tol %s: %s", tol, vfb_last_error());
    if (vfb_tfm2d_time(S) > 0.2) {
      sum += vfb_tfm2d_plate_dp(S) * (vfb_tfm2d_time(S) - t0);
      wsum += vfb_tfm2d_time(S) - t0;
    }
  }
  *iters = (double)vfb_tfm2d_counters_of(S).newton_iterations_all /
           (double)vfb_tfm2d_counters_of(S).steps;
  *dp_mean = sum / wsum / vfb_tfm2d_weight(S);
  all_finite(S);
  vfb_tfm2d_free(S);
}

static void test_newton_tol(void **state) {
  (void)state;
  double it_tight, dp_tight, it_loose, dp_loose;
  newton_run("1e-4", &it_tight, &dp_tight);
  newton_run("1e-2", &it_loose, &dp_loose);
  print_message("newton_tol 1e-4: %.3f Newton iterations per step, dp/W %.6f; 1e-2: %.3f, %.6f\n",
                it_tight, dp_tight, it_loose, dp_loose);
  if (!(it_loose < it_tight))
    fail_msg("1e-2 takes %.3f Newton iterations per step, 1e-4 %.3f", it_loose, it_tight);
  if (!(fabs(dp_loose - dp_tight) <= 1e-2))
    fail_msg("time-mean dp/W %.6f with 1e-2 against %.6f with 1e-4", dp_loose, dp_tight);
}

/* ---------------------------------------------------------- gas volume balance
 * div(eps_s u_s + eps_g u_g) = 0 to the gas pressure solve's tolerance: after
 * each step of a vibrated, bubbling bed the mixture flux of the faces
 * (rebuilt from the velocities, after the solids flux limiter) has
 * ||h div J||_2 <= mg_rtol ||h div J0||_2, J0 the flux before the pressure
 * correction. */
static void test_gas_volume_balance(void **state) {
  (void)state;
  vfb_tfm2d *S = make("flow.u_over_umf=2;vibration.amplitude=0.0045;vibration.frequency=5", NULL);
  assert_int_equal(vfb_tfm2d_advance(S, 0.2), VFB_SUCCESS);
  double worst = 0;
  for (int k = 0; k < 200; k++) {
    assert_int_equal(vfb_tfm2d_step(S, 1.0), VFB_SUCCESS);
    double imb = vfb_tfm2d_mixture_imbalance(S);
    assert_true(vfb_tfm2d_counters_of(S).gas_rhs_norm > 0);
    double ratio = imb / (vfb_tfm2d_params_of(S)->mg_rtol * vfb_tfm2d_counters_of(S).gas_rhs_norm);
    if (ratio > worst) worst = ratio;
  }
  print_message(
      "gas volume balance: max ||h div J|| / (mg_rtol ||h div J0||) = %.3f over 200 steps\n",
      worst);
  /* the CG stops on its recursive residual; the flux rebuilt from the
     velocities may differ from it by round-off (measured worst 0.999) */
  assert_true(worst <= 1.01);
  vfb_tfm2d_free(S);
}

/* ------------------------------------------------------------ outlet backflow
 * Gas that enters through the top outlet comes from rest at p_atm, so the
 * face pressure is p_atm - rho_g w^2/2 (tfm2d.outlet_backflow =
 * total_pressure, the default); at the static p_atm an inflow jet meets no
 * resistance (on the 1 mm grid such jets grew to 61 m/s in the freeboard and
 * forced dt down to 1e-6 s: src/tfm2d/README.md). A jet of 3 m/s imposed
 * down one column of the freeboard, then 20 ms: with the total pressure the
 * inflow through the outlet dies out; at the static pressure it lives on. */
static double outlet_inflow(const vfb_tfm2d *S) {
  double m = 0;
  for (int i = 0; i < vfb_tfm2d_params_of(S)->nx; i++)
    m = fmax(
        m,
        -vfb_tfm2d_field_const(
            S, VFB_TFM2D_U_G_Z)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, vfb_tfm2d_params_of(S)->nz)]);
  return m;
}

static void test_outlet_backflow(void **state) {
  (void)state;
  double inflow[2], inflow0 = 0;
  for (int mode = 0; mode < 2; mode++) {
    vfb_tfm2d *S = make(mode == 0 ? "tfm2d.outlet_backflow=total_pressure"
                                  : "tfm2d.outlet_backflow=static_pressure",
                        NULL);
    assert_int_equal(vfb_tfm2d_advance(S, 0.05), VFB_SUCCESS);
    int nz = vfb_tfm2d_params_of(S)->nz, j0 = (int)(0.13 / vfb_tfm2d_params_of(S)->h);
    for (int j = j0; j <= nz; j++)
      vfb_tfm2d_field(S, VFB_TFM2D_U_G_Z)[vfb_grid2d_at(vfb_tfm2d_grid(S), 3, j)] = -3.0;
    inflow0 = outlet_inflow(S);
    assert_int_equal(vfb_tfm2d_advance(S, 0.07), VFB_SUCCESS);
    inflow[mode] = outlet_inflow(S);
    vfb_tfm2d_free(S);
  }
  print_message("outlet inflow 20 ms after a 3 m/s jet: %.3g m/s (total pressure), %.3g m/s "
                "(static pressure)\n",
                inflow[0], inflow[1]);
  assert_true(inflow0 == 3.0);
  /* measured 0.142 and 2.64 m/s */
  if (!(inflow[0] < 0.1 * inflow0))
    fail_msg("total pressure: inflow %g m/s, not below a tenth of the jet", inflow[0]);
  if (!(inflow[1] > 0.5 * inflow0))
    fail_msg("static pressure: inflow %g m/s; the jet should live on (the test's contrast)",
             inflow[1]);
}

/* ---------------------------------------------------------------- symmetry */
static void test_mirror_symmetry(void **state) {
  (void)state;
  vfb_tfm2d_params P;
  /* the red-black multigrid is not mirror-symmetric itself (a mirrored cell
     changes colour), so every solve leaves an asymmetry of the order of its
     tolerance (1.2e-7 after 0.05 s with the default inner 1e-6, 4.7e-10 with
     the gas pressure at its default 1e-8, 2.2e-7 with the Newton's linear
     solves at 1e-3): this test of the indexing runs every
     solve at 1e-9 */
  vfb_tfm2d *S = make("domain.width=0.064;flow.u_over_umf=2;tfm2d.init_noise=0;"
                      "tfm2d.mg_rtol_inner=1e-9;tfm2d.mg_rtol=1e-9;tfm2d.newton_linear_rtol=1e-9",
                      &P);
  int nx = P.nx;
  /* a void off the axis, mirrored: two bubbles at x = W/2 -+ 12 mm */
  for (int j = 0; j < P.nz; j++)
    for (int i = 0; i < nx; i++) {
      double x = (i + 0.5) * P.h, z = (j + 0.5) * P.h;
      double d1 = hypot(x - (0.5 * P.width - 0.012), z - 0.03),
             d2 = hypot(x - (0.5 * P.width + 0.012), z - 0.03);
      if (d1 < 0.008 || d2 < 0.008)
        vfb_tfm2d_field(S, VFB_TFM2D_EPS_S)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, j)] = 0.1;
    }
  double v0 = vfb_tfm2d_solids_volume(S);
  assert_int_equal(vfb_tfm2d_advance(S, 0.05), VFB_SUCCESS);
  double worst = 0, moved = 0;
  for (int j = 0; j < P.nz; j++)
    for (int i = 0; i < nx; i++) {
      double a = vfb_tfm2d_field(S, VFB_TFM2D_EPS_S)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, j)],
             b = vfb_tfm2d_field(S,
                                 VFB_TFM2D_EPS_S)[vfb_grid2d_at(vfb_tfm2d_grid(S), nx - 1 - i, j)];
      worst = fmax(worst, fabs(a - b));
      moved = fmax(
          moved, fabs(vfb_tfm2d_field(S, VFB_TFM2D_U_S_X)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, j)]));
    }
  if (!(worst <= 1e-10)) fail_msg("mirror asymmetry %g", worst);
  assert_true(moved > 1e-4); /* the state did evolve (the test can fail) */
  assert_rel(vfb_tfm2d_solids_volume(S), v0, 1e-10);
  vfb_tfm2d_free(S);
}

/* ---------------------------------------------------------------- detection */
static void test_nan_stops_with_cell(void **state) {
  (void)state;
  vfb_tfm2d *S = make("flow.u_over_umf=1.5;tfm2d.dt_min=1e-6", NULL);
  assert_int_equal(vfb_tfm2d_advance(S, 0.01), VFB_SUCCESS);
  double keep = vfb_tfm2d_time(S);
  vfb_tfm2d_field(S, VFB_TFM2D_EPS_S)[vfb_grid2d_at(vfb_tfm2d_grid(S), 3, 5)] = NAN;
  int st = vfb_tfm2d_step(S, 1.0);
  assert_int_equal(st, VFB_ESOLVER);
  const char *m = vfb_last_error();
  assert_non_null(strstr(m, "t = "));
  assert_non_null(strstr(m, "cell"));
  assert_non_null(strstr(m, "hint"));
  assert_true(vfb_tfm2d_time(S) == keep);
  vfb_tfm2d_free(S);
}

/* counts the back-offs reported through vfb_tfm2d.note */
static void count_note(void *ctx, const char *text) {
  (void)text;
  (*(long *)ctx)++;
}

static void test_overpacking_stops(void **state) {
  (void)state;
  vfb_tfm2d_params P;
  vfb_tfm2d *S = make("flow.u=0;tfm2d.dt_min=1e-6", &P);
  vfb_tfm2d_params_edit(S)->eps_s_cap = 0.58; /* a bound the settling bed must cross */
  long notes = 0;
  vfb_tfm2d_set_note(S, count_note, &notes);
  int st = vfb_tfm2d_advance(S, 0.5);
  /* every back-off reported, the several of the last step included */
  assert_true(vfb_tfm2d_counters_of(S).rejected >= 2);
  assert_int_equal(notes, vfb_tfm2d_counters_of(S).rejected);
  assert_int_equal(st, VFB_ESOLVER);
  const char *m = vfb_last_error();
  assert_non_null(strstr(m, "overpacking"));
  assert_non_null(strstr(m, "eps_s"));
  assert_non_null(strstr(m, "cell"));
  /* what is left is the last good state: bounded and finite */
  all_finite(S);
  assert_true(vfb_tfm2d_max_eps(S, NULL, NULL) <= 0.58);
  vfb_tfm2d_free(S);
}

/* ------------------------------------------------- predictive dt by compaction
 * tfm2d.dt_compaction: after a step dt, the next may close at most half of a
 * cell's gap to eps_s_cap at that step's compaction rate, counting only the
 * cells whose friction was under half its critical-state value (p_f/p_c <
 * 1/2; every cell for Schaeffer); never below dt / 4. Values by hand. */
static void set_cell(vfb_tfm2d *S, int i, int j, double eps_n, double eps, double fr) {
  size_t k = vfb_grid2d_at(vfb_tfm2d_grid(S), i, j);
  vfb_tfm2d_field(S, VFB_TFM2D_EPS_S_OLD)[k] = eps_n;
  vfb_tfm2d_field(S, VFB_TFM2D_EPS_S)[k] = eps;
  vfb_tfm2d_field(S, VFB_TFM2D_FR_RATIO)[k] = fr;
}

static void test_compaction_dt(void **state) {
  (void)state;
  const double dt = 1e-4;
  const char *models[] = {"proposed", "schaeffer"};
  for (int m = 0; m < 2; m++) {
    char sets[128];
    snprintf(sets, sizeof sets, "friction.model=%s", models[m]);
    vfb_tfm2d *S = make(sets, NULL);
    double cap = vfb_tfm2d_params_of(S)->eps_s_cap;
    assert_true(vfb_tfm2d_params_of(S)->dt_compaction == 0.5); /* the default */
    for (int j = 0; j < vfb_tfm2d_params_of(S)->nz; j++)
      for (int i = 0; i < vfb_tfm2d_params_of(S)->nx; i++)
        set_cell(S, i, j, 0.55, 0.55 - 1e-3 * (i % 2), 0.0);
    /* nothing compacts (or cells dilate): no limit */
    assert_true(isinf(vfb_tfm2d_compaction_dt(S, dt)));
    /* a cell held by friction compacts at 100 /s: a limit for Schaeffer only */
    set_cell(S, 3, 7, 0.60, 0.61, 1.0);
    double held = vfb_tfm2d_compaction_dt(S, dt);
    if (m == 0)
      assert_true(isinf(held));
    else
      assert_rel(held, 0.5 * (cap - 0.61) / 100.0, 1e-12);
    /* without friction: half its gap at that rate */
    set_cell(S, 3, 7, 0.60, 0.61, 0.2);
    assert_rel(vfb_tfm2d_compaction_dt(S, dt), 0.5 * (cap - 0.61) / 100.0, 1e-12);
    /* the smallest over the cells, and never below dt / 4 */
    set_cell(S, 5, 2, 0.61, 0.612, 0.4); /* rate 20 /s: a longer time */
    assert_rel(vfb_tfm2d_compaction_dt(S, dt), 0.5 * (cap - 0.61) / 100.0, 1e-12);
    set_cell(S, 1, 30, cap - 2e-3, cap - 1e-3, 0.0); /* 1e-3 / 10 /s: half of 1e-4 s */
    assert_rel(vfb_tfm2d_compaction_dt(S, dt), 0.5 * 1e-3 / 10.0, 1e-9);
    set_cell(S, 1, 30, cap - 1e-3, cap - 1e-6, 0.0); /* 5e-8 s: floored */
    assert_rel(vfb_tfm2d_compaction_dt(S, dt), 0.25 * dt, 1e-12);
    /* switched off */
    vfb_tfm2d_params_edit(S)->dt_compaction = 0;
    assert_true(isinf(vfb_tfm2d_compaction_dt(S, dt)));
    vfb_tfm2d_free(S);
  }
}

/* tfm2d.compaction_reject: a try in which a cell without frictional support
 * closed more than 0.9 of its gap to eps_s_cap is retried (hand values) */
static void test_compaction_reject(void **state) {
  (void)state;
  const char *models[] = {"proposed", "schaeffer"};
  for (int m = 0; m < 2; m++) {
    char sets[128];
    snprintf(sets, sizeof sets, "friction.model=%s", models[m]);
    vfb_tfm2d *S = make(sets, NULL);
    double cap = vfb_tfm2d_params_of(S)->eps_s_cap, en = 0.62, gap = cap - en;
    assert_true(vfb_tfm2d_params_of(S)->compaction_reject == 0.9); /* the default */
    /* no friction, 95 % of the gap closed: retried; 85 %: accepted */
    set_cell(S, 3, 7, en, en + 0.95 * gap, 0.0);
    assert_true(vfb_tfm2d_compacted_unsupported(S, 3, 7));
    set_cell(S, 3, 7, en, en + 0.85 * gap, 0.0);
    assert_false(vfb_tfm2d_compacted_unsupported(S, 3, 7));
    /* p_f/p_c just under 1/2 counts; held by friction (1/2 and above) only for Schaeffer */
    set_cell(S, 3, 7, en, en + 0.95 * gap, 0.499);
    assert_true(vfb_tfm2d_compacted_unsupported(S, 3, 7));
    set_cell(S, 3, 7, en, en + 0.95 * gap, 0.5);
    assert_true(vfb_tfm2d_compacted_unsupported(S, 3, 7) == (m == 1));
    /* a dilating cell, a cell at or above the cap before the try: never */
    set_cell(S, 3, 7, en + 0.95 * gap, en, 0.0);
    assert_false(vfb_tfm2d_compacted_unsupported(S, 3, 7));
    set_cell(S, 3, 7, cap, cap + 1e-6, 0.0);
    assert_false(vfb_tfm2d_compacted_unsupported(S, 3, 7));
    /* another fraction, and off */
    set_cell(S, 3, 7, en, en + 0.85 * gap, 0.0);
    vfb_tfm2d_params_edit(S)->compaction_reject = 0.8;
    assert_true(vfb_tfm2d_compacted_unsupported(S, 3, 7));
    vfb_tfm2d_params_edit(S)->compaction_reject = 0;
    set_cell(S, 3, 7, en, en + 0.999 * gap, 0.0);
    assert_false(vfb_tfm2d_compacted_unsupported(S, 3, 7));
    vfb_tfm2d_free(S);
  }
}

/* ---------------------------------------------------------------- extremes */
static void run_extreme(const char *extra, double t_end) {
  vfb_tfm2d *S = make(extra, NULL);
  double v0 = vfb_tfm2d_solids_volume(S);
  bool above = vfb_tfm2d_max_eps(S, NULL, NULL) > vfb_tfm2d_params_of(S)->eps_s_cap;
  int st = vfb_tfm2d_advance(S, t_end);
  if (st) {
    const char *m = vfb_last_error();
    if (!strstr(m, "cell") || !strstr(m, "hint")) fail_msg("unclear stop: %s", m);
    print_message("extreme [%s] stopped at t = %.4f s: %.160s\n", extra, vfb_tfm2d_time(S), m);
  } else {
    print_message("extreme [%s] ran to %.3f s, max eps_s %.5f (cap %.5f)\n", extra,
                  vfb_tfm2d_time(S), vfb_tfm2d_max_eps(S, NULL, NULL),
                  vfb_tfm2d_params_of(S)->eps_s_cap);
  }
  all_finite(S);
  /* a bed that starts above its own cap must stop at once, never run on */
  if (above)
    assert_int_equal(st, VFB_ESOLVER);
  else
    assert_true(vfb_tfm2d_max_eps(S, NULL, NULL) <= vfb_tfm2d_params_of(S)->eps_s_cap);
  assert_rel(vfb_tfm2d_solids_volume(S), v0, 1e-10);
  vfb_tfm2d_free(S);
}

static void test_extreme_packed_each_model(void **state) {
  (void)state;
  const char *models[] = {"schaeffer", "srivastava", "proposed"};
  for (int k = 0; k < 3; k++) {
    char extra[256];
    snprintf(extra, sizeof extra,
             "bed.eps_s_init=0.625;bed.height=0.09;friction.model=%s;flow.u_over_umf=1;tfm2d.init_"
             "noise=0",
             models[k]);
    run_extreme(extra, 0.1);
  }
}

static void test_extreme_gamma3_dt_max(void **state) {
  (void)state;
  /* Gamma = 3 at 5 Hz: A = 3 g / (2 pi f)^2 = 0.0298 m; dt starts at dt_max */
  run_extreme(
      "vibration.amplitude=0.0298;vibration.frequency=5;flow.u_over_umf=1.37;tfm2d.dt_init=4e-4",
      0.2);
}

/* ---------------------------------------------------------------- one bubble */
/* height of the void's centroid: weight (eps_ref - eps) over cells below the
 * bed surface where eps < eps_ref / 2 */
static double bubble_z(const vfb_tfm2d *S, double eps_ref, double z_max) {
  double sw = 0, sz = 0;
  for (int j = 0; j < vfb_tfm2d_params_of(S)->nz; j++)
    for (int i = 0; i < vfb_tfm2d_params_of(S)->nx; i++) {
      double z = (j + 0.5) * vfb_tfm2d_params_of(S)->h,
             e = vfb_tfm2d_field_const(S, VFB_TFM2D_EPS_S)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, j)];
      if (z < z_max && e < 0.5 * eps_ref) {
        sw += eps_ref - e;
        sz += (eps_ref - e) * z;
      }
    }
  return sw > 0 ? sz / sw : NAN;
}

/* A single bubble injected into a bed at minimum fluidization rises at the
 * Davidson-Harrison speed. 2D (cylindrical) bubble: u_b = 0.5 sqrt(g D_b)
 * (Davidson & Harrison 1963, Fluidised Particles, ch. 4; Collins 1965 for
 * the 2D cap; 3D spheres have 0.711). Tolerance 30 % (the issue). */
static void test_single_bubble_davidson_harrison(void **state) {
  (void)state;
  vfb_tfm2d_params P;
  vfb_tfm2d *S = make("domain.width=0.064;domain.height=0.12;bed.height=0.1;grid.dx=0.002;"
                      "bed.eps_s_init=0.6;flow.u_over_umf=1;tfm2d.init_noise=0",
                      &P);
  double D = 0.02, xc = 0.5 * P.width, zc = 0.025;
  /* settle the bed at U_mf first (it packs to the proposed model's packing) */
  if (vfb_tfm2d_advance(S, 0.1)) fail_msg("settle: %s", vfb_last_error());
  double eps_ref = 0;
  for (int i = 0; i < P.nx; i++)
    eps_ref +=
        vfb_tfm2d_field(S, VFB_TFM2D_EPS_S)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, (int)(0.05 / P.h))];
  eps_ref /= P.nx;
  /* empty a circle of diameter D: the solids go to the top of the bed (mass
     is kept by adding them evenly to the cells just below the surface) */
  double removed = 0;
  for (int j = 0; j < P.nz; j++)
    for (int i = 0; i < P.nx; i++) {
      double x = (i + 0.5) * P.h, z = (j + 0.5) * P.h;
      if (hypot(x - xc, z - zc) < 0.5 * D) {
        removed += vfb_tfm2d_field(S, VFB_TFM2D_EPS_S)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, j)];
        vfb_tfm2d_field(S, VFB_TFM2D_EPS_S)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, j)] = 0.0;
      }
    }
  /* the removed solids as a layer on top of the bed, row by row at eps_ref */
  double H = vfb_tfm2d_bed_height(S);
  for (int j = (int)(H / P.h); j < P.nz && removed > 0; j++)
    for (int i = 0; i < P.nx && removed > 0; i++) {
      double *e = &vfb_tfm2d_field(S, VFB_TFM2D_EPS_S)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, j)];
      double add = fmin(fmax(eps_ref - *e, 0.0), removed);
      *e += add;
      removed -= add;
    }
  H = vfb_tfm2d_bed_height(S);
  double t0 = vfb_tfm2d_time(S) + 0.03, t1 = vfb_tfm2d_time(S) + 0.12;
  if (vfb_tfm2d_advance(S, t0)) fail_msg("rise: %s", vfb_last_error());
  double z0 = bubble_z(S, eps_ref, H - 0.01);
  if (vfb_tfm2d_advance(S, t1)) fail_msg("rise: %s", vfb_last_error());
  double z1 = bubble_z(S, eps_ref, H - 0.01);
  double u_b = (z1 - z0) / (t1 - t0), u_dh = 0.5 * sqrt(VFB_G0_EARTH * D);
  print_message("single bubble: z %.4f -> %.4f m, u_b = %.4f m/s, Davidson-Harrison 2D %.4f m/s "
                "(ratio %.3f)\n",
                z0, z1, u_b, u_dh, u_b / u_dh);
  assert_true(isfinite(u_b));
  assert_rel(u_b, u_dh, 0.30);
  vfb_tfm2d_free(S);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_settled_bed_at_rest),
      cmocka_unit_test(test_fluidized_dp_equals_weight),
      cmocka_unit_test(test_newton_tol),
      cmocka_unit_test(test_gas_volume_balance),
      cmocka_unit_test(test_outlet_backflow),
      cmocka_unit_test(test_mirror_symmetry),
      cmocka_unit_test(test_nan_stops_with_cell),
      cmocka_unit_test(test_overpacking_stops),
      cmocka_unit_test(test_compaction_dt),
      cmocka_unit_test(test_compaction_reject),
      cmocka_unit_test(test_extreme_packed_each_model),
      cmocka_unit_test(test_extreme_gamma3_dt_max),
      cmocka_unit_test(test_single_bubble_davidson_harrison),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
