/**
 * # The analysis of a sequence of frames
 *
 * We read the frames one by one (only the maps of the last `lag` frames are
 * kept, for the correlation), detect the bubbles, measure D_b, lambda_H and
 * lambda_V, match each frame's bubbles to the next frame's (u_b), and
 * correlate the bubble map of frame k with that of frame k + lag. Then the
 * frames are split into segments and each quantity is averaged per segment
 * (the paper: 9000 frames, 9 segments of 1000); the result is the mean and
 * the standard deviation over the segments. Nothing is written until every
 * frame has been read, so bad input leaves no output behind.
 */
#include "analysis/bubbles.h"

#include "core/output.h"
#include "core/run.h"
#include "core/status.h"

#include <assert.h>
#include <errno.h>
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* ---- Segment statistics ---- */

/* Mean over the finite values of x[a..b), NAN if none. */
static double finite_mean(const double *x, int a, int b) {
  double s = 0;
  int n = 0;
  for (int k = a; k < b; k++)
    if (isfinite(x[k])) {
      s += x[k];
      n++;
    }
  return n ? s / n : NAN;
}

/* Mean and sd (n - 1) of the finite segment averages; sd NAN below two. */
static vfb_seg_stat seg_stat(const double *x, int n, int nseg) {
  vfb_seg_stat r = {NAN, NAN};
  double *avg = malloc((size_t)nseg * sizeof *avg);
  if (!avg) return r;
  int m = 0;
  for (int s = 0; s < nseg; s++) {
    int a = (int)((long)s * n / nseg), b = (int)((long)(s + 1) * n / nseg);
    double v = finite_mean(x, a, b);
    if (isfinite(v)) avg[m++] = v;
  }
  if (m >= 1) r.mean = gsl_stats_mean(avg, 1, (size_t)m);
  if (m >= 2) r.sd = gsl_stats_sd_m(avg, 1, (size_t)m, r.mean);
  free(avg);
  return r;
}

void vfb_bubble_summarize(const vfb_frame_stats *st, int n, int segment, vfb_bubble_summary *sum) {
  memset(sum, 0, sizeof *sum);
  sum->frames = n;
  /* Segments of `segment` frames, as equal as the count allows; a run
   * shorter than one segment is one segment. */
  int nseg = segment > 0 ? (int)lround((double)n / segment) : 1;
  if (nseg < 1) nseg = 1;
  if (nseg > n) nseg = n > 0 ? n : 1;
  sum->segments = n > 0 ? nseg : 0;
  double *x = calloc((size_t)(n > 0 ? n : 1), sizeof *x);
  vfb_seg_stat nan2 = {NAN, NAN};
  if (!x || n == 0) {
    sum->d_b = sum->sd_d_b = sum->rel_sd_d_b = sum->u_b = sum->lambda_h = sum->lambda_v = sum->r =
        sum->r_1t = sum->count = sum->bands = sum->r_c = sum->r_1t_c = sum->lattice_index =
            sum->compact_fraction = sum->surface_sd = nan2;
    free(x);
    return;
  }
#define SEG(field, expr)                                                                           \
  do {                                                                                             \
    for (int k = 0; k < n; k++) x[k] = (expr);                                                     \
    sum->field = seg_stat(x, n, nseg);                                                             \
  } while (0)
  SEG(d_b, st[k].d_b);
  SEG(sd_d_b, st[k].sd_d_b);
  SEG(rel_sd_d_b, st[k].sd_d_b / st[k].d_b);
  SEG(u_b, st[k].u_b);
  SEG(lambda_h, st[k].lambda_h);
  SEG(lambda_v, st[k].lambda_v);
  SEG(r, st[k].r);
  SEG(r_1t, st[k].r_1t);
  SEG(count, (double)st[k].count);
  SEG(bands, (double)st[k].bands);
#undef SEG
  sum->r_c = sum->r_1t_c = sum->lattice_index = sum->compact_fraction = sum->surface_sd = nan2;
  for (int k = 0; k < n; k++) {
    sum->any_bubble += st[k].count > 0;
    sum->any_void += st[k].count > 0 || st[k].bands > 0;
  }
  free(x);
}

