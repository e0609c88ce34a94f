/**
 * # Helpers for loops the compiler vectorizes
 *
 * `VFB_SIMD` before a loop over the cells of a row whose iterations are
 * independent (each writes only its own cell or face, reads neighbours it
 * does not write) tells the compiler so: the many field pointers of the
 * physics loops would otherwise need more run-time alias checks than it
 * makes. It asks for nothing else (no reassociation: every value is the one
 * the scalar loop computes). `VFB_ALWAYS_INLINE` on the small helpers such a
 * loop calls, so that no call remains in it.
 */
#ifndef VFB_CORE_VECTORIZE_H
#define VFB_CORE_VECTORIZE_H

#if defined(__GNUC__) || defined(__clang__)
#define VFB_ALWAYS_INLINE __attribute__((always_inline))
#else
#define VFB_ALWAYS_INLINE
#endif

#ifdef _OPENMP
#define VFB_SIMD _Pragma("omp simd")
#else
#define VFB_SIMD
#endif

#endif
