/**
 * # VTK snapshots and their numbers (vfb_vtk_write, vfb_format_g9; src/core/output.c)
 *
 * The snapshots hold every number as "%.9g" would print it. vfb_format_g9
 * writes those characters without the C library's conversion; here it must
 * give exactly snprintf's characters for the values a run writes (fractions,
 * pressures, velocities of either sign), for any bit pattern of a double,
 * and at the edges of %g: the switch to the exponent form at 1e-4 and 1e9,
 * rounding that carries into a new digit (999999999.6), values a hair from
 * a half-way point. Then a snapshot large enough to be formatted in
 * parallel is written on one and on two threads: the same bytes, and read
 * back it gives the grid, the time and each number as strtod reads "%.9g".
 * A bad value or line is reported with the line it is on, the data lines
 * counted.
 */
#include "vfb_test.h"

#include "core/output.h"
#include "core/status.h"

#include <math.h>
#include <omp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static uint64_t rng_state = 0x9e3779b97f4a7c15ULL;
static uint64_t next_u64(void) { /* xorshift64*: a fixed, portable sequence */
  rng_state ^= rng_state >> 12;
  rng_state ^= rng_state << 25;
  rng_state ^= rng_state >> 27;
  return rng_state * 0x2545f4914f6cdd1dULL;
}
static double next_unit(void) { return (double)(next_u64() >> 11) * 0x1.0p-53; }

/* vfb_format_g9(v) against snprintf "%.9g"; the count of mismatches (the
   first few printed) */
static int check_value(double v) {
  char ours[VFB_G9_BYTES], ref[64];
  int n = vfb_format_g9(ours, v);
  int m = snprintf(ref, sizeof ref, "%.9g", v);
  if (n != m || strcmp(ours, ref) != 0) {
    print_message("  %a: vfb_format_g9 '%s' (%d), printf '%s' (%d)\n", v, ours, n, ref, m);
    return 1;
  }
  return 0;
}

static void test_format_edges(void **state) {
  (void)state;
  const double v[] = {0.0,
                      -0.0,
                      1.0,
                      -1.0,
                      0.5,
                      0.55,
                      0.63036351,
                      1e-4,
                      9.99999999e-5,
                      9.999999995e-5,
                      9.9999999949e-5,
                      1.00000000e-5,
                      123456789.0,
                      999999999.0,
                      999999999.4,
                      999999999.5,
                      999999999.6,
                      1e9,
                      1e9 + 1,
                      12345678.95,
                      0.1234567895,
                      0.0583668437,
                      1429.12099,
                      1e-19,
                      9.9e-20,
                      1e35,
                      3.4e38,
                      1e300,
                      1e-300,
                      4.9e-324,
                      INFINITY,
                      -INFINITY,
                      NAN,
                      2.5,
                      1.5e-7,
                      -6.02e23};
  int bad = 0;
  for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) bad += check_value(v[k]);
  /* each power of ten and its neighbours one ulp away */
  for (int e = -25; e <= 40; e++) {
    double p = pow(10.0, e);
    bad += check_value(p) + check_value(nextafter(p, 0)) + check_value(nextafter(p, INFINITY));
    double h = 9.999999995 * pow(10.0, e); /* rounds into the next decade */
    bad += check_value(h) + check_value(nextafter(h, 0)) + check_value(nextafter(h, INFINITY));
  }
  assert_int_equal(bad, 0);
}

/* a million values as a run writes them: 1e-12 .. 1e6 in magnitude, either
   sign, evenly in log; then a million arbitrary bit patterns (every
   exponent, NaNs and subnormals included) */
static void test_format_random(void **state) {
  (void)state;
  int bad = 0;
  for (int k = 0; k < 1000000 && bad < 10; k++) {
    double v = pow(10.0, -12.0 + 18.0 * next_unit());
    bad += check_value(k % 3 == 0 ? -v : v);
  }
  for (int k = 0; k < 1000000 && bad < 10; k++) {
    uint64_t bits = next_u64();
    double v;
    memcpy(&v, &bits, sizeof v);
    bad += check_value(v);
  }
  /* values a hair from a half-way point of the ninth digit: where the
     long-double product must not decide alone */
  for (int k = 0; k < 200000 && bad < 10; k++) {
    double digits = 1e8 + floor(9e8 * next_unit()) + 0.5;
    double v = digits * pow(10.0, -8.0 + (int)(next_u64() % 20) - 10);
    bad += check_value(v) + check_value(nextafter(v, 0)) + check_value(nextafter(v, INFINITY));
  }
  assert_int_equal(bad, 0);
}

static char *slurp(const char *path, size_t *len) {
  FILE *f = fopen(path, "rb");
  assert_non_null(f);
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *s = malloc((size_t)n + 1);
  assert_non_null(s);
  assert_int_equal(fread(s, 1, (size_t)n, f), (size_t)n);
  s[n] = 0;
  fclose(f);
  *len = (size_t)n;
  return s;
}