void vfb_structure_summarize(const vfb_frame_structure *st, int n, int segment,
                             vfb_bubble_summary *sum) {
  vfb_seg_stat nan2 = {NAN, NAN};
  sum->r_c = sum->r_1t_c = sum->lattice_index = sum->compact_fraction = sum->surface_sd = nan2;
  sum->any_compact = 0;
  if (n <= 0) return;
  int nseg = segment > 0 ? (int)lround((double)n / segment) : 1;
  if (nseg < 1) nseg = 1;
  if (nseg > n) nseg = n;
  double *x = calloc((size_t)n, sizeof *x);
  if (!x) return;
#define SEG(field, expr)                                                                           \
  do {                                                                                             \
    for (int k = 0; k < n; k++) x[k] = (expr);                                                     \
    sum->field = seg_stat(x, n, nseg);                                                             \
  } while (0)
  SEG(r_c, st[k].r_c);
  SEG(r_1t_c, st[k].r_1t_c);
  SEG(lattice_index, st[k].r_c - st[k].r_1t_c);
  SEG(compact_fraction, st[k].compact_fraction);
  SEG(surface_sd, st[k].surface_sd);
#undef SEG
  for (int k = 0; k < n; k++) sum->any_compact += st[k].compact_fraction > 0;
  free(x);
}

const char *vfb_structure_classify(const vfb_bubble_summary *s) {
  if (s->any_void == 0) return "none";
  if (isfinite(s->compact_fraction.mean) && s->compact_fraction.mean < VFB_LAYERS_COMPACT_FRACTION)
    return "layers";
  double r2 = s->r_c.mean, r1 = s->r_1t_c.mean, li = s->lattice_index.mean;
  if (!isfinite(r2) || !isfinite(r1) || !isfinite(li)) return "none";
  if (r2 >= VFB_STRUCTURED_R && li >= VFB_LATTICE_INDEX) return "lattice";
  if (r2 >= VFB_STRUCTURED_R && r1 >= VFB_STRUCTURED_R) return "columns";
  return "irregular";
}

/* ---- Writers ---- */

static void fmt_num(FILE *f, double v) {
  if (isfinite(v))
    fprintf(f, " %.6g", v);
  else
    fprintf(f, " nan");
}

static int write_bubbles_dat(const char *dir, const vfb_frame_stats *st,
                             const vfb_frame_structure *sx, int n, const char *desc,
                             const vfb_bubble_opts *o) {
  char path[4200], comment[1024];
  snprintf(path, sizeof path, "%s/bubbles.dat", dir);
  snprintf(comment, sizeof comment,
           "bubble statistics per frame (vfb analyze), SI units, nan = undefined\n"
           "source: %s\n"
           "threshold %g, %d-connected, min diameter %g m, min area %g cells, periodic x %s,\n"
           "freeboard cut %s, lag %d frames (r), %d frames (r_1t), %s maps;\n"
           "r_c, r_1t_c: maps of compact bubbles (elongation <= %g); compact_fraction: void\n"
           "area in them; surface_sd_m: sd across x of the bed surface height",
           desc, o->threshold, o->connectivity, o->min_diameter, o->min_area,
           o->periodic_x ? "on" : "off", o->find_surface ? "on" : "off", o->lag, o->lag_1t,
           o->grayscale_map ? "grayscale" : "binary", VFB_COMPACT_ELONGATION);
  FILE *f = vfb_table_open(path, comment,
                           "time_s count d_b_m sd_d_b_m u_b_m_s lambda_h_m lambda_v_m r r_1t bands "
                           "r_c r_1t_c compact_fraction surface_sd_m");
  if (!f) return VFB_EIO;
  for (int k = 0; k < n; k++) {
    fprintf(f, "%.9g %d", st[k].time, st[k].count);
    fmt_num(f, st[k].d_b);
    fmt_num(f, st[k].sd_d_b);
    fmt_num(f, st[k].u_b);
    fmt_num(f, st[k].lambda_h);
    fmt_num(f, st[k].lambda_v);
    fmt_num(f, st[k].r);
    fmt_num(f, st[k].r_1t);
    fprintf(f, " %d", st[k].bands);
    fmt_num(f, sx[k].r_c);
    fmt_num(f, sx[k].r_1t_c);
    fmt_num(f, sx[k].compact_fraction);
    fmt_num(f, sx[k].surface_sd);
    fputc('\n', f);
  }
  if (fclose(f) != 0) VFB_ERROR(VFB_EIO, "cannot write '%s'", path);
  return VFB_SUCCESS;
}

typedef struct {
  int track, frame, index;
} track_entry;

static int cmp_track(const void *a, const void *b) {
  const track_entry *x = a, *y = b;
  if (x->track != y->track) return x->track < y->track ? -1 : 1;
  return x->frame < y->frame ? -1 : x->frame > y->frame;
}

