/**
 * # Maximum and minimum of two numbers, inlined
 *
 * libm's fmax and fmin are calls (their NaN rule, "return the other
 * argument", has no single x86-64 instruction without AVX-512), and the
 * two-fluid solver calls them in every cell of every loop: 2 % of a 4 mm run
 * (perf, src/tfm2d/README.md). These agree with fmax/fmin for numbers and
 * when the first argument is NaN (the other is returned, as fmax does); a
 * NaN second argument is returned, i.e. passed on to the checks that stop a
 * run on a NaN, rather than dropped.
 */
#ifndef VFB_CORE_MINMAX_H
#define VFB_CORE_MINMAX_H

static inline double vfb_max(double a, double b) { return a > b ? a : b; }
static inline double vfb_min(double a, double b) { return a < b ? a : b; }

#endif
