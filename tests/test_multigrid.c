/**
 * # Tests of the multigrid-preconditioned CG (src/grid2d/multigrid.c) on a real system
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
 * (1e-10); the residual it reports is the true residual f - A x. On
 * synthetic systems (coefficients over 4 decades): the residual it reports,
 * the W-cycle and its truncation, one thread or two (the same bits), every
 * grid shape the coarsening meets, the diagonal-only setup. And the gas
 * step of grid2d/gas2d.h: Darcy-Forchheimer through a fixed packing.
 */
#include "vfb_test.h"

#include "core/status.h"
#include "grid2d/gas2d.h"
#include "grid2d/multigrid.h"

#include <omp.h>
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

/* ------------------------------------------------------ synthetic systems */
/* Coefficients varying over 4 decades, as K across bed and freeboard, and a
 * smooth right-hand side. */
static void contrast_problem(vfb_mg *mg, int nx, int nz, double *f) {
  double *tx = vfb_mg_tx(mg), *tz = vfb_mg_tz(mg), *dg = vfb_mg_diag(mg);
  srand(7);
  for (int k = 0; k < nx * nz; k++) {
    int j = k / nx;
    double big = j < nz / 2 ? 1.0 : 1e-4;
    tx[k] = big * (0.5 + rand() / (double)RAND_MAX);
    dg[k] = 0;
  }
  for (int k = 0; k < nx * (nz + 1); k++) {
    int j = k / nx;
    double big = j <= nz / 2 ? 1.0 : 1e-4;
    tz[k] = j == 0 ? 0.0 : big * (0.5 + rand() / (double)RAND_MAX);
  }
  for (int k = 0; k < nx * nz; k++) f[k] = sin(0.1 * k) + 0.3;
}

/* |f - A x| / |f| recomputed independently of the CG recursion */
static double true_residual(vfb_mg *mg, const double *f, const double *x, int n) {
  double *r = calloc((size_t)n, sizeof(double));
  vfb_mg_residual(mg, f, x, r);
  double rn = 0, fn = 0;
  for (int k = 0; k < n; k++) rn += r[k] * r[k], fn += f[k] * f[k];
  free(r);
  return sqrt(rn / fn);
}

static void test_multigrid_residual(void **state) {
  (void)state;
  int nx = 64, nz = 48;
  vfb_mg *mg = vfb_mg_create(nx, nz);
  assert_non_null(mg);
  assert_true(vfb_mg_levels(mg) >= 3);
  double *f = calloc((size_t)nx * nz, sizeof(double)), *x = calloc((size_t)nx * nz, sizeof(double));
  contrast_problem(mg, nx, nz, f);
  assert_int_equal(vfb_mg_setup(mg), VFB_SUCCESS);
  vfb_mg_report rep;
  assert_int_equal(vfb_mg_solve(mg, f, x, 1e-10, 0, 100, &rep), VFB_SUCCESS);
  /* round-off bound: coefficients over 4 decades lose ~1e-9 of |f| */
  double rel = true_residual(mg, f, x, nx * nz);
  if (!(rel <= 1e-8)) fail_msg("true residual %g of |f|", rel);
  assert_true(rep.iterations <= 40); /* O(N): a few tens, not hundreds */
  free(f);
  free(x);
  vfb_mg_free(mg);
}

/* The W-cycle preconditioner: the same tolerance in fewer iterations than the
 * V-cycle, and the W truncated below the first coarse level
 * (vfb_mg_set_w_depth 1, the gas pressure's default) in between; and a grid
 * large enough for the threaded region (above VFB_MG_PAR_MIN_CELLS) gives bit
 * for bit the same answer on 1 and 2 threads, with each cycle. */