static int write_tracks_dat(const char *dir, vfb_bubble_list *lists, const vfb_frame_stats *st,
                            int n) {
  char path[4200];
  snprintf(path, sizeof path, "%s/tracks.dat", dir);
  FILE *f = vfb_table_open(path,
                           "bubble tracks (vfb analyze): one block per track, blank lines "
                           "between tracks;\nu_rise = dz/dt to the next frame (nan at a track's "
                           "end)",
                           "track frame time_s x_m z_m d_eq_m u_rise_m_s");
  if (!f) return VFB_EIO;
  size_t total = 0;
  for (int k = 0; k < n; k++)
    for (int i = 0; i < lists[k].n; i++)
      if (lists[k].b[i].track >= 0) total++;
  track_entry *e = malloc((total ? total : 1) * sizeof *e);
  if (!e) {
    fclose(f);
    VFB_ERROR(VFB_ENOMEM, "out of memory");
  }
  size_t m = 0;
  for (int k = 0; k < n; k++)
    for (int i = 0; i < lists[k].n; i++)
      if (lists[k].b[i].track >= 0) e[m++] = (track_entry){lists[k].b[i].track, k, i};
  qsort(e, m, sizeof *e, cmp_track);
  for (size_t q = 0; q < m; q++) {
    if (q > 0 && e[q].track != e[q - 1].track) fprintf(f, "\n\n");
    const vfb_bubble *b = &lists[e[q].frame].b[e[q].index];
    fprintf(f, "%d %d %.9g %.6g %.6g %.6g", e[q].track, e[q].frame, st[e[q].frame].time, b->x, b->z,
            b->d_eq);
    fmt_num(f, b->u_rise);
    fputc('\n', f);
  }
  free(e);
  if (fclose(f) != 0) VFB_ERROR(VFB_EIO, "cannot write '%s'", path);
  return VFB_SUCCESS;
}

/* Why a quantity could not be measured (NULL: it was). Kinds: 'd' D_b, 's'
 * sigma_Db, 'u' u_b, 'h' lambda_H, 'v' lambda_V, 'r' a correlation of the
 * bubble maps at `lag`, 'c' one of the compact-bubble maps, 'f' the compact
 * fraction, 'g' the surface roughness. */
static const char *why_nan(double v, int kind, const vfb_bubble_summary *s,
                           const vfb_bubble_opts *o, int lag) {
  if (isfinite(v)) return NULL;
  if (s->frames == 0) return "no frame";
  if (kind == 'g')
    return o->find_surface ? "no bed surface (no freeboard) in any frame"
                           : "no surface (--surface off)";
  if ((kind == 'r' || kind == 'c') && lag <= 0)
    return "no vibration frequency known (give --frequency or --lag)";
  if ((kind == 'r' || kind == 'c') && s->frames <= lag) return "fewer frames than the lag";
  if (!s->any_void) return "no bubble or band in any frame";
  if (kind == 'f') return "no void area in any frame";
  if (!s->any_bubble) return "no bubble in any frame";
  switch (kind) {
  case 's': return "at most one bubble per frame";
  case 'u': return "no bubble matched between successive frames";
  case 'h': return "no two bubbles in one row in any frame";
  case 'v': return "no bubble above another in any frame";
  case 'r': return "the same bubble map in every pair of frames";
  case 'c':
    return s->any_compact ? "a constant map of compact bubbles in every pair of frames"
                          : "no compact bubble in any frame";
  default: return "not measurable";
  }
}

/* "12.3 ± 0.4" with a scale; "– (why)" where missing; "–" for the sd of
 * one segment. */
static void md_cell(FILE *f, vfb_seg_stat s, double scale, const char *fmt, const char *why) {
  fputs(" ", f);
  if (!isfinite(s.mean)) {
    fprintf(f, "– (%s) |", why ? why : "not measurable");
    return;
  }
  fprintf(f, fmt, s.mean * scale);
  fputs(" ± ", f);
  if (isfinite(s.sd))
    fprintf(f, fmt, s.sd * scale);
  else
    fputs("–", f);
  fputs(" |", f);
}

static int write_bubbles_md(const char *dir, const vfb_bubble_summary *s, const char *desc,
                            const vfb_bubble_opts *o, double frequency) {
  char path[4200];
  snprintf(path, sizeof path, "%s/bubbles.md", dir);
  FILE *f = fopen(path, "w");
  if (!f) VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(errno));
