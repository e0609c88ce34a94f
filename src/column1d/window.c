/**
 * # eps_s(z, t) over a window, and its error against a reference
 *
 * For the convergence test and `vfb tradeoff`: a run keeps its profiles over
 * the last cycle; a coarse run is compared with a fine reference averaged onto
 * the coarse cells (the conservative restriction, exact for cell averages):
 * $$E = \frac{1}{N_t}\sum_k \frac{1}{N}\sum_i
 *   \Big|\varepsilon_i(t_k) - \frac{1}{r}\sum_{m=0}^{r-1}\varepsilon^{ref}_{ri+m}(t_k)\Big|,
 *   \quad r = N_{ref}/N .$$
 */
#include "column1d/column1d.h"

#include "core/status.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  const vfb_column *c;
  double t0;
  double *prof;
  int cap, count;
} window_ctx;

static int window_cb(void *user, double t, const double *y, const vfb_column_diag *d) {
  (void)d;
  window_ctx *w = user;
  if (t < w->t0 - 1e-9 || w->count >= w->cap) return 0;
  int n = w->c->n_cells;
  for (int i = 0; i < n; i++) w->prof[(size_t)w->count * (size_t)n + (size_t)i] = y[2 * i];
  w->count++;
  return 0;
}

int vfb_column_window(const vfb_column *c, double t_end, double t0, double dt, double **profiles,
                      int *nsamples, vfb_column_stats *stats) {
  window_ctx w = {c, t0, NULL, (int)ceil((t_end - t0) / dt + 1e-9) + 2, 0};
  w.prof = malloc(sizeof(double) * (size_t)w.cap * (size_t)c->n_cells);
  if (!w.prof) VFB_ERROR(VFB_ENOMEM, "column1d: out of memory for %d profiles", w.cap);
  vfb_column_integration in = {t_end, dt, window_cb, &w, NULL, 0.0};
  int st = vfb_column_integrate(c, &in, NULL, stats);
  if (st) {
    free(w.prof);
    return st;
  }
  *profiles = w.prof;
  *nsamples = w.count;
  return VFB_SUCCESS;
}

double vfb_column_window_error(const double *a, int n, const double *ref, int n_ref, int nsamples) {
  if (n_ref % n != 0 || nsamples < 1) return NAN;
  int r = n_ref / n;
  double sum = 0.0;
  for (int k = 0; k < nsamples; k++)
    for (int i = 0; i < n; i++) {
      double avg = 0.0;
      for (int m = 0; m < r; m++) avg += ref[(size_t)k * (size_t)n_ref + (size_t)(r * i + m)];
      sum += fabs(a[(size_t)k * (size_t)n + (size_t)i] - avg / r);
    }
  return sum / ((double)nsamples * n);
}
