/**
 * # A synthetic bed with known bubbles
 *
 * An emulsion of solids fraction eps_s_bed up to the bed surface (flat at
 * bed_height, or a sinusoid of amplitude surface_amplitude across the
 * width), empty above (the freeboard), with voids of solids fraction
 * eps_s_void. One row of voids leaves z_release every vibration period
 * T = 1/f and rises at u_rise; voids vanish when their centre passes
 * z_vanish. The patterns:
 * - lattice: a row holds n = round(L / lambda_H) discs of diameter D at
 *   x = (k + 1/4 + (m mod 2)/2) lambda_H for row m, so successive rows
 *   alternate (a triangular lattice) and the pattern repeats every 2T;
 * - columns: every row at x = (k + 1/4) lambda_H (aligned columns, repeat T);
 * - layers: rows of layer_per_row elliptic lenses, layer_width wide and
 *   layer_width / layer_aspect tall, alternating by half their spacing
 *   (flat voids in horizontal layers, repeat 2T);
 * - random: the lattice's discs (as many as it holds at the start of the
 *   period) placed at random, without overlap, at the start of every period.
 * Row spacing: lambda_V = u_rise / f. A point is void (weight 1) inside the
 * ellipse and emulsion outside; with an edge width the weight falls along
 * a cosine ramp centred on the ellipse over that width (measured along the
 * ray from the centre). A cell holds the mean of subsamples^2 point values
 * (area averaging, as a coarse grid sees a fine field); with one subsample
 * it is the value at its centre (x periodic everywhere).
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
  s->pattern = VFB_PATTERN_LATTICE;
  s->seed = 1;
  s->layer_width = 20e-3;
  s->layer_aspect = 4;
  s->layer_per_row = 3;
  s->eps_s_void = 0;
  s->edge = 0;
  s->subsamples = 1;
  s->surface_amplitude = 0;
}

void vfb_synthetic_grid(vfb_synthetic_bed *s, double dx, vfb_pattern pattern) {
  vfb_synthetic_default(s);
  s->dx = dx;
  s->nx = (int)lround(0.1 / dx);
  s->nz = (int)lround(0.12 / dx);
  s->eps_s_bed = 0.58;
  s->diameter = 6e-3;
  s->lambda_h = 0.1 / 6;
  s->pattern = pattern;
  s->eps_s_void = 0.05;
  s->edge = 1e-3;
  s->subsamples = (int)ceil(dx / 0.125e-3 - 1e-9);
  if (s->subsamples < 1) s->subsamples = 1;
}

const char *vfb_pattern_name(vfb_pattern p) {
  switch (p) {
  case VFB_PATTERN_LATTICE: return "lattice";
  case VFB_PATTERN_COLUMNS: return "columns";
  case VFB_PATTERN_LAYERS: return "layers";
  case VFB_PATTERN_RANDOM: return "random";
  }
  return "?";
}

typedef struct {
  double x, z, a, b; /* centre, horizontal and vertical semi-axes [m] */
} centre;

/* Void centres at time t; returns their number (at most cap). */
static int synthetic_centres(const vfb_synthetic_bed *s, double t, centre *c, int cap) {
  const double L = s->nx * s->dx, T = 1.0 / s->frequency;
  const bool layers = s->pattern == VFB_PATTERN_LAYERS;
  const int per_row = layers ? s->layer_per_row : (int)lround(L / s->lambda_h);
  const double spacing = layers ? L / s->layer_per_row : s->lambda_h;
  const double a = layers ? 0.5 * s->layer_width : 0.5 * s->diameter;
  const double b = layers ? 0.5 * s->layer_width / s->layer_aspect : 0.5 * s->diameter;
  const double rise_time = (s->z_vanish - s->z_release) / s->u_rise;
  int n = 0;
  if (s->pattern != VFB_PATTERN_RANDOM) {
    long m_hi = (long)floor(t * s->frequency + 1e-9);
    long m_lo = (long)ceil((t - rise_time) * s->frequency - 1e-9);
    for (long m = m_lo; m <= m_hi; m++) {
      double z = s->z_release + s->u_rise * (t - m * T);
      if (z < s->z_release - 1e-12 || z >= s->z_vanish) continue;
      int parity = s->pattern == VFB_PATTERN_COLUMNS ? 0 : (int)(((m % 2) + 2) % 2);
      for (int k = 0; k < per_row && n < cap; k++)
        c[n++] = (centre){(k + 0.25 + 0.5 * parity) * spacing, z, a, b};
    }
    return n;
  }
  /* Random: the count the lattice has at the start of period p, placed at
   * random (seeded by the period) and risen for t - p T. */
  long p = (long)floor(t * s->frequency + 1e-9);
  int count = synthetic_centres(&(vfb_synthetic_bed){.nx = s->nx,
                                                     .dx = s->dx,
                                                     .diameter = s->diameter,
                                                     .lambda_h = s->lambda_h,
                                                     .u_rise = s->u_rise,
                                                     .frequency = s->frequency,
                                                     .z_release = s->z_release,
                                                     .z_vanish = s->z_vanish,
                                                     .pattern = VFB_PATTERN_LATTICE},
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
        c[n++] = (centre){x, z, a, b};
        break;
      }
    }
  }
  gsl_rng_free(rng);
  for (int k = 0; k < n; k++) c[k].z += s->u_rise * (t - p * T);
  return n;
}