#define WHY(field, kind, lag) why_nan(s->field.mean, kind, s, o, lag)
  fprintf(f, "# Bubble statistics\n\n");
  fprintf(f, "Source: %s\n\n", desc);
  fprintf(f,
          "In the layout of the paper's Table 1: each value is the mean ± standard deviation "
          "of the segment averages (%d frames in %d segments).\n\n",
          s->frames, s->segments);
  fprintf(f, "| Case | D_b (mm) | u_b (m/s) | λ_H (mm) | λ_V (mm) | Correlation coefficient |\n");
  fprintf(f, "|---|---|---|---|---|---|\n");
  if (isfinite(frequency))
    fprintf(f, "| f = %g Hz |", frequency);
  else
    fprintf(f, "| this run |");
  md_cell(f, s->d_b, 1e3, "%.2f", WHY(d_b, 'd', 0));
  md_cell(f, s->u_b, 1, "%.3f", WHY(u_b, 'u', 0));
  md_cell(f, s->lambda_h, 1e3, "%.2f", WHY(lambda_h, 'h', 0));
  md_cell(f, s->lambda_v, 1e3, "%.2f", WHY(lambda_v, 'v', 0));
  md_cell(f, s->r, 1, "%.3f", WHY(r, 'r', o->lag));
  fprintf(f, "\n\nAlso measured:\n\n");
  fprintf(f, "| quantity | mean ± sd |\n|---|---|\n");
  fprintf(f, "| σ_Db (mm) |");
  md_cell(f, s->sd_d_b, 1e3, "%.2f", WHY(sd_d_b, 's', 0));
  fprintf(f, "\n| σ_Db / D_b |");
  md_cell(f, s->rel_sd_d_b, 1, "%.3f", WHY(rel_sd_d_b, 's', 0));
  fprintf(f, "\n| correlation at one vibration period |");
  md_cell(f, s->r_1t, 1, "%.3f", WHY(r_1t, 'r', o->lag_1t));
  fprintf(f, "\n| bubbles per frame |");
  md_cell(f, s->count, 1, "%.2f", NULL);
  fprintf(f, "\n| bands across the width (slugs, not counted as bubbles) per frame |");
  md_cell(f, s->bands, 1, "%.2f", NULL);
  fprintf(f, "\n\nStructure: **%s**\n\n", vfb_structure_classify(s));
  fprintf(f, "| quantity | mean ± sd |\n|---|---|\n");
  fprintf(f, "| correlation of compact-bubble maps at two periods, r2c |");
  md_cell(f, s->r_c, 1, "%.3f", WHY(r_c, 'c', o->lag));
  fprintf(f, "\n| correlation of compact-bubble maps at one period, r1c |");
  md_cell(f, s->r_1t_c, 1, "%.3f", WHY(r_1t_c, 'c', o->lag_1t));
  fprintf(f, "\n| lattice index r2c − r1c |");
  md_cell(f, s->lattice_index, 1, "%.3f", WHY(lattice_index, 'c', o->lag));
  fprintf(f, "\n| void area in compact bubbles (fraction) |");
  md_cell(f, s->compact_fraction, 1, "%.3f", WHY(compact_fraction, 'f', 0));
  fprintf(f, "\n| surface roughness: sd across x of the bed surface height (mm) |");
  md_cell(f, s->surface_sd, 1e3, "%.2f", WHY(surface_sd, 'g', 0));
#undef WHY
  fprintf(f,
          "\n\nDefinitions: bubble = %d-connected region with gas value > %g, equivalent "
          "diameter at least %.3g mm (void-weighted area)%s, below the bed surface (freeboard "
          "cut %s), periodic x %s; correlation of %s bubble maps at a lag of %d frames (one "
          "vibration period: %d frames); compact = elongation at most %g; structure bounds: "
          "layers below a compact fraction of %g, lattice r2c >= %g and r2c - r1c >= %g, "
          "columns r2c and r1c >= %g. `–` alone: a standard deviation over segments needs "
          "two segments or more.\n",
          o->connectivity, o->threshold, 1e3 * o->min_diameter, o->min_area > 0 ? ", " : "",
          o->find_surface ? "on" : "off", o->periodic_x ? "on" : "off",
          o->grayscale_map ? "grayscale" : "binary", o->lag, o->lag_1t, VFB_COMPACT_ELONGATION,
          VFB_LAYERS_COMPACT_FRACTION, VFB_STRUCTURED_R, VFB_LATTICE_INDEX, VFB_STRUCTURED_R);
  if (fclose(f) != 0) VFB_ERROR(VFB_EIO, "cannot write '%s'", path);
  return VFB_SUCCESS;
}

/* The analysis_note of summary.txt: for each quantity that is nan, why,
 * grouped by reason ("all quantities measured" when none is). */
