/**
 * # `vfb tfm2d-figure`: Figs. S5 / S6 from tfm2d runs
 *
 *     vfb tfm2d-figure --out DIR --name figS5 --t0 T0 --period P RUN1 RUN2 ...
 *
 * One row per run (labelled by its friction model), eight columns: the
 * snapshots nearest to T0 + k P / 4, k = 0..7 (two cycles of period P), as
 * eps_s maps on one colour scale (0 .. 0.65). Writes NAME-rR-cC.dat (x z eps
 * blocks for gnuplot `with image`), NAME.gp (editable, pngcairo) and runs it;
 * also NAME-series.gp/.png: the plate dp and bed height of each run.
 *
 *     vfb tfm2d-tradeoff [--from T] [--to T] [--threshold EPS_G] [--min-d M] RUN ... FINEST
 *
 * The grid trade-off: per run the wall time per simulated second, the mean
 * bed height, the plate dp amplitude at 5 Hz and the bubbles of its
 * snapshots (the analysis stage's detector with one physical smallest
 * bubble on every grid), each with its error against the last run.
 */
#include "analysis/bubbles.h"
#include "core/output.h"
#include "core/run.h"
#include "core/stage.h"
#include "core/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_RUNS 6
#define NCOL     8

/* the snapshot file of a run nearest to time t */
static int nearest_snapshot(const char *run, double t, char *file, size_t n, double *tf) {
  char idx[4200], name[256];
  snprintf(idx, sizeof idx, "%s/fields/index.txt", run);
  int found = vfb_snapshot_nearest(idx, t, name, sizeof name, tf);
  if (found == -1)
    VFB_ERROR(VFB_EINVAL, "%s: no snapshots (fields/index.txt); allowed: a tfm2d run folder", run);
  if (found) VFB_ERROR(VFB_EINVAL, "%s: empty fields/index.txt", run);
  snprintf(file, n, "%s/fields/%s", run, name);
  return VFB_SUCCESS;
}

/* --t0 and --period: finite numbers, t0 >= 0, period > 0 (0 and a message if not) */
static int figure_number(const char *opt, const char *text, bool positive, double *v) {
  char *end = NULL;
  double x = strtod(text, &end);
  if (end == text || *end || !isfinite(x) || x < 0 || (positive && !(x > 0))) {
    fprintf(stderr, "vfb tfm2d-figure: %s '%s' is not a number; allowed: a time in s %s\n", opt,
            text, positive ? "> 0" : ">= 0");
    return 0;
  }
  *v = x;
  return 1;
}