static void test_multigrid_w_cycle_and_threads(void **state) {
  (void)state;
  int nx = 96, nz = 80, n = nx * nz;
  vfb_mg *mg = vfb_mg_create(nx, nz);
  assert_non_null(mg);
  assert_true(vfb_mg_levels(mg) >= 4); /* so that depth 1 truncates the W */
  double *f = calloc((size_t)n, sizeof(double)), *x[3][2];
  contrast_problem(mg, nx, nz, f);
  static const char *const name[3] = {"V", "W", "W to depth 1"};
  static const int cycle[3] = {1, 2, 2}, depth[3] = {0, 0, 1};
  int its[3][2], threads0 = omp_get_max_threads();
  for (int cyc = 0; cyc < 3; cyc++) {
    vfb_mg_set_cycle(mg, cycle[cyc]);
    vfb_mg_set_w_depth(mg, depth[cyc]);
    for (int th = 0; th < 2; th++) {
      omp_set_num_threads(th + 1);
      x[cyc][th] = calloc((size_t)n, sizeof(double));
      vfb_mg_report rep;
      assert_int_equal(vfb_mg_setup(mg), VFB_SUCCESS);
      assert_int_equal(vfb_mg_solve(mg, f, x[cyc][th], 1e-10, 0, 100, &rep), VFB_SUCCESS);
      its[cyc][th] = rep.iterations;
      double rel = true_residual(mg, f, x[cyc][th], n);
      if (!(rel <= 1e-8))
        fail_msg("%s cycle, %d thread(s): true residual %g of |f|", name[cyc], th + 1, rel);
    }
    if (memcmp(x[cyc][0], x[cyc][1], sizeof(double) * (size_t)n))
      fail_msg("%s cycle: 1 and 2 threads differ", name[cyc]);
    assert_int_equal(its[cyc][0], its[cyc][1]);
  }
  print_message("multigrid 96 x 80: V %d, W %d, W to depth 1 %d iterations (1 and 2 threads "
                "identical)\n",
                its[0][0], its[1][0], its[2][0]);
  omp_set_num_threads(threads0);
  if (!(its[1][0] < its[0][0])) fail_msg("W-cycle %d iterations, V-cycle %d", its[1][0], its[0][0]);
  if (!(its[1][0] <= its[2][0] && its[2][0] <= its[0][0]))
    fail_msg("W to depth 1: %d iterations, not between W (%d) and V (%d)", its[2][0], its[1][0],
             its[0][0]);
  /* the truncation changes the preconditioner (the same solution to the tolerance, not bit
     for bit) */
  if (!memcmp(x[1][0], x[2][0], sizeof(double) * (size_t)n))
    fail_msg("W to depth 1 gave the full W's iterates: the depth is not applied");
  for (int cyc = 0; cyc < 3; cyc++)
    for (int th = 0; th < 2; th++) free(x[cyc][th]);
  free(f);
  vfb_mg_free(mg);
}

/* |f - A x| / |f| from the operator as multigrid.h defines it, written out
 * here from the caller's (natural-layout) coefficients: independent of the
 * solver's own layout and residual. */
static double operator_residual(vfb_mg *mg, int nx, int nz, const double *f, const double *x) {
  const double *tx = vfb_mg_tx(mg), *tz = vfb_mg_tz(mg), *dg = vfb_mg_diag(mg);
  double rn = 0, fn = 0;
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++) {
      int p = j * nx + i, w = j * nx + (i + nx - 1) % nx, e = j * nx + (i + 1) % nx;
      double xp = x[p], a = dg[p] * xp;
      if (nx > 1) a += tx[p] * (xp - x[w]) + tx[e] * (xp - x[e]);
      a += tz[p] * (xp - (j > 0 ? x[p - nx] : 0.0));
      a += tz[p + nx] * (xp - (j < nz - 1 ? x[p + nx] : 0.0));
      rn += (f[p] - a) * (f[p] - a);
      fn += f[p] * f[p];
    }
  return sqrt(rn / fn);
}

/* Grids of every kind of level: even rows (the parity-split layout of
 * multigrid.c) and odd ones (natural), 2 x 2, 2 x 1, 1 x 2, 3 and 5
 * aggregation, a single column and a single row, with and without a
 * diagonal: each solves to 1e-8; its residual, computed here from the
 * operator multigrid.h defines, is the solver's own (vfb_mg_residual) and
 * below 5e-8 of |f| (the CG recursion's 1e-8 plus the round-off of
 * coefficients over 4 decades: 1.9e-8 at 200 x 160); 1 and 2 threads give
 * the same bits. */
