/**
 * # Tests of the column1d stage: the physics of a 1D bed
 *
 * Coarse columns (40 cells of 4 mm, the bed is 26 of them) so that the suite
 * takes seconds. Each test states the fact it checks and where the expected
 * number comes from.
 */
#include "vfb_test.h"

#include "closures/closures.h"
#include "closures/flow.h"
#include "column1d/column1d.h"
#include "core/constants.h"
#include "core/scene.h"
#include "core/status.h"

#include <stdlib.h>
#include <string.h>

/* A scene of `cells` cells from text on top of the column's base scene. */
static vfb_scene *scene_n(int cells, const char *extra) {
  char text[4096];
  snprintf(text, sizeof text,
           "include = models/column1d/column.scene\n"
           "[column1d]\ncells = %d\nfigures = false\n%s\n",
           cells, extra);
  vfb_scene *sc = NULL;
  int st = vfb_scene_load_string("test", text, &sc);
  if (st) fail_msg("scene: %s", vfb_last_error());
  return sc;
}
static vfb_scene *scene(const char *extra) { return scene_n(40, extra); }

static void column(const vfb_scene *sc, vfb_column *c) {
  vfb_flow flow;
  assert_int_equal(vfb_column1d_flow_from_scene(sc, &flow), VFB_SUCCESS);
  assert_int_equal(vfb_column_from_scene(sc, &flow, c), VFB_SUCCESS);
}

/* Sampler: mass drift and time means of the plate stresses. */
typedef struct {
  double mass0, max_drift, t_avg0, sum_dp, sum_sigma, max_eps;
  long n;
  vfb_column_diag last;
} probe;

static int probe_cb(void *user, double t, const double *y, const vfb_column_diag *d) {
  (void)y;
  probe *p = user;
  if (t == 0) p->mass0 = d->mass;
  double drift = fabs(d->mass / p->mass0 - 1.0);
  if (drift > p->max_drift) p->max_drift = drift;
  if (d->max_eps > p->max_eps) p->max_eps = d->max_eps;
  if (t >= p->t_avg0) {
    p->sum_dp += d->dp_gas;
    p->sum_sigma += d->sigma_plate;
    p->n++;
  }
  p->last = *d;
  return 0;
}

static int integrate(const vfb_column *c, double t_end, probe *p, vfb_column_stats *s) {
  memset(p, 0, sizeof *p);
  p->t_avg0 = 0.5 * t_end;
  vfb_column_integration in = {t_end, 0.01, probe_cb, p, NULL, 0.0};
  return vfb_column_integrate(c, &in, NULL, s);
}

/**
 * ## A static bed
 * U = 0: the bed settles from 0.55 until the frictional pressure holds it.
 * Solids mass is a linear invariant: conserved to 1e-10. At rest the solids
 * stress on the plate carries the whole bed: W = (rho_p - rho_g) g eps_s H
 * = 1429.1 Pa (Table S4 numbers), within 0.5 %. The packing it settles at
 * lies below eps_s_cap and above eps_s_max - delta + (W/A_pc)^(1/10) - 0.003
 * for the proposed model (its A_pc term holds the bed: 0.6283 at the plate).
 */
static void static_bed(const char *model, double eps_lo, double eps_hi) {
  char extra[256];
  /* 80 cells: the partly filled surface cell of a 40-cell bed can hold up to
   * 0.8 % of W loosely (README, "Limits") */
  snprintf(extra, sizeof extra, "[flow]\nu = 0\n[friction]\nmodel = %s\n", model);
  vfb_scene *sc = scene_n(80, extra);
  vfb_column c;
  column(sc, &c);
  probe p;
  vfb_column_stats s;
  int st = integrate(&c, 1.0, &p, &s);
  if (st) fail_msg("%s", vfb_last_error());
  assert_true(p.max_drift < 1e-10);
  assert_rel(p.last.sigma_plate, c.weight, 5e-3);
  assert_rel(c.weight, 1429.12, 1e-4);
  assert_true(p.last.max_eps > eps_lo && p.last.max_eps < eps_hi);
  assert_true(p.max_eps <= c.eps_s_cap);
  assert_true(s.steps > 0);
  vfb_scene_free(sc);
}