static void analysis_note(const vfb_bubble_summary *s, const vfb_bubble_opts *o, char *buf,
                          size_t len) {
  struct {
    const char *key;
    const char *why;
  } q[] = {
      {"d_b_mm", why_nan(s->d_b.mean, 'd', s, o, 0)},
      {"sd_d_b_mm", why_nan(s->sd_d_b.mean, 's', s, o, 0)},
      {"u_b_m_s", why_nan(s->u_b.mean, 'u', s, o, 0)},
      {"lambda_h_mm", why_nan(s->lambda_h.mean, 'h', s, o, 0)},
      {"lambda_v_mm", why_nan(s->lambda_v.mean, 'v', s, o, 0)},
      {"correlation", why_nan(s->r.mean, 'r', s, o, o->lag)},
      {"correlation_1t", why_nan(s->r_1t.mean, 'r', s, o, o->lag_1t)},
      {"r2_compact", why_nan(s->r_c.mean, 'c', s, o, o->lag)},
      {"r1_compact", why_nan(s->r_1t_c.mean, 'c', s, o, o->lag_1t)},
      {"lattice_index", why_nan(s->lattice_index.mean, 'c', s, o, o->lag)},
      {"compact_fraction", why_nan(s->compact_fraction.mean, 'f', s, o, 0)},
      {"surface_roughness_mm", why_nan(s->surface_sd.mean, 'g', s, o, 0)},
  };
  const int nq = (int)(sizeof q / sizeof q[0]);
  size_t m = 0;
  buf[0] = 0;
  bool done[sizeof q / sizeof q[0]] = {false};
  for (int a = 0; a < nq; a++) {
    if (!q[a].why || done[a]) continue;
    m += (size_t)snprintf(buf + m, m < len ? len - m : 0, "%s%s", m ? "; " : "", q[a].key);
    for (int b = a + 1; b < nq; b++)
      if (q[b].why && !done[b] && !strcmp(q[a].why, q[b].why)) {
        m += (size_t)snprintf(buf + m, m < len ? len - m : 0, ", %s", q[b].key);
        done[b] = true;
      }
    m += (size_t)snprintf(buf + m, m < len ? len - m : 0, ": %s", q[a].why);
  }
  if (s->segments < 2)
    m += (size_t)snprintf(buf + m, m < len ? len - m : 0,
                          "%s*_sd: one segment (no sd over segments)", m ? "; " : "");
  if (!strcmp(vfb_structure_classify(s), "none") && s->any_void)
    m += (size_t)snprintf(buf + m, m < len ? len - m : 0,
                          "%sstructure: not classified without the compact correlations",
                          m ? "; " : "");
  if (m == 0) snprintf(buf, len, "all quantities measured");
}

/* The figure: the frame as an image, the outline cells of each bubble and
 * its number at the centroid (mm). */