static void test_snapshot_threads_and_read_back(void **state) {
  (void)state;
  enum { NX = 200, NZ = 160 }; /* 32,000 cells: formatted in parallel */
  vfb_field2d f = {.nx = NX, .nz = NZ, .dx = 1e-3, .dz = 1e-3, .time = 10.02, .nfields = 2};
  snprintf(f.names[0], sizeof f.names[0], "eps_s");
  snprintf(f.names[1], sizeof f.names[1], "u_s_z");
  for (int k = 0; k < 2; k++) {
    f.data[k] = malloc(sizeof(double) * NX * NZ);
    assert_non_null(f.data[k]);
  }
  for (int c = 0; c < NX * NZ; c++) {
    f.data[0][c] = 0.63 * next_unit() * next_unit();
    f.data[1][c] = (next_unit() - 0.5) * pow(10.0, -8.0 + 8.0 * next_unit());
  }
  f.data[1][7] = 0.0;
  char one[] = "/tmp/vfb-test-vtk1.XXXXXX", two[] = "/tmp/vfb-test-vtk2.XXXXXX";
  int fd1 = mkstemp(one), fd2 = mkstemp(two);
  assert_true(fd1 >= 0 && fd2 >= 0);
  close(fd1);
  close(fd2);
  int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  assert_int_equal(vfb_vtk_write(one, &f, "test"), 0);
  omp_set_num_threads(2);
  assert_int_equal(vfb_vtk_write(two, &f, "test"), 0);
  omp_set_num_threads(threads);
  size_t n1, n2;
  char *s1 = slurp(one, &n1), *s2 = slurp(two, &n2);
  assert_int_equal(n1, n2);
  assert_memory_equal(s1, s2, n1);
  free(s1);
  free(s2);
  vfb_field2d r;
  assert_int_equal(vfb_vtk_read(two, &r), 0);
  assert_int_equal(r.nx, NX);
  assert_int_equal(r.nz, NZ);
  assert_int_equal(r.nfields, 2);
  assert_true(r.time == 10.02);
  int bad = 0;
  for (int k = 0; k < 2; k++)
    for (int c = 0; c < NX * NZ; c++) {
      char ref[64];
      snprintf(ref, sizeof ref, "%.9g", f.data[k][c]);
      bad += r.data[k][c] != strtod(ref, NULL);
    }
  assert_int_equal(bad, 0);
  vfb_vtk_free(&r);
  for (int k = 0; k < 2; k++) free(f.data[k]);
  unlink(one);
  unlink(two);
}

/* A legacy VTK file with `data` after the header (lines 1-13: the header,
 * the TIME field data on line 10, LOOKUP_TABLE on line 13) fails to read
 * with "PATH:LINE: " and `what` in the message. */
static void expect_vtk_error(const char *data, int line, const char *what) {
  char path[] = "/tmp/vfb-test-vtkline.XXXXXX";
  int fd = mkstemp(path);
  assert_true(fd >= 0);
  FILE *f = fdopen(fd, "w");
  assert_non_null(f);
  fprintf(f,
          "# vtk DataFile Version 3.0\ntitle\nASCII\nDATASET STRUCTURED_POINTS\n"
          "DIMENSIONS 3 3 1\nSPACING 1 1 1\nORIGIN 0 0 0\nFIELD FieldData 1\n"
          "TIME 1 1 double\n0.5\nCELL_DATA 4\nSCALARS eps_s double 1\nLOOKUP_TABLE default\n%s",
          data);
  fclose(f);
  vfb_field2d r;
  assert_int_equal(vfb_vtk_read(path, &r), 2);
  char want[64];
  snprintf(want, sizeof want, "%s:%d: ", path, line);
  if (!strstr(vfb_last_error(), want) || !strstr(vfb_last_error(), what))
    fail_msg("'%s': expected '%s' and '%s'", vfb_last_error(), want, what);
  unlink(path);
}

/* The line numbers of errors count the data lines (the values are read
 * across newlines). */
static void test_read_error_lines(void **state) {
  (void)state;
  expect_vtk_error("0.1 0.2\n0.3 abc\n", 15, "value 3 missing");
  expect_vtk_error("0.1\n0.2\n\n0.3\nxyz\n", 18, "value 3 missing");
  expect_vtk_error("0.1 0.2\n0.3 0.4\n\nJUNK\n", 17, "unexpected line 'JUNK'");
  expect_vtk_error("0.1 0.2 0.3 0.4\nJUNK\n", 15, "unexpected line 'JUNK'");
  expect_vtk_error("0.1 0.2\n", 14, "value 2 missing");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_format_edges),
      cmocka_unit_test(test_format_random),
      cmocka_unit_test(test_snapshot_threads_and_read_back),
      cmocka_unit_test(test_read_error_lines),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