static void test_static_proposed(void **state) {
  (void)state;
  /* 0.62 + (1429/1e24)^(1/10) = 0.6283 */
  static_bed("proposed", 0.626, 0.629);
}
static void test_static_schaeffer(void **state) {
  (void)state;
  /* 0.63 + (1429/1e24)^(1/10) = 0.6383 */
  static_bed("schaeffer", 0.636, 0.639);
}
static void test_static_srivastava(void **state) {
  (void)state;
  /* S&S p_c = Fr (eps - 0.5)^2/(0.63 - eps)^5 = 1429 Pa at eps = 0.582 */
  static_bed("srivastava", 0.578, 0.586);
}

/**
 * ## A bed riding on the vibrated plate
 * Gamma = 0.45 (Table S4), U = 0: the packed bed moves with the plate. In the
 * plate frame its weight is W g(t)/g0, carried by the plate's solids stress
 * and the gas: sigma_plate + dp_gas = W g(t)/9.81 at every instant, up to the
 * bed's own (elastic) accelerations; checked to 2 % over the second half
 * second (measured: 0.9 % at most).
 */
typedef struct {
  double w, t0, max_dev;
} ride;

static int ride_cb(void *user, double t, const double *y, const vfb_column_diag *d) {
  (void)y;
  ride *r = user;
  if (t < r->t0) return 0;
  double dev = fabs((d->sigma_plate + d->dp_gas) / (r->w * d->g / VFB_G0_EARTH) - 1.0);
  if (dev > r->max_dev) r->max_dev = dev;
  return 0;
}

static void test_riding_bed(void **state) {
  (void)state;
  vfb_scene *sc = scene_n(80, "[flow]\nu = 0\n[vibration]\namplitude = 4.5e-3\n");
  vfb_column c;
  column(sc, &c);
  ride r = {c.weight, 0.6, 0};
  vfb_column_integration in = {1.0, 2e-3, ride_cb, &r, NULL, 0.0};
  vfb_column_stats s;
  if (vfb_column_integrate(&c, &in, NULL, &s)) fail_msg("%s", vfb_last_error());
  print_message("riding bed: max |(sigma_plate + dp)/(W g(t)/g0) - 1| = %.4f\n", r.max_dev);
  assert_true(r.max_dev < 0.02);
  vfb_scene_free(sc);
}

/**
 * ## A fluidized bed
 * U = 1.5 U_mf (U_mf measured for each model, auto), no vibration: the gas
 * carries the bed, so the time-mean plate pressure drop equals W within 1 %.
 */
static void fluidized(const char *model) {
  char extra[256];
  snprintf(extra, sizeof extra,
           "[run]\nt_end = 3\n[flow]\nu_over_umf = 1.5\nu_mf_model = auto\n[friction]\nmodel = "
           "%s\n",
           model);
  vfb_scene *sc = scene(extra);
  vfb_column c;
  column(sc, &c);
  probe p;
  vfb_column_stats s;
  int st = integrate(&c, 3.0, &p, &s);
  if (st) fail_msg("%s", vfb_last_error());
  double dp = p.sum_dp / p.n;
  print_message("%s: U = %.4g m/s, time-mean dp/W = %.5f, sigma_plate/W = %.5f\n", model, c.flow.u,
                dp / c.weight, p.sum_sigma / p.n / c.weight);
  assert_rel(dp, c.weight, 1e-2);
  assert_true(p.max_drift < 1e-10);
  vfb_scene_free(sc);
}
static void test_fluidized_proposed(void **state) {
  (void)state;
  fluidized("proposed");
}
static void test_fluidized_srivastava(void **state) {
  (void)state;
  fluidized("srivastava");
}