static int write_figure(const char *dir, const vfb_frame *f, const int *label, const int *surface,
                        const vfb_bubble_list *l, bool periodic_x, int frame, bool run_gnuplot) {
  char path[4200];
  snprintf(path, sizeof path, "%s/bubbles_surface.dat", dir);
  FILE *sf = fopen(path, "w");
  if (!sf) VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(errno));
  fprintf(sf, "# bed surface found column by column (above it: freeboard)\n# x_mm z_mm\n");
  for (int i = 0; i < f->nx; i++)
    fprintf(sf, "%.6g %.6g\n%.6g %.6g\n", 1e3 * (f->x0 + i * f->dx),
            1e3 * (f->z0 + surface[i] * f->dz), 1e3 * (f->x0 + (i + 1) * f->dx),
            1e3 * (f->z0 + surface[i] * f->dz));
  fclose(sf);
  snprintf(path, sizeof path, "%s/bubbles_frame.dat", dir);
  FILE *d = fopen(path, "w");
  if (!d) VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(errno));
  fprintf(d, "# frame %d at t = %.6g s: gas value per cell (eps_g or normalized intensity)\n",
          frame, f->time);
  fprintf(d, "# x_mm z_mm gas\n");
  for (int j = 0; j < f->nz; j++) {
    for (int i = 0; i < f->nx; i++)
      fprintf(d, "%.6g %.6g %.4g\n", 1e3 * (f->x0 + (i + 0.5) * f->dx),
              1e3 * (f->z0 + (j + 0.5) * f->dz), f->gas[i + (size_t)f->nx * j]);
    fputc('\n', d);
  }
  fclose(d);
  snprintf(path, sizeof path, "%s/bubbles_outline.dat", dir);
  d = fopen(path, "w");
  if (!d) VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(errno));
  fprintf(d, "# cells on the edge of a counted bubble\n# x_mm z_mm bubble\n");
  const int nx = f->nx, nz = f->nz;
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++) {
      int c = label[i + nx * j];
      if (!c) continue;
      int il = i > 0 ? i - 1 : (periodic_x ? nx - 1 : -1);
      int ir = i < nx - 1 ? i + 1 : (periodic_x ? 0 : -1);
      bool edge = il < 0 || ir < 0 || j == 0 || j == nz - 1 || label[il + nx * j] != c ||
                  label[ir + nx * j] != c || label[i + nx * (j - 1)] != c ||
                  label[i + nx * (j + 1)] != c;
      if (edge)
        fprintf(d, "%.6g %.6g %d\n", 1e3 * (f->x0 + (i + 0.5) * f->dx),
                1e3 * (f->z0 + (j + 0.5) * f->dz), c);
    }
  fclose(d);
  snprintf(path, sizeof path, "%s/bubbles_labels.dat", dir);
  d = fopen(path, "w");
  if (!d) VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(errno));
  fprintf(d, "# bubble centroids\n# x_mm z_mm bubble d_eq_mm\n");
  for (int k = 0; k < l->n; k++)
    fprintf(d, "%.6g %.6g %d %.4g\n", 1e3 * l->b[k].x, 1e3 * l->b[k].z, k + 1, 1e3 * l->b[k].d_eq);
  fclose(d);
  double w_mm = 1e3 * nx * f->dx, h_mm = 1e3 * nz * f->dz;
  int px_w = 900, px_h = (int)fmin(2400, fmax(300, 900 * h_mm / w_mm));
  d = vfb_gp_open(dir, "bubbles_frame", px_w, px_h, "font ',10'",
                  "Frame %d (t = %.4g s) with the %d counted bubbles outlined and numbered "
                  "(vfb analyze).",
                  frame, f->time, l->n);
  if (!d) return VFB_EIO;
  fprintf(d,
          "set title 'frame %d, t = %.4g s: %d bubbles'\n"
          "set xlabel 'x (mm)'\nset ylabel 'z (mm)'\n"
          "set size ratio -1\n"
          "set xrange [%g:%g]\nset yrange [%g:%g]\n"
          "set cbrange [0:1]\nset cblabel 'gas value'\n"
          "set palette gray negative\n"
          "set key outside bottom center horizontal\n"
          "plot 'bubbles_frame.dat' using 1:2:3 with image notitle, \\\n"
          "     'bubbles_surface.dat' using 1:2 with lines lw 2 lc rgb '#2ca02c' "
          "title 'bed surface'%s\n",
          frame, f->time, l->n, 1e3 * f->x0, 1e3 * f->x0 + w_mm, 1e3 * f->z0, 1e3 * f->z0 + h_mm,
          /* gnuplot warns on an empty file: the bubbles only when there are some */
          l->n ? ", \\\n"
                 "     'bubbles_outline.dat' using 1:2 with points pt 5 ps 0.25 lc rgb '#d62728' "
                 "title 'bubble edge', \\\n"
                 "     'bubbles_labels.dat' using 1:2:(sprintf('%d', $3)) with labels "
                 "tc rgb '#ffbf00' font ',9' notitle"
               : "");
  fclose(d);
  if (run_gnuplot) {
    if (!vfb_gnuplot_available()) {
      fprintf(stderr,
              "vfb analyze: gnuplot (pngcairo) not found; wrote %s/bubbles_frame.gp "
              "without its PNG\n",
              dir);
      return VFB_SUCCESS;
    }
    int st = vfb_gnuplot(dir, "bubbles_frame.gp");
    if (st) fprintf(stderr, "vfb analyze: %s\n", vfb_last_error());
  }
  return VFB_SUCCESS;
}

/* ---- The pipeline ---- */