/* Void weight of a point (dx, dz) from the centre of void c: 1 inside, 0
 * outside, a cosine ramp over the edge width. */
static double void_weight(const centre *c, double dx, double dz, double edge) {
  double q = (dx / c->a) * (dx / c->a) + (dz / c->b) * (dz / c->b);
  if (!(edge > 0)) return q < 1 ? 1.0 : 0.0;
  double rho = sqrt(q);
  if (rho == 0) return 1.0;
  double d = hypot(dx, dz) * (1 - 1 / rho); /* distance past the edge along the ray */
  if (d <= -0.5 * edge) return 1.0;
  if (d >= 0.5 * edge) return 0.0;
  return 0.5 * (1 - sin(M_PI * d / edge));
}

void vfb_synthetic_eps_s(const vfb_synthetic_bed *s, double t, double *eps_s) {
  enum { CAP = 4096 };
  static _Thread_local centre c[CAP];
  int n = synthetic_centres(s, t, c, CAP);
  const int nx = s->nx, nz = s->nz, ns = s->subsamples > 0 ? s->subsamples : 1;
  const double L = nx * s->dx, h = s->dx / ns, inv = 1.0 / ((double)ns * ns);
  const double two_pi_over_L = 2 * M_PI / L;
  /* The emulsion below the surface, area averaged. */
  for (int i = 0; i < nx; i++)
    for (int j = 0; j < nz; j++) {
      double sum = 0;
      for (int p = 0; p < ns; p++) {
        double x = i * s->dx + (p + 0.5) * h;
        double top = s->bed_height + s->surface_amplitude * sin(two_pi_over_L * x);
        for (int q = 0; q < ns; q++) {
          double z = j * s->dx + (q + 0.5) * h;
          if (z < top) sum += 1;
        }
      }
      eps_s[i + (size_t)nx * j] = s->eps_s_bed * sum * inv;
    }
  /* Each void takes its share off the cells of its bounding box (the voids
   * do not overlap). */
  for (int k = 0; k < n; k++) {
    double ext_x = c[k].a + s->edge, ext_z = c[k].b + s->edge;
    int i_lo = (int)floor((c[k].x - ext_x) / s->dx), i_hi = (int)floor((c[k].x + ext_x) / s->dx);
    int j_lo = (int)floor((c[k].z - ext_z) / s->dx), j_hi = (int)floor((c[k].z + ext_z) / s->dx);
    if (i_hi - i_lo >= nx) i_hi = i_lo + nx - 1;
    if (j_lo < 0) j_lo = 0;
    if (j_hi > nz - 1) j_hi = nz - 1;
    for (int ii = i_lo; ii <= i_hi; ii++) {
      int i = ((ii % nx) + nx) % nx;
      for (int j = j_lo; j <= j_hi; j++) {
        double sum = 0;
        for (int p = 0; p < ns; p++) {
          double x = ii * s->dx + (p + 0.5) * h; /* unwrapped, beside the centre */
          double top = s->bed_height + s->surface_amplitude * sin(two_pi_over_L * x);
          double ddx = x - c[k].x;
          ddx -= L * round(ddx / L);
          for (int q = 0; q < ns; q++) {
            double z = j * s->dx + (q + 0.5) * h;
            if (z < top) sum += void_weight(&c[k], ddx, z - c[k].z, s->edge);
          }
        }
        double *v = &eps_s[i + (size_t)nx * j];
        *v -= (s->eps_s_bed - s->eps_s_void) * sum * inv;
        if (*v < 0) *v = 0;
      }
    }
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
    char title[64];
    snprintf(title, sizeof title, "synthetic %s bed", vfb_pattern_name(s->pattern));
    st = vfb_series_write(&ser, &f, title);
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
          "u_b = %g m/s, lambda_V = %g m, %g m cells\n[vibration]\nfrequency = %g\n"
          "amplitude = 0.0045\n",
          vfb_pattern_name(s->pattern), s->diameter, s->lambda_h, s->u_rise,
          s->u_rise / s->frequency, s->dx, s->frequency);
  fclose(sc);
  snprintf(path, sizeof path, "%s/summary.txt", run_dir);
  static const char *const keys[] = {"status", "stage", "wall_s"};
  static const char *const values[] = {"ok", "synthetic", "0"};
  return vfb_summary_write(path, keys, values, 3);
}