/**
 * ## U_mf by decreasing U
 * The measured U_mf (the knee of dp(U)) must agree with the Ergun force
 * balance (closures umf.c) at the measured eps_s,mf within 3 %: the column's
 * fixed bed obeys Gidaspow's dense (Ergun) drag. U_mf also depends on the
 * model through the packing: Schaeffer packs tighter than the proposed model,
 * which packs tighter than S&S, so U_mf(Schaeffer) < U_mf(proposed) <
 * U_mf(S&S).
 */
static void test_umf(void **state) {
  (void)state;
  const char *models[3] = {"schaeffer", "proposed", "srivastava"};
  double umf[3];
  for (int k = 0; k < 3; k++) {
    char extra[128];
    snprintf(extra, sizeof extra, "[friction]\nmodel = %s\n", models[k]);
    vfb_scene *sc = scene(extra);
    vfb_column c;
    column(sc, &c);
    vfb_umf_params up;
    vfb_umf_from_scene(sc, &up);
    vfb_umf_result r;
    int st = vfb_column_umf(&c, 2.0 * vfb_umf_wen_yu(&up), 10.0, &r);
    if (st) fail_msg("%s: %s", models[k], vfb_last_error());
    double ergun = vfb_umf_ergun(&up, r.eps_s_mf);
    print_message("%s: U_mf = %.5f m/s at eps_s,mf = %.4f; Ergun %.5f (%+.2f %%)\n", models[k],
                  r.u_mf, r.eps_s_mf, ergun, 100 * (r.u_mf / ergun - 1));
    assert_rel(r.u_mf, ergun, 3e-2);
    assert_rel(r.weight, c.weight, 2e-2); /* the fluidized branch is W */
    umf[k] = r.u_mf;
    /* vfb_umf_auto is the same procedure */
    double u_auto, e_auto;
    assert_int_equal(vfb_umf_auto(sc, &u_auto, &e_auto), VFB_SUCCESS);
    assert_rel(u_auto, r.u_mf, 1e-9);
    if (k == 1) {
      /* flow.u_mf_model = auto is the stage's measurement, not a closure's:
         the closures refuse it, column1d measures it and hands it on */
      assert_int_equal(vfb_scene_set(sc, "flow.u_mf_model=auto", 1), VFB_SUCCESS);
      vfb_flow flow;
      assert_int_equal(vfb_flow_from_scene(sc, &flow), VFB_EINVAL);
      assert_int_equal(vfb_column1d_flow_from_scene(sc, &flow), VFB_SUCCESS);
      assert_true(flow.u_mf == u_auto && flow.eps_s_mf == e_auto);
      assert_string_equal(flow.u_mf_how, "measured");
    }
    vfb_umf_result_free(&r);
    vfb_scene_free(sc);
  }
  assert_true(umf[0] < umf[1] && umf[1] < umf[2]);
}

/**
 * ## eps_s_cap
 * The packing at which p_f of a bed at rest is 10 W (W = 1429 Pa): Schaeffer
 * 0.63 + (14291/1e24)^(1/10) = 0.6403, proposed 0.62 + the same = 0.6303.
 */
static void test_eps_s_cap(void **state) {
  (void)state;
  vfb_scene *sc = scene("[flow]\nu = 0\n[friction]\nmodel = schaeffer\n");
  vfb_column c;
  column(sc, &c);
  assert_rel(c.eps_s_cap, 0.63 + pow(14291.2e-24, 0.1), 1e-4);
  vfb_scene_free(sc);
  sc = scene("[flow]\nu = 0\n[friction]\nmodel = proposed\n");
  column(sc, &c);
  assert_rel(c.eps_s_cap, 0.62 + pow(14291.2e-24, 0.1), 1e-4);
  vfb_scene_free(sc);
}

/**
 * ## Overpacking and NaN stop the run with a message
 * An initial packing of 0.62 with S&S (eps_s_cap = 0.60) is past the cap; a
 * NaN in the state is named with its cell.
 */
