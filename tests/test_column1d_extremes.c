/**
 * # Extremes and convergence of the column1d stage
 *
 * Extremes (the list): Gamma = 10 (A = 20 mm at 11 Hz), U from 0 up
 * to 5 U_mf, an initial packing of 0.62, for each frictional model. Each run
 * either reaches its end or stops with a message naming t; eps_s never passes
 * eps_s_cap in what the run delivered; nothing is NaN.
 *
 * Convergence: the space-time L1 norm of eps_s over one cycle of a vibrated
 * column (window.c) falls as N doubles and as rtol falls; the observed orders
 * are printed.
 */
#include "vfb_test.h"

#include "closures/flow.h"
#include "column1d/column1d.h"
#include "core/fpe.h"
#include "core/scene.h"
#include "core/status.h"

#include <stdlib.h>
#include <string.h>

static vfb_scene *scene(const char *model, const char *extra) {
  char text[4096];
  snprintf(text, sizeof text,
           "include = models/column1d/column.scene\n[column1d]\ncells = 40\nfigures = false\n"
           "[friction]\nmodel = %s\n%s\n",
           model, extra);
  vfb_scene *sc = NULL;
  if (vfb_scene_load_string("test", text, &sc)) fail_msg("scene: %s", vfb_last_error());
  return sc;
}

static void column(const vfb_scene *sc, vfb_column *c) {
  vfb_flow flow;
  assert_int_equal(vfb_column1d_flow_from_scene(sc, &flow), VFB_SUCCESS);
  assert_int_equal(vfb_column_from_scene(sc, &flow, c), VFB_SUCCESS);
}

typedef struct {
  double max_eps;
  int bad;
} watch;

static int watch_cb(void *user, double t, const double *y, const vfb_column_diag *d) {
  (void)t;
  watch *w = user;
  (void)y;
  if (!isfinite(d->dp_gas) || !isfinite(d->sigma_plate) || !isfinite(d->mass)) w->bad = 1;
  if (d->max_eps > w->max_eps) w->max_eps = d->max_eps;
  return 0;
}

static void extreme(const char *what, const char *extra, double t_end) {
  const char *models[3] = {"schaeffer", "srivastava", "proposed"};
  for (int k = 0; k < 3; k++) {
    vfb_scene *sc = scene(models[k], extra);
    vfb_column c;
    column(sc, &c);
    watch w = {0, 0};
    vfb_column_integration in = {t_end, 2e-3, watch_cb, &w, NULL, 0.0};
    vfb_column_stats s;
    vfb_fpe_enable(); /* a NaN made anywhere is a crash, not a number */
    int st = vfb_column_integrate(&c, &in, NULL, &s);
    vfb_fpe_disable();
    print_message("%-22s %-10s %s (%ld steps, max eps_s %.5f, cap %.5f)%s%s\n", what, models[k],
                  st ? "stopped" : "reached the end", s.steps, w.max_eps, c.eps_s_cap,
                  st ? ": " : "", st ? vfb_last_error() : "");
    if (st) {
      assert_int_equal(st, VFB_ESOLVER);
      assert_non_null(strstr(vfb_last_error(), "t = "));
      assert_non_null(strstr(vfb_last_error(), "hint"));
    }
    assert_false(w.bad);
    assert_true(w.max_eps <= c.eps_s_cap);
    vfb_scene_free(sc);
  }
}

static void test_gamma_10(void **state) {
  (void)state;
  /* Gamma = (2 pi 11)^2 0.02 / 9.81 = 9.74: the plate frame's gravity peaks at
   * 10.7 g, so a bed at rest would need p_f = 10.7 W > the cap's 10 W */
  extreme("Gamma = 9.7", "[vibration]\nfrequency = 11\namplitude = 0.02\n[flow]\nu = 0\n", 0.3);
}

static void test_u_up_to_5_umf(void **state) {
  (void)state;
  extreme("U = 0 -> 5 U_mf",
          "[run]\nt_end = 1\n[flow]\nmode = ramp\nu_start_over_umf = 0\nu_over_umf = 5\n"
          "u_mf_model = value\nu_mf_value = 0.0425\n",
          1.0);
}

static void test_dense_start(void **state) {
  (void)state;
  extreme("eps_s,init = 0.62", "[bed]\neps_s_init = 0.62\n[flow]\nu = 0\n", 0.3);
}

/**
 * ## Lift-off: a gas gap opens under the bed and closes again
 * Gamma = 2 (A = 20 mm at 5 Hz): for part of each cycle the plate-frame
 * gravity points up (g(t) < 0 for sin(2 pi f t) < -1/2) and, with the gas at
 * U = U_mf feeding the gap from below, the bed leaves the plate: the bottom
 * cell empties and the bed's lower edge rises by millimetres, then the bed
 * lands. The run reaches its end with the mass conserved.
 */
typedef struct {
  double max_bottom, min_eps0, mass0, max_drift;
  int started;
} gap_watch;

