/**
 * # Test helpers on cmocka
 *
 * Each tests/test_<module>.c is a cmocka program; `make test` builds and runs
 * them all (scripts/run-tests) and ends with `N passed, N failed`.
 * Tolerances are relative unless the name says otherwise; a failing check
 * prints the value, the expected value and the tolerance.
 */
#ifndef VFB_TEST_H
#define VFB_TEST_H

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <cmocka.h>

/* |got - want| <= rtol |want| (or <= rtol when want == 0). */
#define assert_rel(got, want, rtol)                                                                \
  do {                                                                                             \
    double g_ = (got), w_ = (want), r_ = (rtol);                                                   \
    double err_ = fabs(g_ - w_) / (w_ != 0 ? fabs(w_) : 1.0);                                      \
    if (!(err_ <= r_))                                                                             \
      fail_msg("%s = %.15g, expected %.15g (rel. err %.3g > %.3g)", #got, g_, w_, err_, r_);       \
  } while (0)

/* |got - want| <= atol. */
#define assert_abs(got, want, atol)                                                                \
  do {                                                                                             \
    double g_ = (got), w_ = (want), a_ = (atol);                                                   \
    if (!(fabs(g_ - w_) <= a_))                                                                    \
      fail_msg("%s = %.15g, expected %.15g (abs. err %.3g > %.3g)", #got, g_, w_, fabs(g_ - w_),   \
               a_);                                                                                \
  } while (0)

/* finite and >= 0 */
#define assert_finite_nonneg(x, what)                                                              \
  do {                                                                                             \
    double x_ = (x);                                                                               \
    if (!isfinite(x_) || x_ < 0) fail_msg("%s = %g is not finite and non-negative", what, x_);     \
  } while (0)

#endif