static int figure_main(int argc, char **argv) {
  const char *out = "figures", *name = "figS5";
  double t0 = 2.6, period = 0.2;
  const char *runs[MAX_RUNS];
  int nrun = 0;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--out") && i + 1 < argc && argv[i + 1][0])
      out = argv[++i];
    else if (!strcmp(argv[i], "--name") && i + 1 < argc)
      name = argv[++i];
    else if (!strcmp(argv[i], "--t0") && i + 1 < argc) {
      if (!figure_number("--t0", argv[++i], false, &t0)) return 2;
    } else if (!strcmp(argv[i], "--period") && i + 1 < argc) {
      if (!figure_number("--period", argv[++i], true, &period)) return 2;
    } else if (argv[i][0] != '-' && nrun < MAX_RUNS)
      runs[nrun++] = argv[i];
    else {
      fprintf(stderr,
              "vfb tfm2d-figure: unknown argument '%s'; allowed: --out DIR --name NAME --t0 T "
              "--period P RUN...\n",
              argv[i]);
      return 2;
    }
  }
  if (nrun == 0) {
    fprintf(stderr, "usage: vfb tfm2d-figure --out DIR --name NAME --t0 T --period P RUN...\n");
    return 2;
  }
  /* every run's snapshots found before the output folder is made */
  for (int r = 0; r < nrun; r++)
    for (int c = 0; c < NCOL; c++) {
      char file[4300];
      double tf;
      if (nearest_snapshot(runs[r], t0 + c * period / 4.0, file, sizeof file, &tf)) {
        vfb_error_print();
        return 2;
      }
    }
  if (vfb_mkdir_p(out)) {
    vfb_error_print();
    return 6;
  }
  char label[MAX_RUNS][64];
  double W = 0, H = 0;
  for (int r = 0; r < nrun; r++) {
    char sp[4200];
    snprintf(sp, sizeof sp, "%s/summary.txt", runs[r]);
    if (vfb_summary_read(sp, "friction", label[r], sizeof label[r]))
      snprintf(label[r], sizeof label[r], "run %d", r + 1);
    for (int c = 0; c < NCOL; c++) {
      char file[4300];
      double tf;
      if (nearest_snapshot(runs[r], t0 + c * period / 4.0, file, sizeof file, &tf)) {
        vfb_error_print();
        return 2;
      }
      vfb_field2d f;
      if (vfb_vtk_read(file, &f)) {
        vfb_error_print();
        return 2;
      }
      int k = vfb_field_index(&f, "eps_s");
      char dp[4300];
      snprintf(dp, sizeof dp, "%s/%s-r%d-c%d.dat", out, name, r, c);
      FILE *o = fopen(dp, "w");
      if (!o || k < 0) {
        fprintf(stderr, "vfb tfm2d-figure: cannot write %s\n", dp);
        if (o) fclose(o);
        vfb_vtk_free(&f);
        return 6;
      }
      fprintf(o, "# %s t = %.4f s: x_mm z_mm eps_s\n", file, tf);
      for (int j = 0; j < f.nz; j++) {
        for (int i = 0; i < f.nx; i++)
          fprintf(o, "%.4g %.4g %.5f\n", (i + 0.5) * f.dx * 1e3, (j + 0.5) * f.dz * 1e3,
                  f.data[k][j * f.nx + i]);
        fputc('\n', o);
      }
      fclose(o);
      W = f.nx * f.dx * 1e3;
      H = f.nz * f.dz * 1e3;
      vfb_vtk_free(&f);
    }
  }
  FILE *g =
      vfb_gp_open(out, name, 200 * NCOL, 180 * nrun + 80, "font ',10'",
                  "%s: eps_s maps, rows = frictional models, columns = phases over two cycles\n"
                  "(t0 = %g s, period %g s, step period/4); made by vfb tfm2d-figure",
                  name, t0, period);
  if (!g) {
    fprintf(stderr, "vfb tfm2d-figure: %s\n", vfb_last_error());
    return 6;
  }
  fprintf(g,
          "set multiplot layout %d,%d margins 0.06,0.92,0.04,0.92 spacing 0.005,0.02 title "
          "'%s: solids fraction (TFM, vfb tfm2d)'\n"
          "set cbrange [0:0.65]\n"
          "set palette defined (0 'white', 0.3 '#9ecae1', 0.5 '#3182bd', 0.65 '#08306b')\n"
          "unset xtics\nunset ytics\nunset colorbox\nset size ratio %g\n"
          "set xrange [0:%g]\nset yrange [0:%g]\n",
          nrun, NCOL, name, H / W, W, H);
  for (int r = 0; r < nrun; r++)
    for (int c = 0; c < NCOL; c++) {
      if (r == 0)
        fprintf(g, "set title '%d/4 T'\n", c);
      else
        fprintf(g, "unset title\n");
      if (c == 0)
        fprintf(g, "set ylabel '%s'\n", label[r]);
      else
        fprintf(g, "unset ylabel\n");
      if (r == nrun - 1 && c == NCOL - 1)
        fprintf(g, "set colorbox vertical user origin 0.93,0.1 size 0.015,0.7\n");
      fprintf(g, "plot '%s-r%d-c%d.dat' using 1:2:3 with image notitle\n", name, r, c);
    }
  fprintf(g, "unset multiplot\n");
  fclose(g);
  /* the time series of each run */
  char series[4300];
  snprintf(series, sizeof series, "%s-series", name);
  g = vfb_gp_open(out, series, 1000, 700, "font ',10'",
                  "plate pressure drop and bed height of each run (%s); made by vfb tfm2d-figure",
                  name);
  if (g) {
    fprintf(g, "set multiplot layout 2,1\nset xlabel 't [s]'\nset ylabel 'plate dp / W'\n"
               "set key outside\n");
    /* copies of the runs' tables beside the script (it runs in `out`) */
    for (int r = 0; r < nrun; r++) {
      char src[4200], dst[4300], line[2048];
      snprintf(src, sizeof src, "%s/timeseries.dat", runs[r]);
      snprintf(dst, sizeof dst, "%s/%s-series-r%d.dat", out, name, r);
      FILE *in = fopen(src, "r"), *o = fopen(dst, "w");
      while (in && o && fgets(line, sizeof line, in)) fputs(line, o);
      if (in) fclose(in);
      if (o) fclose(o);
    }
    fprintf(g, "plot ");
    for (int r = 0; r < nrun; r++)
      fprintf(g, "%s'%s-series-r%d.dat' using 1:3 with lines title '%s'", r ? ", " : "", name, r,
              label[r]);
    fprintf(g, "\nset ylabel 'bed height [mm]'\nplot ");
    for (int r = 0; r < nrun; r++)
      fprintf(g, "%s'%s-series-r%d.dat' using 1:($5*1e3) with lines title '%s'", r ? ", " : "",
              name, r, label[r]);
    fprintf(g, "\nunset multiplot\n");
    fclose(g);
  }
  char base[4300];
  snprintf(base, sizeof base, "%s.gp", name);
  if (vfb_gnuplot(out, base)) {
    vfb_error_print();
    return 6;
  }
  snprintf(base, sizeof base, "%s-series.gp", name);
  if (vfb_gnuplot(out, base)) {
    vfb_error_print();
    return 6;
  }
  printf("wrote %s/%s.png and %s/%s-series.png\n", out, name, out, name);
  return 0;
}