int vfb_analyze(vfb_frame_source *src, const vfb_bubble_opts *o, const vfb_analysis_output *out,
                vfb_bubble_summary *sum) {
  const int n = vfb_source_count(src);
  /* The ring of bubble maps below holds lag_max + 1 >= 1 maps. */
  if (o->lag < 0 || o->lag_1t < 0)
    VFB_ERROR(VFB_EINVAL, "lags of %d and %d frames; allowed: >= 0 (0: none)", o->lag, o->lag_1t);
  int st = VFB_SUCCESS;
  vfb_frame f = {0}, fig = {0};
  vfb_bubble_work w = {0};
  vfb_bubble_list *lists = calloc((size_t)n, sizeof *lists);
  vfb_frame_stats *fs = calloc((size_t)n, sizeof *fs);
  vfb_frame_structure *fx = calloc((size_t)n, sizeof *fx);
  int *fig_label = NULL, *fig_surface = NULL;
  double **ring = NULL, **ring_c = NULL;
  const int lag_max = o->lag > o->lag_1t ? o->lag : o->lag_1t;
  const int nring = lag_max + 1;
  assert(nring >= 1);
  int nx = 0, nz = 0, next_track = 0;
  size_t nmap = 0;
  vfb_region rg = {0, 0, 0, 0};
  int fig_k = out && out->figure_frame >= 0 && out->figure_frame < n ? out->figure_frame : n / 2;
  ring = calloc((size_t)nring, sizeof *ring);
  ring_c = calloc((size_t)nring, sizeof *ring_c);
  if (!lists || !fs || !fx || !ring || !ring_c) {
    st = VFB_ENOMEM;
    vfb_error_set("out of memory for %d frames", n);
    goto cleanup;
  }
  for (int k = 0; k < n; k++) {
    st = vfb_source_read(src, k, &f);
    if (st) goto cleanup;
    if (k == 0) {
      nx = f.nx;
      nz = f.nz;
      st = vfb_bubble_region(&f, o, &rg);
      if (st) goto cleanup;
      nmap = (size_t)(rg.i1 - rg.i0) * (size_t)(rg.j1 - rg.j0);
      for (int q = 0; q < nring; q++)
        if (!(ring[q] = malloc(nmap * sizeof **ring)) ||
            !(ring_c[q] = malloc(nmap * sizeof **ring_c))) {
          st = VFB_ENOMEM;
          vfb_error_set("out of memory for the bubble maps");
          goto cleanup;
        }
    } else if (f.nx != nx || f.nz != nz) {
      st = VFB_EINVAL;
      vfb_error_set("%s: frame of %d x %d cells, but %s has %d x %d; allowed: frames of one size",
                    vfb_source_name(src, k), f.nx, f.nz, vfb_source_name(src, 0), nx, nz);
      goto cleanup;
    }
    if (k > 0 && !(f.time > fs[k - 1].time)) {
      st = VFB_EINVAL;
      vfb_error_set("%s: time %g s does not follow %g s of the previous frame; allowed: "
                    "increasing times",
                    vfb_source_name(src, k), f.time, fs[k - 1].time);
      goto cleanup;
    }
    st = vfb_bubbles_detect(&f, o, &w, &lists[k]);
    if (st) goto cleanup;
    vfb_frame_stats *s = &fs[k];
    s->time = f.time;
    s->count = lists[k].n;
    s->bands = lists[k].bands;
    vfb_bubbles_diameter(&lists[k], &s->d_b, &s->sd_d_b);
    vfb_bubbles_spacing(&lists[k], nx * f.dx, o->periodic_x, &s->lambda_h, &s->lambda_v);
    s->u_b = s->r = s->r_1t = NAN;
    vfb_frame_structure *sx = &fx[k];
    sx->r_c = sx->r_1t_c = NAN;
    sx->surface_sd = lists[k].surface_sd;
    /* The void area in compact bubbles, of all bubbles and bands. */
    double a_all = lists[k].band_area, a_c = 0;
    for (int i = 0; i < lists[k].n; i++) {
      a_all += lists[k].b[i].area;
      if (lists[k].b[i].elongation <= VFB_COMPACT_ELONGATION) a_c += lists[k].b[i].area;
    }
    sx->compact_fraction = a_all > 0 ? a_c / a_all : NAN;
    if (k > 0)
      vfb_bubbles_track(&lists[k - 1], &lists[k], f.time - fs[k - 1].time, nx * f.dx, o->periodic_x,
                        o->max_jump, &next_track);
    /* The bubble map of this frame over the region. */
    double *map = ring[k % nring], *map_c = ring_c[k % nring];
    size_t m = 0;
    for (int j = rg.j0; j < rg.j1; j++)
      for (int i = rg.i0; i < rg.i1; i++) {
        size_t c = (size_t)i + (size_t)nx * j;
        int lb = w.label[c];
        map[m] = o->grayscale_map ? f.gas[c] : (lb > 0 ? 1.0 : 0.0);
        map_c[m++] = lb > 0 && lists[k].b[lb - 1].elongation <= VFB_COMPACT_ELONGATION ? 1.0 : 0.0;
      }
    if (o->lag > 0 && k >= o->lag) {
      fs[k - o->lag].r = vfb_map_correlation(ring[(k - o->lag) % nring], map, nmap);
      fx[k - o->lag].r_c = vfb_map_correlation(ring_c[(k - o->lag) % nring], map_c, nmap);
    }
    if (o->lag_1t > 0 && k >= o->lag_1t) {
      fs[k - o->lag_1t].r_1t = vfb_map_correlation(ring[(k - o->lag_1t) % nring], map, nmap);
      fx[k - o->lag_1t].r_1t_c = vfb_map_correlation(ring_c[(k - o->lag_1t) % nring], map_c, nmap);
    }
    if (k == fig_k && out && out->figure) {
      size_t nc = (size_t)nx * nz;
      fig = f;
      fig.gas = malloc(nc * sizeof *fig.gas);
      fig_label = malloc(nc * sizeof *fig_label);
      fig_surface = malloc((size_t)nx * sizeof *fig_surface);
      if (!fig.gas || !fig_label || !fig_surface) {
        st = VFB_ENOMEM;
        vfb_error_set("out of memory");
        goto cleanup;
      }
      memcpy(fig.gas, f.gas, nc * sizeof *fig.gas);
      memcpy(fig_label, w.label, nc * sizeof *fig_label);
      memcpy(fig_surface, w.surface, (size_t)nx * sizeof *fig_surface);
    }
  }
  /* u_b: number average of the rise speeds of the matched bubbles. */
  for (int k = 0; k < n; k++) {
    double s = 0;
    int c = 0;
    for (int i = 0; i < lists[k].n; i++)
      if (isfinite(lists[k].b[i].u_rise)) {
        s += lists[k].b[i].u_rise;
        c++;
      }
    fs[k].u_b = c ? s / c : NAN;
  }
  vfb_bubble_summary local;
  if (!sum) sum = &local;
  vfb_bubble_summarize(fs, n, o->segment, sum);
  vfb_structure_summarize(fx, n, o->segment, sum);
  if (!out) goto cleanup;

  /* Every frame was read: now write. */
  const char *desc = out->source_desc ? out->source_desc : "";
  st = vfb_mkdir_p(out->out_dir);
  if (!st) st = write_bubbles_dat(out->out_dir, fs, fx, n, desc, o);
  if (!st) st = write_tracks_dat(out->out_dir, lists, fs, n);
  if (!st) st = write_bubbles_md(out->out_dir, sum, desc, o, out->frequency);
  if (!st && out->figure && fig.gas)
    st = write_figure(out->out_dir, &fig, fig_label, fig_surface, &lists[fig_k], o->periodic_x,
                      fig_k, true);
  if (!st && out->summary) {
    const char *keys[] = {"d_b_mm",
                          "d_b_mm_sd",
                          "sd_d_b_mm",
                          "sd_d_b_over_d_b",
                          "u_b_m_s",
                          "u_b_m_s_sd",
                          "lambda_h_mm",
                          "lambda_h_mm_sd",
                          "lambda_v_mm",
                          "lambda_v_mm_sd",
                          "correlation",
                          "correlation_sd",
                          "correlation_1t",
                          "correlation_1t_sd",
                          "bubbles_per_frame",
                          "bands_per_frame",
                          "frames",
                          "segments",
                          "r2_compact",
                          "r2_compact_sd",
                          "r1_compact",
                          "r1_compact_sd",
                          "lattice_index",
                          "lattice_index_sd",
                          "compact_fraction",
                          "surface_roughness_mm",
                          "surface_roughness_mm_sd",
                          "structure",
                          "analysis_note"};
    double vals[] = {1e3 * sum->d_b.mean,
                     1e3 * sum->d_b.sd,
                     1e3 * sum->sd_d_b.mean,
                     sum->rel_sd_d_b.mean,
                     sum->u_b.mean,
                     sum->u_b.sd,
                     1e3 * sum->lambda_h.mean,
                     1e3 * sum->lambda_h.sd,
                     1e3 * sum->lambda_v.mean,
                     1e3 * sum->lambda_v.sd,
                     sum->r.mean,
                     sum->r.sd,
                     sum->r_1t.mean,
                     sum->r_1t.sd,
                     sum->count.mean,
                     sum->bands.mean,
                     sum->frames,
                     sum->segments,
                     sum->r_c.mean,
                     sum->r_c.sd,
                     sum->r_1t_c.mean,
                     sum->r_1t_c.sd,
                     sum->lattice_index.mean,
                     sum->lattice_index.sd,
                     sum->compact_fraction.mean,
                     1e3 * sum->surface_sd.mean,
                     1e3 * sum->surface_sd.sd,
                     NAN,
                     NAN};
    enum { NKEYS = sizeof vals / sizeof vals[0] };
    char note[2048];
    analysis_note(sum, o, note, sizeof note);
    const char *texts[NKEYS] = {NULL};
    texts[NKEYS - 2] = vfb_structure_classify(sum);
    texts[NKEYS - 1] = note;
    st = vfb_summary_update_text(out->summary, keys, vals, texts, NKEYS);
  }

cleanup:
  if (lists)
    for (int k = 0; k < n; k++) vfb_bubble_list_free(&lists[k]);
  free(lists);
  free(fs);
  free(fx);
  if (ring)
    for (int q = 0; q < nring; q++) free(ring[q]);
  free(ring);
  if (ring_c)
    for (int q = 0; q < nring; q++) free(ring_c[q]);
  free(ring_c);
  free(fig_label);
  free(fig_surface);
  vfb_frame_free(&fig);
  vfb_frame_free(&f);
  vfb_bubble_work_free(&w);
  return st;
}
