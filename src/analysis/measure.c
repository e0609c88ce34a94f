/**
 * # Per-frame measurements: D_b, lambda_H, lambda_V, tracking, correlation
 *
 * Each function works on the bubble list of one frame (or two successive
 * frames) and returns NAN where a quantity is undefined: no bubble, no
 * partner in the row, no bubble above, no match in the next frame, a
 * constant map. A missing statistic is never reported as 0.
 */
#include "analysis/bubbles.h"

#include "core/status.h"

#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdlib.h>

/* D_b = number average of sqrt(4 A / pi); sd over the bubbles (n - 1). */
void vfb_bubbles_diameter(const vfb_bubble_list *l, double *d_mean, double *d_sd) {
  *d_mean = NAN;
  *d_sd = NAN;
  if (l->n < 1) return;
  double *d = malloc((size_t)l->n * sizeof *d);
  if (!d) return;
  for (int k = 0; k < l->n; k++) d[k] = l->b[k].d_eq;
  *d_mean = gsl_stats_mean(d, 1, (size_t)l->n);
  if (l->n >= 2) *d_sd = gsl_stats_sd_m(d, 1, (size_t)l->n, *d_mean);
  free(d);
}

/* Horizontal separation x_b - x_a, taken to the nearest periodic image. */
static double dx_periodic(double xa, double xb, double width, bool periodic_x) {
  double d = xb - xa;
  if (periodic_x && width > 0) d -= width * round(d / width);
  return d;
}

/* lambda_H: nearest other centroid with |z_j - z_i| < D_i (same row), its
 * horizontal distance; lambda_V: among the centroids with z_j - z_i > D_i
 * (rows above), the nearest in the plane, its vertical distance. */
void vfb_bubbles_spacing(const vfb_bubble_list *l, double width, bool periodic_x, double *lambda_h,
                         double *lambda_v) {
  double sum_h = 0, sum_v = 0;
  int n_h = 0, n_v = 0;
  for (int i = 0; i < l->n; i++) {
    const vfb_bubble *a = &l->b[i];
    double best_h = INFINITY, best_r2 = INFINITY, best_v = NAN;
    for (int j = 0; j < l->n; j++) {
      if (j == i) continue;
      const vfb_bubble *b = &l->b[j];
      double ddx = dx_periodic(a->x, b->x, width, periodic_x), ddz = b->z - a->z;
      if (fabs(ddz) < a->d_eq) {
        if (fabs(ddx) < best_h) best_h = fabs(ddx);
      } else if (ddz > a->d_eq) {
        double r2 = ddx * ddx + ddz * ddz;
        if (r2 < best_r2) {
          best_r2 = r2;
          best_v = ddz;
        }
      }
    }
    if (isfinite(best_h)) {
      sum_h += best_h;
      n_h++;
    }
    if (isfinite(best_v)) {
      sum_v += best_v;
      n_v++;
    }
  }
  *lambda_h = n_h ? sum_h / n_h : NAN;
  *lambda_v = n_v ? sum_v / n_v : NAN;
}

/* Nearest bubble of `to` from `b` within the allowed jump, -1 if none. */
static int nearest(const vfb_bubble *b, const vfb_bubble_list *to, double width, bool periodic_x,
                   double max_jump) {
  double best = INFINITY;
  int k_best = -1;
  double jump = max_jump > 0 ? max_jump : b->d_eq;
  for (int k = 0; k < to->n; k++) {
    double ddx = dx_periodic(b->x, to->b[k].x, width, periodic_x), ddz = to->b[k].z - b->z;
    double r = hypot(ddx, ddz);
    if (r <= jump && r < best) {
      best = r;
      k_best = k;
    }
  }
  return k_best;
}

/* Mutual nearest neighbours, one-to-one: a bubble of `prev` whose nearest in
 * `next` is also claimed by another bubble of `prev` (a coalescence), or a
 * bubble of `next` claimed from two of `prev`'s side (a split), is not
 * matched: its track ends and a new one starts. */
int vfb_bubbles_track(vfb_bubble_list *prev, vfb_bubble_list *next, double dt, double width,
                      bool periodic_x, double max_jump, int *next_track) {
  int *fwd = malloc(((size_t)prev->n + 1) * sizeof *fwd);
  int *bwd = malloc(((size_t)next->n + 1) * sizeof *bwd);
  int *claims_next = calloc((size_t)next->n + 1, sizeof *claims_next);
  int *claims_prev = calloc((size_t)prev->n + 1, sizeof *claims_prev);
  int matched = 0;
  if (!fwd || !bwd || !claims_next || !claims_prev) goto cleanup;
  for (int i = 0; i < prev->n; i++) {
    fwd[i] = nearest(&prev->b[i], next, width, periodic_x, max_jump);
    if (fwd[i] >= 0) claims_next[fwd[i]]++;
  }
  for (int k = 0; k < next->n; k++) {
    bwd[k] = nearest(&next->b[k], prev, width, periodic_x, max_jump);
    if (bwd[k] >= 0) claims_prev[bwd[k]]++;
  }
  for (int k = 0; k < next->n; k++) next->b[k].track = -1;
  for (int i = 0; i < prev->n; i++) {
    int k = fwd[i];
    prev->b[i].u_rise = NAN;
    if (k < 0 || bwd[k] != i || claims_next[k] != 1 || claims_prev[i] != 1) continue;
    if (!(dt > 0)) continue;
    prev->b[i].u_rise = (next->b[k].z - prev->b[i].z) / dt;
    if (prev->b[i].track < 0) prev->b[i].track = (*next_track)++;
    next->b[k].track = prev->b[i].track;
    matched++;
  }
cleanup:
  free(fwd);
  free(bwd);
  free(claims_next);
  free(claims_prev);
  return matched;
}

double vfb_map_correlation(const double *a, const double *b, size_t n) {
  if (n < 2) return NAN;
  double sa = gsl_stats_sd(a, 1, n), sb = gsl_stats_sd(b, 1, n);
  if (!(sa > 0) || !(sb > 0)) return NAN;
  return gsl_stats_correlation(a, 1, b, 1, n);
}