/* ---------------------------------------------------------------- trade-off */
/* The bubbles of the trade-off: the analysis stage's detector (src/analysis,
 * the experiments' definitions: 8-connected gas cells below the column-by-
 * column bed surface, periodic in x), with one physical smallest bubble on
 * every grid: an equivalent diameter of at least min_d. A minimum in cells
 * (the analysis default, 3 cells across) would be 3 mm at 1 mm and 12 mm at
 * 4 mm, and counting groups of cells of any size counts the 1-2 mm voids
 * that only the fine grid has (measured: that count moved by 41 % between
 * two 1 mm runs whose bubbles of D >= 6 mm differ by 6 %). */
typedef struct {
  double threshold; /* gas where eps_g > threshold (0.6: eps_s < 0.4) */
  double min_d;     /* smallest bubble: equivalent diameter [m] */
} tradeoff_opts;

typedef struct {
  double dx_mm, wall, h_mean, dp5, frac, count, d_b, lambda_h;
} tradeoff_row;

/* bubble fraction, count, D_b and lambda_H of the snapshots in [t_from,
 * t_to]: the per-frame statistics of the analysis stage, averaged over the
 * frames by its summary (one segment: the mean of the finite values) */
static int tradeoff_bubbles(const char *run, double t_from, double t_to, double z_top,
                            const tradeoff_opts *to, tradeoff_row *r) {
  vfb_frame_source *src = NULL;
  VFB_TRY(vfb_source_open_run(run, &src));
  vfb_source_skip_before(src, t_from - 1e-9);
  int n = vfb_source_count(src), m = 0, st = VFB_SUCCESS;
  vfb_frame_stats *fs = calloc((size_t)n + 1, sizeof *fs);
  double frac = 0;
  vfb_frame fr = {0};
  vfb_bubble_work w = {0};
  vfb_bubble_list l = {0};
  if (!fs) {
    vfb_error_set("out of memory");
    st = VFB_ENOMEM;
  }
  for (int k = 0; k < n && !st; k++) {
    double t = vfb_source_time(src, k);
    if (t > t_to + 1e-9) break;
    if ((st = vfb_source_read(src, k, &fr))) break;
    vfb_bubble_opts o;
    vfb_bubble_opts_default(&o);
    o.threshold = to->threshold;
    o.min_area = M_PI * 0.25 * to->min_d * to->min_d / (fr.dx * fr.dz);
    if ((st = vfb_bubbles_detect(&fr, &o, &w, &l))) break;
    /* the fraction of gas cells below the mean bed height */
    int jt = (int)(z_top / fr.dz), gas = 0;
    if (jt > fr.nz) jt = fr.nz;
    for (int p = 0; p < jt * fr.nx; p++)
      if (fr.gas[p] > to->threshold) gas++;
    frac += jt > 0 ? (double)gas / (jt * fr.nx) : 0.0;
    vfb_frame_stats *f = &fs[m++];
    *f = (vfb_frame_stats){t, l.n, l.bands, NAN, NAN, NAN, NAN, NAN, NAN, NAN};
    vfb_bubbles_diameter(&l, &f->d_b, &f->sd_d_b);
    vfb_bubbles_spacing(&l, fr.nx * fr.dx, o.periodic_x, &f->lambda_h, &f->lambda_v);
    r->dx_mm = fr.dx * 1e3;
  }
  if (!st && m == 0) {
    vfb_error_set("%s: no snapshot between t = %g and %g s; allowed: a run folder with fields/",
                  run, t_from, t_to);
    st = VFB_EINVAL;
  }
  if (!st) {
    vfb_bubble_summary sum;
    vfb_bubble_summarize(fs, m, m, &sum);
    r->frac = frac / m;
    r->count = sum.count.mean;
    r->d_b = sum.d_b.mean;
    r->lambda_h = sum.lambda_h.mean;
  }
  vfb_bubble_list_free(&l);
  vfb_bubble_work_free(&w);
  vfb_frame_free(&fr);
  vfb_source_close(src);
  free(fs);
  return st;
}

