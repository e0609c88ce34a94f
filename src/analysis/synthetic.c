/**
 * # A synthetic bed with known bubbles
 *
 * An emulsion of solids fraction eps_s_bed up to a flat surface at
 * bed_height, empty above (the freeboard), with circular voids (eps_s = 0) of
 * diameter D. Structured state: one row of bubbles leaves z_release every
 * vibration period T = 1/f and rises at u_rise; a row holds
 * n = round(L / lambda_H) bubbles at x = (k + 1/4 + (m mod 2)/2) lambda_H for
 * row m, so successive rows alternate (a triangular lattice) and the pattern
 * repeats every 2T. Row spacing: lambda_V = u_rise / f. Bubbles vanish when
 * their centre passes z_vanish. Random state: the same bubbles (as many as
 * the lattice holds at the start of the period) are placed at random, without
 * overlap, at the start of every period, and rise at u_rise for that period.
 * A cell is void when its centre lies inside a circle (x periodic).
 */
#include "analysis/bubbles.h"

#include "core/output.h"
#include "core/run.h"
#include "core/status.h"

#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void vfb_synthetic_default(vfb_synthetic_bed *s) {
  memset(s, 0, sizeof *s);
  s->nx = 200;
  s->nz = 240;
  s->dx = 0.5e-3;
  s->bed_height = 0.1;
  s->eps_s_bed = 0.55;
  s->diameter = 8e-3;
  s->lambda_h = 20e-3;
  s->u_rise = 0.1;
  s->frequency = 5;
  s->z_release = 10e-3;
  s->z_vanish = 80e-3;
  s->fps = 50;
  s->random = false;
  s->seed = 1;
}

typedef struct {
  double x, z;
} centre;

/* Bubble centres at time t; returns their number (at most cap). */
static int synthetic_centres(const vfb_synthetic_bed *s, double t, centre *c, int cap) {
  const double L = s->nx * s->dx, T = 1.0 / s->frequency;
  const int per_row = (int)lround(L / s->lambda_h);
  const double rise_time = (s->z_vanish - s->z_release) / s->u_rise;
  int n = 0;
  if (!s->random) {
    long m_hi = (long)floor(t * s->frequency + 1e-9);
    long m_lo = (long)ceil((t - rise_time) * s->frequency - 1e-9);
    for (long m = m_lo; m <= m_hi; m++) {
      double z = s->z_release + s->u_rise * (t - m * T);
      if (z < s->z_release - 1e-12 || z >= s->z_vanish) continue;
      int parity = (int)(((m % 2) + 2) % 2);
      for (int k = 0; k < per_row && n < cap; k++)
        c[n++] = (centre){(k + 0.25 + 0.5 * parity) * s->lambda_h, z};
    }
    return n;
  }
  /* Random: the count the lattice has at the start of period p, placed at
   * random (seeded by the period) and risen for t - p T. */
  long p = (long)floor(t * s->frequency + 1e-9);
  int count = synthetic_centres(&(vfb_synthetic_bed){.nx = s->nx,
                                                     .dx = s->dx,
                                                     .lambda_h = s->lambda_h,
                                                     .u_rise = s->u_rise,
                                                     .frequency = s->frequency,
                                                     .z_release = s->z_release,
                                                     .z_vanish = s->z_vanish},
                                p * T, c, cap);
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  if (!rng) return 0;
  gsl_rng_set(rng, s->seed * 1000003ul + (unsigned long)(p + 1000000));
  double z_top = s->z_vanish - s->u_rise * T;
  for (int k = 0; k < count; k++) {
    for (int tries = 0; tries < 1000; tries++) {
      double x = gsl_rng_uniform(rng) * L;
      double z = s->z_release + gsl_rng_uniform(rng) * (z_top - s->z_release);
      bool clear = true;
      for (int q = 0; q < n && clear; q++) {
        double dx = x - c[q].x;
        dx -= L * round(dx / L);
        if (hypot(dx, z - c[q].z) < 1.5 * s->diameter) clear = false;
      }
      if (clear) {
        c[n++] = (centre){x, z};
        break;
      }
    }
  }
  gsl_rng_free(rng);
  for (int k = 0; k < n; k++) c[k].z += s->u_rise * (t - p * T);
  return n;
}

void vfb_synthetic_eps_s(const vfb_synthetic_bed *s, double t, double *eps_s) {
  enum { CAP = 4096 };
  static _Thread_local centre c[CAP];
  int n = synthetic_centres(s, t, c, CAP);
  const double L = s->nx * s->dx, r2 = 0.25 * s->diameter * s->diameter;
  for (int j = 0; j < s->nz; j++)
    for (int i = 0; i < s->nx; i++) {
      double x = (i + 0.5) * s->dx, z = (j + 0.5) * s->dx;
      double v = z < s->bed_height ? s->eps_s_bed : 0.0;
      for (int k = 0; k < n && v > 0; k++) {
        double dx = x - c[k].x;
        dx -= L * round(dx / L);
        if (dx * dx + (z - c[k].z) * (z - c[k].z) < r2) v = 0.0;
      }
      eps_s[i + (size_t)s->nx * j] = v;
    }
}

int vfb_synthetic_run(const vfb_synthetic_bed *s, int frames, const char *run_dir) {
  char path[4200];
  VFB_TRY(vfb_mkdir_p(run_dir));
  snprintf(path, sizeof path, "%s/fields", run_dir);
  vfb_series ser;
  VFB_TRY(vfb_series_open(&ser, path, false));
  vfb_field2d f;
  memset(&f, 0, sizeof f);
  f.nx = s->nx;
  f.nz = s->nz;
  f.dx = f.dz = s->dx;
  f.nfields = 1;
  snprintf(f.names[0], sizeof f.names[0], "eps_s");
  f.data[0] = malloc((size_t)s->nx * s->nz * sizeof(double));
  if (!f.data[0]) {
    vfb_series_close(&ser);
    VFB_ERROR(VFB_ENOMEM, "out of memory");
  }
  int st = VFB_SUCCESS;
  for (int k = 0; k < frames && st == VFB_SUCCESS; k++) {
    f.time = k / s->fps;
    vfb_synthetic_eps_s(s, f.time, f.data[0]);
    st = vfb_series_write(&ser, &f, s->random ? "synthetic random bed" : "synthetic lattice bed");
  }
  vfb_series_close(&ser);
  free(f.data[0]);
  VFB_TRY(st);
  /* The keys vfb analyze reads from a run: vibration frequency, periodic x. */
  snprintf(path, sizeof path, "%s/scene.resolved", run_dir);
  FILE *sc = fopen(path, "w");
  if (!sc) VFB_ERROR(VFB_EIO, "cannot write '%s'", path);
  fprintf(sc,
          "# synthetic %s bed (vfb analyze --make-synthetic): D = %g m, lambda_H = %g m, "
          "u_b = %g m/s, lambda_V = %g m\n[vibration]\nfrequency = %g\namplitude = 0.0045\n",
          s->random ? "random" : "lattice", s->diameter, s->lambda_h, s->u_rise,
          s->u_rise / s->frequency, s->frequency);
  fclose(sc);
  snprintf(path, sizeof path, "%s/summary.txt", run_dir);
  FILE *su = fopen(path, "w");
  if (!su) VFB_ERROR(VFB_EIO, "cannot write '%s'", path);
  fprintf(su, "status = ok\nstage = synthetic\nwall_s = 0\n");
  fclose(su);
  return VFB_SUCCESS;
}