static int gap_cb(void *user, double t, const double *y, const vfb_column_diag *d) {
  (void)t;
  gap_watch *w = user;
  if (!w->started) {
    w->mass0 = d->mass;
    w->min_eps0 = 1;
    w->started = 1;
  }
  w->max_bottom = fmax(w->max_bottom, d->bottom);
  w->min_eps0 = fmin(w->min_eps0, y[0]);
  w->max_drift = fmax(w->max_drift, fabs(d->mass / w->mass0 - 1));
  return 0;
}

static void test_lift_off(void **state) {
  (void)state;
  vfb_scene *sc = scene("proposed", "[vibration]\nfrequency = 5\n"
                                    "amplitude = 0.02\n[flow]\nu_over_umf = 1\nu_mf_model = value\n"
                                    "u_mf_value = 0.0425\n");
  vfb_column c;
  column(sc, &c);
  c.n_cells = 80; /* 2 mm cells: the gap spans cells */
  c.dz = c.length / c.n_cells;
  gap_watch w = {0, 1, 0, 0, 0};
  vfb_column_integration in = {0.6, 2e-3, gap_cb, &w, NULL, 0.0};
  vfb_column_stats s;
  if (vfb_column_integrate(&c, &in, NULL, &s)) fail_msg("%s", vfb_last_error());
  print_message("Gamma = %.2f: gap up to %.2f mm, bottom cell down to eps_s = %.4f, %ld steps\n",
                vfb_vibration_gamma(&c.vib), 1e3 * w.max_bottom, w.min_eps0, s.steps);
  assert_true(w.max_bottom > 2e-3);
  assert_true(w.min_eps0 < 0.05);
  assert_true(w.max_drift < 1e-10);
  vfb_scene_free(sc);
}

/* The window error of runs against the finest, over the last 0.2 s (one cycle). */
static void convergence(const char *model, int n_ref, const int *grids, const double *rtols, int m,
                        double rtol_ref, double min_order) {
  vfb_scene *sc = scene(model, "[vibration]\namplitude = 4.5e-3\n[flow]\nu_over_umf = 1.37\n"
                               "u_mf_model = value\nu_mf_value = 0.0425\n");
  vfb_column c;
  column(sc, &c);
  double t_end = 0.3, t0 = 0.1;
  double *ref = NULL;
  int nref_s = 0;
  vfb_column_stats s;
  c.n_cells = n_ref;
  c.dz = c.length / n_ref;
  c.rtol = rtol_ref;
  c.atol = 1e-2 * rtol_ref;
  if (vfb_column_window(&c, t_end, t0, 2e-3, &ref, &nref_s, &s)) fail_msg("%s", vfb_last_error());
  double prev = NAN;
  for (int k = 0; k < m; k++) {
    c.n_cells = grids[k];
    c.dz = c.length / grids[k];
    c.rtol = rtols[k];
    c.atol = 1e-2 * rtols[k];
    double *p;
    int ns;
    if (vfb_column_window(&c, t_end, t0, 2e-3, &p, &ns, &s)) fail_msg("%s", vfb_last_error());
    assert_int_equal(ns, nref_s);
    double e = vfb_column_window_error(p, grids[k], ref, n_ref, ns);
    double ratio = k > 0 ? (grids[k] != grids[k - 1] ? (double)grids[k] / grids[k - 1]
                                                     : rtols[k - 1] / rtols[k])
                         : 1;
    double order = k > 0 ? log(prev / e) / log(ratio) : NAN;
    print_message("%s N = %3d rtol = %.0e: L1 error %.4e, %ld steps%s", model, grids[k], rtols[k],
                  e, s.steps, k > 0 ? "" : "\n");
    if (k > 0) {
      print_message(", observed order %.2f (in %s)\n", order,
                    grids[k] != grids[k - 1] ? "dz" : "rtol");
      assert_true(e < prev);
      assert_true(order > min_order);
    }
    prev = e;
    free(p);
  }
  free(ref);
  vfb_scene_free(sc);
}

static void test_convergence_grid(void **state) {
  (void)state;
  /* S&S: its solids pressure damps the 1D voidage instability, so eps_s(z,t)
   * converges; first-order upwinding gives order ~1 (0.8 to 1.1 measured).
   * (The proposed and Schaeffer beds grow gas layers from round-off: one cycle
   * of their maps does not converge pointwise; README.) */
  const int grids[3] = {20, 40, 80};
  const double rtols[3] = {1e-6, 1e-6, 1e-6};
  convergence("srivastava", 160, grids, rtols, 3, 1e-6, 0.5);
}

static void test_convergence_rtol(void **state) {
  (void)state;
  const int grids[4] = {40, 40, 40, 40};
  const double rtols[4] = {1e-3, 1e-4, 1e-5, 1e-6};
  convergence("proposed", 40, grids, rtols, 4, 1e-8, 0.5);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_gamma_10),         cmocka_unit_test(test_u_up_to_5_umf),
      cmocka_unit_test(test_dense_start),      cmocka_unit_test(test_lift_off),
      cmocka_unit_test(test_convergence_grid), cmocka_unit_test(test_convergence_rtol),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