static int tradeoff_run(const char *run, double t_from, double t_to, const tradeoff_opts *to,
                        tradeoff_row *r) {
  char path[4200], v[128];
  snprintf(path, sizeof path, "%s/summary.txt", run);
  if (vfb_summary_read(path, "wall_s", v, sizeof v))
    VFB_ERROR(VFB_EINVAL, "%s: no summary.txt", run);
  double wall = atof(v), t_a = 0, t_b = NAN;
  if (!vfb_summary_read(path, "t_start_s", v, sizeof v)) t_a = atof(v);
  if (!vfb_summary_read(path, "t_reached_s", v, sizeof v)) t_b = atof(v);
  /* wall time per simulated second of this process (a resumed run's wall_s
     covers only t_start_s .. t_reached_s) */
  r->wall = t_b > t_a ? wall / (t_b - t_a) : NAN;
  snprintf(path, sizeof path, "%s/timeseries.dat", run);
  FILE *f = fopen(path, "r");
  if (!f) VFB_ERROR(VFB_EINVAL, "%s: no timeseries.dat", run);
  char line[2048];
  double sh = 0, re = 0, im = 0;
  int n = 0;
  while (fgets(line, sizeof line, f)) {
    if (line[0] == '#') continue;
    double t, dp, dpw, st, h;
    if (sscanf(line, "%lf %lf %lf %lf %lf", &t, &dp, &dpw, &st, &h) != 5 || t < t_from || t > t_to)
      continue;
    sh += h;
    re += dp * cos(2 * M_PI * 5.0 * t);
    im += dp * sin(2 * M_PI * 5.0 * t);
    n++;
  }
  fclose(f);
  if (n < 4) VFB_ERROR(VFB_EINVAL, "%s: fewer than 4 rows after t = %g s", run, t_from);
  r->h_mean = sh / n;
  r->dp5 = 2.0 * hypot(re, im) / n;
  return tradeoff_bubbles(run, t_from, t_to, r->h_mean, to, r);
}

static double rel_err(double a, double ref) {
  return ref > 0 && isfinite(a) ? fabs(a - ref) / ref : NAN;
}

static int tradeoff_usage(void) {
  fprintf(stderr, "usage: vfb tfm2d-tradeoff [--out DIR] [--from T] [--to T] [--threshold EPS_G] "
                  "[--min-d M] RUN_COARSE ... RUN_FINEST\n"
                  "  --threshold: gas cells have eps_g above it (0.6, i.e. eps_s < 0.4)\n"
                  "  --min-d: smallest bubble, equivalent diameter in m (0.006), on every grid\n");
  return 2;
}

/* a number option in (lo, hi); 0 and a message when it is not one */
static int number_arg(const char *opt, const char *text, double lo, double hi, double *v) {
  char *end = NULL;
  double x = strtod(text, &end);
  if (end == text || *end || !(x > lo && x < hi)) {
    fprintf(stderr, "vfb tfm2d-tradeoff: %s '%s' is not a number in (%g, %g)\n", opt, text, lo, hi);
    return 0;
  }
  *v = x;
  return 1;
}