static void test_multigrid_grid_shapes(void **state) {
  (void)state;
  static const int shape[][2] = {{200, 160}, {50, 40}, {64, 45}, {45, 64}, {30, 18}, {100, 5},
                                 {12, 7},    {7, 12},  {4, 4},   {2, 9},   {1, 10},  {10, 1}};
  int threads0 = omp_get_max_threads();
  for (size_t s = 0; s < sizeof shape / sizeof shape[0]; s++) {
    int nx = shape[s][0], nz = shape[s][1], n = nx * nz;
    for (int with_diag = 0; with_diag < 2; with_diag++) {
      vfb_mg *mg = vfb_mg_create(nx, nz);
      assert_non_null(mg);
      double *f = calloc((size_t)n, sizeof(double)), *x[2];
      contrast_problem(mg, nx, nz, f);
      double *dg = vfb_mg_diag(mg), *tz = vfb_mg_tz(mg);
      if (with_diag)
        for (int k = 0; k < n; k++) dg[k] = 1e-3 * (1 + k % 5);
      else
        for (int i = 0; i < nx; i++) tz[nz * nx + i] = 1.0; /* Dirichlet at the top */
      vfb_mg_set_cycle(mg, 1 + with_diag);
      vfb_mg_set_w_depth(mg, with_diag);
      int its[2];
      for (int th = 0; th < 2; th++) {
        omp_set_num_threads(th + 1);
        x[th] = calloc((size_t)n, sizeof(double));
        vfb_mg_report rep;
        assert_int_equal(vfb_mg_setup(mg), VFB_SUCCESS);
        if (vfb_mg_solve(mg, f, x[th], 1e-8, 0, 200, &rep))
          fail_msg("%d x %d (diag %d): %s", nx, nz, with_diag, vfb_last_error());
        its[th] = rep.iterations;
        double rel = operator_residual(mg, nx, nz, f, x[th]);
        double own = true_residual(mg, f, x[th], n);
        if (!(fabs(own - rel) <= 1e-6 * rel + 1e-15))
          fail_msg("%d x %d (diag %d): the solver's A x differs from multigrid.h's operator "
                   "(residual %g against %g)",
                   nx, nz, with_diag, own, rel);
        if (!(rel <= 5e-8))
          fail_msg("%d x %d (diag %d), %d thread(s): residual %g of |f| after %d iterations", nx,
                   nz, with_diag, th + 1, rel, rep.iterations);
      }
      if (memcmp(x[0], x[1], sizeof(double) * (size_t)n))
        fail_msg("%d x %d (diag %d): 1 and 2 threads differ", nx, nz, with_diag);
      assert_int_equal(its[0], its[1]);
      free(x[0]);
      free(x[1]);
      free(f);
      vfb_mg_free(mg);
    }
  }
  omp_set_num_threads(threads0);
}

/* vfb_mg_setup_diag after a change of the diagonal alone: the operator of a
 * full setup, bit for bit (the same iterates), on 1 and 2 threads. */
