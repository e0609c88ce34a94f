/* core/rowsteal.h: every row of every loop is handed out exactly once, on
 * any number of threads, however unequal the threads' speeds; each thread's
 * rows form one contiguous run; one thread takes them in order. */
#include "vfb_test.h"

#include "core/rowsteal.h"

#include <omp.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum { ROWS = 161, LOOPS = 400, MAXT = 5 };

static vfb_steal *steal_new(void) {
  vfb_steal *W = aligned_alloc(64, sizeof *W);
  assert_non_null(W);
  memset(W, 0, sizeof *W);
  return W;
}

/* a few microseconds of work, longer on some threads and rows */
static void spin(int us) {
  struct timespec t0, t;
  clock_gettime(CLOCK_MONOTONIC, &t0);
  do clock_gettime(CLOCK_MONOTONIC, &t);
  while ((t.tv_sec - t0.tv_sec) * 1000000L + (t.tv_nsec - t0.tv_nsec) / 1000 < us);
}

static void check_team(int nt, bool skewed) {
  vfb_steal *W = steal_new();
  static int owner[ROWS], count[ROWS];
  long stolen = 0;
  for (int loop = 0; loop < LOOPS; loop++) {
    int j0 = loop % 3, j1 = ROWS - (loop % 5); /* ranges that change */
    for (int j = 0; j < ROWS; j++) owner[j] = -1, count[j] = 0;
#pragma omp parallel num_threads(nt)
    {
      int t = omp_get_thread_num();
      VFB_STEAL_FOR(W, j, j0, j1) {
#pragma omp atomic
        count[j]++;
        owner[j] = t;
        if (skewed && t == loop % nt && j % 7 == 0) spin(20);
      }
    }
    for (int j = 0; j < ROWS; j++) {
      bool in = j >= j0 && j < j1;
      if (count[j] != (in ? 1 : 0))
        fail_msg("%d threads, loop %d: row %d handed out %d times", nt, loop, j, count[j]);
    }
    /* each thread's rows contiguous: owners change at most nt - 1 times */
    int changes = 0;
    for (int j = j0 + 1; j < j1; j++) changes += owner[j] != owner[j - 1];
    assert_true(changes <= nt - 1);
    /* rows away from their static block (stolen) */
    for (int j = j0; j < j1; j++) {
      int t = owner[j], first, end;
      vfb_steal_block(t, nt, j0, j1, &first, &end);
      stolen += j < first || j >= end;
    }
  }
  if (skewed && nt > 1) assert_true(stolen > 0); /* the slow thread's partner took rows */
  free(W);
}

static void test_rows_once(void **state) {
  (void)state;
  for (int nt = 1; nt <= MAXT; nt++) check_team(nt, false);
}

static void test_rows_once_skewed(void **state) {
  (void)state;
  for (int nt = 2; nt <= MAXT; nt++) check_team(nt, true);
}

/* outside a parallel region: the rows in order */
static void test_serial_in_order(void **state) {
  (void)state;
  vfb_steal *W = steal_new();
  int next = 3;
  VFB_STEAL_FOR(W, j, 3, 17) {
    assert_int_equal(j, next);
    next++;
  }
  assert_int_equal(next, 17);
  int none = 0;
  VFB_STEAL_FOR(W, j, 5, 5) none++;
  assert_int_equal(none, 0);
  free(W);
}

/* rows beyond 16 bits: the static blocks, each row once */
static void test_wide_rows(void **state) {
  (void)state;
  vfb_steal *W = steal_new();
  enum { N = 70000 };
  static unsigned char seen[N];
  memset(seen, 0, sizeof seen);
  int twice = 0;
#pragma omp parallel num_threads(3)
  VFB_STEAL_FOR(W, j, 0, N) {
    int was;
#pragma omp atomic capture
    was = seen[j]++;
    if (was) {
#pragma omp atomic
      twice++;
    }
  }
  assert_int_equal(twice, 0);
  for (int j = 0; j < N; j++) assert_int_equal(seen[j], 1);
  free(W);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_rows_once),
      cmocka_unit_test(test_rows_once_skewed),
      cmocka_unit_test(test_serial_in_order),
      cmocka_unit_test(test_wide_rows),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
