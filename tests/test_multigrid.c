/**
 * # Tests of the multigrid-preconditioned CG (src/tfm2d/multigrid.c) on a real system
 *
 * tests/data/mg-gas-pressure-2mm.bin is the gas-pressure system (div J = 0)
 * of a bubbling figS5-proposed bed at 2 mm (100 x 80 cells, the front/back
 * walls and the granular energy equation on, t = 1.75 s) on which the CG
 * stalled at |r| / |f| = 7e-5 for 200 iterations with the default
 * preconditioner (a W-cycle truncated below level 1, in float): the float
 * cycle is symmetric only to its rounding, and its directions lost their
 * conjugacy. Stored as float32: tx (nx nz), tz (nx (nz + 1)), f, x0 (the
 * solver's first guess), after an 8-byte tag and nx, nz (little-endian).
 *
 * Facts: every cycle the solver offers reaches the gas pressure's tolerance
 * (rtol 1e-6) from the first guess the time step had, and a tight one
 * (1e-10); the residual it reports is the true residual f - A x.
 */
#include "vfb_test.h"

#include "core/status.h"
#include "tfm2d/multigrid.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FIXTURE "tests/data/mg-gas-pressure-2mm.bin"

typedef struct {
  int nx, nz;
  double *tx, *tz, *f, *x0;
} fixture;

static int read_floats(FILE *fp, double *out, size_t n) {
  for (size_t k = 0; k < n; k++) {
    float v;
    if (fread(&v, sizeof v, 1, fp) != 1) return -1;
    out[k] = v;
  }
  return 0;
}

static fixture load(void) {
  fixture F = {0, 0, NULL, NULL, NULL, NULL};
  FILE *fp = fopen(FIXTURE, "rb");
  if (!fp) fail_msg("cannot open %s (tests run from the source tree)", FIXTURE);
  char tag[8];
  int32_t dims[2];
  if (fread(tag, 1, 8, fp) != 8 || memcmp(tag, "VFBMG001", 8) || fread(dims, 4, 2, fp) != 2)
    fail_msg("%s: not a multigrid fixture", FIXTURE);
  F.nx = dims[0], F.nz = dims[1];
  size_t n = (size_t)F.nx * (size_t)F.nz;
  F.tx = malloc(sizeof(double) * n);
  F.tz = malloc(sizeof(double) * (n + (size_t)F.nx));
  F.f = malloc(sizeof(double) * n);
  F.x0 = malloc(sizeof(double) * n);
  if (read_floats(fp, F.tx, n) || read_floats(fp, F.tz, n + (size_t)F.nx) ||
      read_floats(fp, F.f, n) || read_floats(fp, F.x0, n))
    fail_msg("%s: truncated", FIXTURE);
  fclose(fp);
  return F;
}

static void unload(fixture *F) { free(F->tx), free(F->tz), free(F->f), free(F->x0); }

static vfb_mg *operator_of(const fixture *F) {
  size_t n = (size_t)F->nx * (size_t)F->nz;
  vfb_mg *mg = vfb_mg_create(F->nx, F->nz);
  assert_non_null(mg);
  memcpy(vfb_mg_tx(mg), F->tx, sizeof(double) * n);
  memcpy(vfb_mg_tz(mg), F->tz, sizeof(double) * (n + (size_t)F->nx));
  memset(vfb_mg_diag(mg), 0, sizeof(double) * n); /* the gas pressure has no diagonal */
  assert_int_equal(vfb_mg_setup(mg), VFB_SUCCESS);
  return mg;
}

static double norm2(const double *a, size_t n) {
  double s = 0;
  for (size_t k = 0; k < n; k++) s += a[k] * a[k];
  return sqrt(s);
}

/* V, the truncated W (the gas pressure's default: tfm2d.gas_cycle = W,
 * gas_w_depth = 1) and the full W reach rtol 1e-6 and 1e-10 from x0, and
 * the true residual is within the tolerance */
static void test_stalled_gas_pressure_system(void **state) {
  (void)state;
  fixture F = load();
  size_t n = (size_t)F.nx * (size_t)F.nz;
  vfb_mg *mg = operator_of(&F);
  assert_true(vfb_mg_levels(mg) >= 4);
  const int cycle[3] = {1, 2, 2}, depth[3] = {0, 1, 0};
  const char *name[3] = {"V", "W depth 1", "W"};
  const double rtol[2] = {1e-6, 1e-10};
  double *x = malloc(sizeof(double) * n), *r = malloc(sizeof(double) * n);
  for (int c = 0; c < 3; c++)
    for (int t = 0; t < 2; t++) {
      vfb_mg_set_cycle(mg, cycle[c]);
      vfb_mg_set_w_depth(mg, depth[c]);
      memcpy(x, F.x0, sizeof(double) * n);
      vfb_mg_report rep;
      int st = vfb_mg_solve(mg, F.f, x, rtol[t], 0.0, 200, &rep);
      print_message("%-10s rtol %.0e: %s in %d iterations, |r|/|f| %.2e\n", name[c], rtol[t],
                    st ? "FAILED" : "converged", rep.iterations, rep.res / rep.fnorm);
      assert_int_equal(st, VFB_SUCCESS);
      /* the fixture's default cycle took 200 without converging: now a few dozen */
      assert_true(rep.iterations <= 60);
      vfb_mg_residual(mg, F.f, x, r);
      assert_true(norm2(r, n) <= 1.05 * rtol[t] * norm2(F.f, n) + 1e-20);
    }
  free(x), free(r);
  vfb_mg_free(mg);
  unload(&F);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_stalled_gas_pressure_system),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
