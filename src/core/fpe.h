/**
 * # Floating-point traps
 *
 * `vfb_fpe_enable()` turns invalid operations, division by zero and overflow
 * into SIGFPE, so that a NaN is caught where it is made. The debug build
 * (`make DEBUG=1`) calls it at start-up; tests of the extremes call it too.
 */
#ifndef VFB_FPE_H
#define VFB_FPE_H

#include <fenv.h>

static inline void vfb_fpe_enable(void) { feenableexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW); }
static inline void vfb_fpe_disable(void) {
  fedisableexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
}

#endif
