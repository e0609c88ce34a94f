/**
 * # Fig. 6G against Eqs. S1-S4, written out again from the SI
 *
 * `vfb closures` on models/closures/fig6g.scene writes fig6g.dat; here every
 * row is recomputed by a second, deliberately plain transcription of the SI
 * (Eq. S1 for the proposed p_c, MFiX's S&S p_c with its linear extension,
 * Schaeffer's P*, and Eq. S2 for p_f/p_c), sharing no code with src/closures,
 * and must agree to 1e-9 relative (the criterion).
 */
#include "vfb_test.h"

#include "core/scene.h"
#include "core/status.h"

#include <stdlib.h>
#include <string.h>

int vfb_closures_tabulate(const vfb_scene *sc, const char *dir, int make_figures);

/* Fig. 6G inputs (SI) and Table S3 */
static const double gd = 65, theta = 1e-4, div_u = -10, n = 1.03, rho = 2500, dp = 238e-6;
static const double phi_deg = 28.5, emax = 0.63, eminf = 0.5, apc = 1e24, delta = 0.01;

static double ratio_s2(void) { /* Eq. S2 with S:S = gd^2/2 */
  double phi = phi_deg * M_PI / 180.0;
  double zeta = sqrt(gd * gd / 2.0 + theta / (dp * dp));
  return pow(1.0 - div_u / (n * sqrt(2.0) * sin(phi) * zeta), n - 1.0);
}

static double p_proposed(double e) { /* Eq. S1 */
  double k = pow((emax - eminf) * gd * dp, 2) * rho;
  if (e > emax - delta) return k / (delta * delta) + apc * pow(e + delta - emax, 10);
  if (e >= eminf) return 2.0 * atan(1e4 * (e - eminf)) / M_PI * k / pow(emax - e, 2);
  return 0.0;
}

static double pc_ss_raw(double e) { return 0.05 * pow(e - eminf, 2) / pow(emax - e, 5); }

static double p_srivastava(double e) {
  if (e <= eminf) return 0.0;
  double x = emax - delta;
  if (e <= x) return pc_ss_raw(e);
  double slope =
      0.05 * (2 * (x - eminf) / pow(emax - x, 5) + 5 * pow(x - eminf, 2) / pow(emax - x, 6));
  return pc_ss_raw(x) + slope * (e - x);
}

static double p_schaeffer(double e) { return e > emax ? apc * pow(e - emax, 10) : 0.0; }

static void test_fig6g_table(void **state) {
  (void)state;
  vfb_scene *sc = NULL;
  if (vfb_scene_load("models/closures/fig6g.scene", NULL, 0, &sc) != VFB_SUCCESS)
    fail_msg("%s", vfb_last_error());
  char dir[] = "/tmp/vfb-fig6g-XXXXXX";
  assert_non_null(mkdtemp(dir));
  assert_int_equal(vfb_closures_tabulate(sc, dir, 0), VFB_SUCCESS);
  vfb_scene_free(sc);
  char path[256], line[512];
  snprintf(path, sizeof path, "%s/fig6g.dat", dir);
  FILE *f = fopen(path, "r");
  assert_non_null(f);
  int rows = 0, header = 0;
  double worst = 0, r = ratio_s2();
  while (fgets(line, sizeof line, f)) {
    if (!strcmp(line, "# eps_s p_schaeffer p_srivastava p_proposed\n")) header = 1;
    if (line[0] == '#') continue;
    double e, a, b, c;
    assert_int_equal(sscanf(line, "%lf %lf %lf %lf", &e, &a, &b, &c), 4);
    const double want[3] = {p_schaeffer(e), r * p_srivastava(e), r * p_proposed(e)};
    const double got[3] = {a, b, c};
    for (int k = 0; k < 3; k++) {
      double err = want[k] == 0 ? fabs(got[k]) : fabs(got[k] / want[k] - 1.0);
      if (err > worst) worst = err;
      if (err > 1e-9)
        fail_msg("eps_s = %g column %d: %.15g, expected %.15g", e, k + 2, got[k], want[k]);
    }
    if (rows == 0) assert_abs(e, 0.45, 1e-12);
    rows++;
  }
  fclose(f);
  assert_true(header);
  assert_true(rows >= 400);
  printf("fig6g.dat: %d rows, worst relative difference %.2e (limit 1e-9)\n", rows, worst);
  /* p_f / p_c = 1.00626 at these inputs (docs/closures.md Sec. 1.3) */
  assert_rel(r, 1.00626, 1e-5);
  snprintf(line, sizeof line, "rm -rf '%s'", dir);
  assert_int_equal(system(line), 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_fig6g_table)};
  return cmocka_run_group_tests_name("fig6g", tests, NULL, NULL);
}
