/**
 * # Vector powers and arctangents (glibc's libmvec)
 *
 * `vfb_vpow` evaluates pow(x[i], y[i]) for a whole array through libmvec's
 * vector pow (`_ZGVeN8vv_pow` with AVX-512, `_ZGVdN4vv_pow` with AVX2,
 * `_ZGVbN2vv_pow` with SSE2 on x86-64), 2.7-4.5 ns per value here against
 * 10-13 ns for the scalar pow. glibc documents these to within 1 ulp of the
 * exact result (scalar pow: correctly rounded in most cases), so a value can
 * differ from pow's in its last bit. Every element goes through the same
 * vector routine (a short tail is padded to a full vector), so the result
 * of an element depends only on its arguments: not on its position in the
 * array, the array's alignment or the number of threads. Builds for other
 * targets (or with VFB_NO_LIBMVEC) call pow itself.
 *
 * The closures' library functions keep the scalar pow; the row versions
 * that the two-fluid solver calls (vfb_drag_beta_n,
 * vfb_critical_state_strain_n) use these.
 */
#ifndef VFB_CORE_VMATH_H
#define VFB_CORE_VMATH_H

/* y[i] = pow(x[i], e[i]) for 0 <= i < n */
void vfb_vpow(int n, const double *x, const double *e, double *y);
/* y[i] = pow(x[i], e) for 0 <= i < n */
void vfb_vpow1(int n, const double *x, double e, double *y);
/* y[i] = atan(x[i]) for 0 <= i < n (libmvec's vector atan, likewise within
 * 1 ulp of atan, glibc 2.35 and later) */
void vfb_vatan(int n, const double *x, double *y);
/* the name of the routine in use ("libmvec AVX-512 (8 lanes)", ..., "scalar pow") */
const char *vfb_vpow_kind(void);

#endif