static void test_overpacked_stops(void **state) {
  (void)state;
  vfb_scene *sc =
      scene("[bed]\neps_s_init = 0.62\n[flow]\nu = 0\n[friction]\nmodel = srivastava\n");
  vfb_column c;
  column(sc, &c);
  probe p;
  vfb_column_stats s;
  assert_int_equal(integrate(&c, 0.1, &p, &s), VFB_ESOLVER);
  assert_non_null(strstr(vfb_last_error(), "exceeds eps_s_cap"));
  assert_non_null(strstr(vfb_last_error(), "t = "));
  assert_non_null(strstr(vfb_last_error(), "cell"));
  /* a NaN */
  double *y = malloc(sizeof(double) * (size_t)vfb_column_size(&c));
  vfb_column_initial(&c, y);
  y[2 * 7] = NAN;
  vfb_column_integration in = {0.1, 0.01, NULL, NULL, y, 0.0};
  assert_int_equal(vfb_column_integrate(&c, &in, NULL, &s), VFB_ESOLVER);
  assert_non_null(strstr(vfb_last_error(), "eps_s = nan in cell 7"));
  free(y);
  vfb_scene_free(sc);
}

/**
 * ## A CVODE failure names t and the flag and keeps the samples so far
 */
static void test_cvode_failure(void **state) {
  (void)state;
  vfb_scene *sc = scene("[flow]\nu = 0\n[column1d]\nrtol = 1e-14\natol = 1e-30\nmax_steps = 200\n");
  vfb_column c;
  column(sc, &c);
  probe p;
  vfb_column_stats s;
  assert_int_equal(integrate(&c, 1.0, &p, &s), VFB_ESOLVER);
  assert_non_null(strstr(vfb_last_error(), "CVODE failed at t = "));
  assert_non_null(strstr(vfb_last_error(), "flag -"));
  assert_true(s.steps >= 200);
  vfb_scene_free(sc);
}

/**
 * ## The 1D strain rate and the Jacobian's band
 * dy/dt of cell i must not depend on unknowns more than 2 places away in y
 * (the band the solver is given): perturb one unknown, look where dy/dt moves.
 */
static void test_band(void **state) {
  (void)state;
  vfb_scene *sc = scene("[flow]\nu = 0.05\n[vibration]\namplitude = 4.5e-3\n");
  vfb_column c;
  column(sc, &c);
  int n = vfb_column_size(&c);
  double *y = malloc(sizeof(double) * (size_t)n), *f0 = malloc(sizeof(double) * (size_t)n),
         *f1 = malloc(sizeof(double) * (size_t)n);
  vfb_column_initial(&c, y);
  for (int k = 0; k < n; k++)
    y[k] += (k % 2 ? 0.01 * sin(k) : 0.002 * cos(k)) * (y[k] > 0 || k % 2);
  vfb_column_rhs(&c, 0.03, y, f0);
  for (int k = 0; k < n; k++) {
    double save = y[k];
    y[k] += 1e-6;
    vfb_column_rhs(&c, 0.03, y, f1);
    y[k] = save;
    for (int m = 0; m < n; m++)
      if (abs(m - k) > 2 && f1[m] != f0[m]) fail_msg("d f[%d]/d y[%d] != 0 outside the band", m, k);
  }
  free(y);
  free(f0);
  free(f1);
  vfb_scene_free(sc);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_static_proposed),
      cmocka_unit_test(test_static_schaeffer),
      cmocka_unit_test(test_static_srivastava),
      cmocka_unit_test(test_riding_bed),
      cmocka_unit_test(test_fluidized_proposed),
      cmocka_unit_test(test_fluidized_srivastava),
      cmocka_unit_test(test_umf),
      cmocka_unit_test(test_eps_s_cap),
      cmocka_unit_test(test_overpacked_stops),
      cmocka_unit_test(test_cvode_failure),
      cmocka_unit_test(test_band),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