static int tradeoff_main(int argc, char **argv) {
  const char *out = "figures";
  double t_from = 1.0, t_to = INFINITY;
  tradeoff_opts to = {0.6, 6e-3};
  const char *runs[MAX_RUNS];
  int nrun = 0;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--out") && i + 1 < argc)
      out = argv[++i];
    else if (!strcmp(argv[i], "--from") && i + 1 < argc) {
      /* a time >= 0 (the bound is open: -1e-9 lets 0 in) */
      if (!number_arg("--from", argv[++i], -1e-9, 1e9, &t_from)) return 2;
    } else if (!strcmp(argv[i], "--to") && i + 1 < argc) {
      if (!number_arg("--to", argv[++i], 0, 1e9, &t_to)) return 2;
    } else if (!strcmp(argv[i], "--threshold") && i + 1 < argc) {
      if (!number_arg("--threshold", argv[++i], 0, 1, &to.threshold)) return 2;
    } else if (!strcmp(argv[i], "--min-d") && i + 1 < argc) {
      if (!number_arg("--min-d", argv[++i], 0, 1, &to.min_d)) return 2;
    } else if (argv[i][0] != '-' && nrun < MAX_RUNS)
      runs[nrun++] = argv[i];
    else
      return tradeoff_usage();
  }
  if (nrun < 2) return tradeoff_usage();
  tradeoff_row row[MAX_RUNS];
  for (int r = 0; r < nrun; r++)
    if (tradeoff_run(runs[r], t_from, t_to, &to, &row[r])) {
      vfb_error_print();
      return 2;
    }
  if (vfb_mkdir_p(out)) {
    vfb_error_print();
    return 6;
  }
  char path[4300], desc[600], t_end[32] = "the end";
  snprintf(path, sizeof path, "%s/tfm2d-tradeoff.dat", out);
  if (isfinite(t_to)) snprintf(t_end, sizeof t_end, "%g s", t_to);
  snprintf(desc, sizeof desc,
           "tfm2d grid trade-off: time averages from %g s to %s; errors relative to the finest run "
           "(last row); dp5 = plate dp amplitude at 5 Hz; gas: eps_g > %g; bubble_frac: gas "
           "cells below the mean bed height; bubbles (analysis stage, 8-connected, below the "
           "bed surface, equivalent diameter >= %g mm on every grid): count, D_b and lambda_H "
           "per frame, averaged over the frames",
           t_from, t_end, to.threshold, to.min_d * 1e3);
  FILE *f = vfb_table_open(path, desc,
                           "dx_mm wall_s_per_simulated_s bed_height_m dp5_Pa bubble_frac "
                           "bubbles_per_frame d_b_mm lambda_h_mm err_height err_dp5 err_frac "
                           "err_count err_d_b err_lambda_h");
  if (!f) {
    fprintf(stderr, "vfb tfm2d-tradeoff: cannot write %s\n", path);
    return 6;
  }
  const tradeoff_row *ref = &row[nrun - 1];
  for (int r = 0; r < nrun; r++) {
    const tradeoff_row *w = &row[r];
    fprintf(f, "%g %.4g %.6g %.6g %.6g %.4g %.4g %.4g %.4g %.4g %.4g %.4g %.4g %.4g\n", w->dx_mm,
            w->wall, w->h_mean, w->dp5, w->frac, w->count, w->d_b * 1e3, w->lambda_h * 1e3,
            rel_err(w->h_mean, ref->h_mean), rel_err(w->dp5, ref->dp5), rel_err(w->frac, ref->frac),
            rel_err(w->count, ref->count), rel_err(w->d_b, ref->d_b),
            rel_err(w->lambda_h, ref->lambda_h));
  }
  fclose(f);
  printf("%s:\n", path);
  FILE *in = fopen(path, "r");
  char line[1024];
  while (in && fgets(line, sizeof line, in)) fputs(line, stdout);
  if (in) fclose(in);
  FILE *g = vfb_gp_open(out, "tfm2d-tradeoff", 800, 560, "font ',10'",
                        "error against the finest run versus wall time (vfb tfm2d-tradeoff)");
  if (!g) {
    vfb_error_print();
    return 6;
  }
  static const struct {
    int col;
    const char *title;
  } curves[] = {{9, "bed height"},         {10, "dp at 5 Hz"}, {11, "bubble fraction"},
                {12, "bubbles per frame"}, {13, "D_b"},        {14, "lambda_H"}};
  fprintf(g,
          "set logscale xy\nset xlabel 'wall time per simulated second [s]'\n"
          "set ylabel 'relative error vs finest grid'\n"
          "set key top right\nset grid\n"
          "plot 'tfm2d-tradeoff.dat' every ::0::%d using 2:($9+1e-6):(sprintf('%%g mm',$1)) "
          "with labels offset 0,1 notitle",
          nrun - 2);
  for (size_t c = 0; c < sizeof curves / sizeof curves[0]; c++)
    fprintf(g, ", \\\n     '' every ::0::%d using 2:($%d+1e-6) with linespoints title '%s'",
            nrun - 2, curves[c].col, curves[c].title);
  fprintf(g, "\n");
  fclose(g);
  if (vfb_gnuplot(out, "tfm2d-tradeoff.gp")) {
    vfb_error_print();
    return 6;
  }
  return 0;
}

const vfb_command vfb_tfm2d_commands[] = {
    {"tfm2d-figure", "Figs. S5/S6: eps_s maps of tfm2d runs, models x phases (gnuplot)",
     figure_main},
    {"tfm2d-tradeoff", "grid trade-off of tfm2d runs (4/2/1 mm): errors vs wall time (gnuplot)",
     tradeoff_main},
    {NULL, NULL, NULL},
};
