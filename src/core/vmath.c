/**
 * # Vector powers (see vmath.h)
 */
#include "core/vmath.h"

#include <math.h>
#include <string.h>

#if !defined(VFB_NO_LIBMVEC) && defined(__x86_64__) && defined(__GLIBC__) &&                       \
    (defined(__AVX512F__) || defined(__AVX2__) || defined(__SSE2__))
#include <immintrin.h>
#if defined(__AVX512F__)
#define LANES 8
typedef __m512d vec;
__m512d _ZGVeN8vv_pow(__m512d x, __m512d y);
__m512d _ZGVeN8v_atan(__m512d x);
#define VATAN(x)     _ZGVeN8v_atan(x)
#define VPOW(x, y)   _ZGVeN8vv_pow(x, y)
#define VLOAD(p)     _mm512_loadu_pd(p)
#define VSTORE(p, v) _mm512_storeu_pd(p, v)
#define VSET1(a)     _mm512_set1_pd(a)
#define KIND         "libmvec AVX-512 (8 lanes)"
#elif defined(__AVX2__)
#define LANES        4
typedef __m256d vec;
__m256d _ZGVdN4vv_pow(__m256d x, __m256d y);
__m256d _ZGVdN4v_atan(__m256d x);
#define VATAN(x)     _ZGVdN4v_atan(x)
#define VPOW(x, y)   _ZGVdN4vv_pow(x, y)
#define VLOAD(p)     _mm256_loadu_pd(p)
#define VSTORE(p, v) _mm256_storeu_pd(p, v)
#define VSET1(a)     _mm256_set1_pd(a)
#define KIND         "libmvec AVX2 (4 lanes)"
#else
#define LANES        2
typedef __m128d vec;
__m128d _ZGVbN2vv_pow(__m128d x, __m128d y);
__m128d _ZGVbN2v_atan(__m128d x);
#define VATAN(x)     _ZGVbN2v_atan(x)
#define VPOW(x, y)   _ZGVbN2vv_pow(x, y)
#define VLOAD(p)     _mm_loadu_pd(p)
#define VSTORE(p, v) _mm_storeu_pd(p, v)
#define VSET1(a)     _mm_set1_pd(a)
#define KIND         "libmvec SSE2 (2 lanes)"
#endif

void vfb_vpow(int n, const double *x, const double *e, double *y) {
  int i = 0;
  for (; i + LANES <= n; i += LANES) VSTORE(y + i, VPOW(VLOAD(x + i), VLOAD(e + i)));
  if (i < n) { /* the tail, padded with pow(1, 1) */
    double xt[LANES], et[LANES], yt[LANES];
    for (int l = 0; l < LANES; l++) xt[l] = et[l] = 1.0;
    memcpy(xt, x + i, sizeof(double) * (size_t)(n - i));
    memcpy(et, e + i, sizeof(double) * (size_t)(n - i));
    VSTORE(yt, VPOW(VLOAD(xt), VLOAD(et)));
    memcpy(y + i, yt, sizeof(double) * (size_t)(n - i));
  }
}

void vfb_vpow1(int n, const double *x, double e, double *y) {
  vec ev = VSET1(e);
  int i = 0;
  for (; i + LANES <= n; i += LANES) VSTORE(y + i, VPOW(VLOAD(x + i), ev));
  if (i < n) {
    double xt[LANES], yt[LANES];
    for (int l = 0; l < LANES; l++) xt[l] = 1.0;
    memcpy(xt, x + i, sizeof(double) * (size_t)(n - i));
    VSTORE(yt, VPOW(VLOAD(xt), ev));
    memcpy(y + i, yt, sizeof(double) * (size_t)(n - i));
  }
}

void vfb_vatan(int n, const double *x, double *y) {
  int i = 0;
  for (; i + LANES <= n; i += LANES) VSTORE(y + i, VATAN(VLOAD(x + i)));
  if (i < n) { /* the tail, padded with atan(0) */
    double xt[LANES], yt[LANES];
    for (int l = 0; l < LANES; l++) xt[l] = 0.0;
    memcpy(xt, x + i, sizeof(double) * (size_t)(n - i));
    VSTORE(yt, VATAN(VLOAD(xt)));
    memcpy(y + i, yt, sizeof(double) * (size_t)(n - i));
  }
}

const char *vfb_vpow_kind(void) { return KIND; }

#else /* no libmvec: the scalar pow */

void vfb_vpow(int n, const double *x, const double *e, double *y) {
  for (int i = 0; i < n; i++) y[i] = pow(x[i], e[i]);
}
void vfb_vpow1(int n, const double *x, double e, double *y) {
  for (int i = 0; i < n; i++) y[i] = pow(x[i], e);
}
void vfb_vatan(int n, const double *x, double *y) {
  for (int i = 0; i < n; i++) y[i] = atan(x[i]);
}
const char *vfb_vpow_kind(void) { return "scalar pow"; }

#endif