static void test_multigrid_setup_diag(void **state) {
  (void)state;
  int nx = 96, nz = 80, n = nx * nz, threads0 = omp_get_max_threads();
  vfb_mg *mg = vfb_mg_create(nx, nz);
  assert_non_null(mg);
  double *f = calloc((size_t)n, sizeof(double));
  contrast_problem(mg, nx, nz, f);
  vfb_mg_set_cycle(mg, 2);
  vfb_mg_set_w_depth(mg, 1);
  for (int th = 0; th < 2; th++) {
    omp_set_num_threads(th + 1);
    double *xa = calloc((size_t)n, sizeof(double)), *xb = calloc((size_t)n, sizeof(double));
    double *dg = vfb_mg_diag(mg);
    for (int k = 0; k < n; k++) dg[k] = 1e-3 * (1 + k % 7);
    assert_int_equal(vfb_mg_setup(mg), VFB_SUCCESS);
    for (int k = 0; k < n; k++) dg[k] = 1e-2 * (1 + (k * 3) % 11); /* a new diagonal */
    assert_int_equal(vfb_mg_setup_diag(mg), VFB_SUCCESS);
    vfb_mg_report ra, rb;
    assert_int_equal(vfb_mg_solve(mg, f, xa, 1e-10, 0, 100, &ra), VFB_SUCCESS);
    assert_int_equal(vfb_mg_setup(mg), VFB_SUCCESS);
    assert_int_equal(vfb_mg_solve(mg, f, xb, 1e-10, 0, 100, &rb), VFB_SUCCESS);
    assert_int_equal(ra.iterations, rb.iterations);
    if (memcmp(xa, xb, sizeof(double) * (size_t)n))
      fail_msg("%d thread(s): setup_diag and setup give different iterates", th + 1);
    /* and it did take the new diagonal: the solve with the old one differs */
    for (int k = 0; k < n; k++) dg[k] = 1e-3 * (1 + k % 7);
    assert_int_equal(vfb_mg_setup(mg), VFB_SUCCESS);
    for (int k = 0; k < n; k++) xb[k] = 0;
    assert_int_equal(vfb_mg_solve(mg, f, xb, 1e-10, 0, 100, &rb), VFB_SUCCESS);
    assert_true(memcmp(xa, xb, sizeof(double) * (size_t)n) != 0);
    free(xa);
    free(xb);
  }
  omp_set_num_threads(threads0);
  free(f);
  vfb_mg_free(mg);
}

/* gas2d: gas through a fixed uniform packing (solids at rest) reaches the
 * Darcy-Forchheimer balance dp/dz = -beta U / eps_g^2 - rho_g g exactly. */
static void test_gas2d_darcy(void **state) {
  (void)state;
  vfb_grid2d g = {8, 16, 0.004, 8 + 2 * VFB_HALO};
  vfb_gas2d *G = vfb_gas2d_create(&g, 1.2);
  assert_non_null(G);
  double *eg = vfb_grid2d_alloc(&g, VFB_FIELD_CELL), *bx = vfb_grid2d_alloc(&g, VFB_FIELD_XFACE);
  double *bz = vfb_grid2d_alloc(&g, VFB_FIELD_ZFACE), *us = vfb_grid2d_alloc(&g, VFB_FIELD_XFACE);
  double *ws = vfb_grid2d_alloc(&g, VFB_FIELD_ZFACE);
  double e = 0.45, beta = 3.2e4, U = 0.05;
  for (size_t k = 0; k < vfb_grid2d_size(&g, VFB_FIELD_CELL); k++) eg[k] = e;
  for (size_t k = 0; k < vfb_grid2d_size(&g, VFB_FIELD_XFACE); k++) bx[k] = beta;
  for (size_t k = 0; k < vfb_grid2d_size(&g, VFB_FIELD_ZFACE); k++) bz[k] = beta;
  for (int it = 0; it < 200; it++)
    assert_int_equal(vfb_gas2d_step(G, eg, eg, bx, bz, us, ws, U, 9.81, 1e-3, 1e-12), VFB_SUCCESS);
  double grad = (G->p[vfb_grid2d_at(&g, 3, 10)] - G->p[vfb_grid2d_at(&g, 3, 2)]) / (8 * g.h);
  assert_rel(grad, -beta * U / (e * e) - 1.2 * 9.81, 1e-8);
  assert_rel(G->wg[vfb_grid2d_at(&g, 5, 7)], U / e, 1e-8);
  free(eg), free(bx), free(bz), free(us), free(ws);
  vfb_gas2d_free(G);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_stalled_gas_pressure_system),
      cmocka_unit_test(test_multigrid_residual),
      cmocka_unit_test(test_multigrid_w_cycle_and_threads),
      cmocka_unit_test(test_multigrid_setup_diag),
      cmocka_unit_test(test_multigrid_grid_shapes),
      cmocka_unit_test(test_gas2d_darcy),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
