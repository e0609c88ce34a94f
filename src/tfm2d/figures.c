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
 */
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
  char idx[4200];
  snprintf(idx, sizeof idx, "%s/fields/index.txt", run);
  FILE *f = fopen(idx, "r");
  if (!f)
    VFB_ERROR(VFB_EINVAL, "%s: no snapshots (fields/index.txt); allowed: a tfm2d run folder", run);
  char line[512], best[256] = "";
  double bt = INFINITY;
  while (fgets(line, sizeof line, f)) {
    if (line[0] == '#') continue;
    char name[256];
    double tt;
    if (sscanf(line, "%255s %lf", name, &tt) == 2 && fabs(tt - t) < fabs(bt - t)) {
      bt = tt;
      snprintf(best, sizeof best, "%s", name);
    }
  }
  fclose(f);
  if (!best[0]) VFB_ERROR(VFB_EINVAL, "%s: empty fields/index.txt", run);
  snprintf(file, n, "%s/fields/%s", run, best);
  *tf = bt;
  return VFB_SUCCESS;
}

static int figure_main(int argc, char **argv) {
  const char *out = "figures", *name = "figS5";
  double t0 = 2.6, period = 0.2;
  const char *runs[MAX_RUNS];
  int nrun = 0;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--out") && i + 1 < argc)
      out = argv[++i];
    else if (!strcmp(argv[i], "--name") && i + 1 < argc)
      name = argv[++i];
    else if (!strcmp(argv[i], "--t0") && i + 1 < argc)
      t0 = atof(argv[++i]);
    else if (!strcmp(argv[i], "--period") && i + 1 < argc)
      period = atof(argv[++i]);
    else if (argv[i][0] != '-' && nrun < MAX_RUNS)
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
typedef struct {
  double dx_mm, wall, h_mean, dp5, frac, count;
} tradeoff_row;

/* bubbles of one snapshot: cells of eps_s < thr below z_top, and the number
 * of 4-connected groups of at least 2 cells (periodic in x) */
static void bubbles(const vfb_field2d *f, int k, double z_top, double thr, double *frac,
                    int *count) {
  int nx = f->nx, nz = f->nz, n = nx * nz, inside = 0, cells = 0, groups = 0;
  int *lab = calloc((size_t)n, sizeof(int)), *stack = malloc(sizeof(int) * (size_t)n);
  if (!lab || !stack) {
    free(lab);
    free(stack);
    *frac = NAN;
    *count = 0;
    return;
  }
  int jt = (int)(z_top / f->dz);
  if (jt > nz) jt = nz;
  for (int p = 0; p < jt * nx; p++) {
    inside++;
    if (f->data[k][p] < thr) cells++;
  }
  for (int p = 0; p < jt * nx; p++) {
    if (lab[p] || f->data[k][p] >= thr) continue;
    int top = 0, size = 0;
    stack[top++] = p;
    lab[p] = 1;
    while (top) {
      int q = stack[--top], i = q % nx, j = q / nx;
      size++;
      int nb[4] = {j * nx + (i + 1) % nx, j * nx + (i + nx - 1) % nx, j > 0 ? q - nx : -1,
                   j + 1 < jt ? q + nx : -1};
      for (int a = 0; a < 4; a++)
        if (nb[a] >= 0 && !lab[nb[a]] && f->data[k][nb[a]] < thr) {
          lab[nb[a]] = 1;
          stack[top++] = nb[a];
        }
    }
    if (size >= 2) groups++;
  }
  *frac = inside ? (double)cells / inside : 0;
  *count = groups;
  free(lab);
  free(stack);
}

static int tradeoff_run(const char *run, double t_from, double t_to, tradeoff_row *r) {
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
  /* bubbles in the snapshots of the window */
  snprintf(path, sizeof path, "%s/fields/index.txt", run);
  f = fopen(path, "r");
  double sf = 0, sc = 0;
  int m = 0;
  while (f && fgets(line, sizeof line, f)) {
    char name[256];
    double t;
    if (line[0] == '#' || sscanf(line, "%255s %lf", name, &t) != 2 || t < t_from || t > t_to)
      continue;
    char fp[4400];
    snprintf(fp, sizeof fp, "%s/fields/%s", run, name);
    vfb_field2d fld;
    if (vfb_vtk_read(fp, &fld)) continue;
    int k = vfb_field_index(&fld, "eps_s");
    if (k >= 0) {
      double fr;
      int c;
      bubbles(&fld, k, r->h_mean, 0.4, &fr, &c);
      r->dx_mm = fld.dx * 1e3;
      sf += fr;
      sc += c;
      m++;
    }
    vfb_vtk_free(&fld);
  }
  if (f) fclose(f);
  r->frac = m ? sf / m : NAN;
  r->count = m ? sc / m : NAN;
  return VFB_SUCCESS;
}

static int tradeoff_main(int argc, char **argv) {
  const char *out = "figures";
  double t_from = 1.0, t_to = INFINITY;
  const char *runs[MAX_RUNS];
  int nrun = 0;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--out") && i + 1 < argc)
      out = argv[++i];
    else if (!strcmp(argv[i], "--from") && i + 1 < argc)
      t_from = atof(argv[++i]);
    else if (!strcmp(argv[i], "--to") && i + 1 < argc)
      t_to = atof(argv[++i]);
    else if (argv[i][0] != '-' && nrun < MAX_RUNS)
      runs[nrun++] = argv[i];
    else {
      fprintf(
          stderr,
          "usage: vfb tfm2d-tradeoff [--out DIR] [--from T] [--to T] RUN_COARSE ... RUN_FINEST\n");
      return 2;
    }
  }
  if (nrun < 2) {
    fprintf(stderr, "usage: vfb tfm2d-tradeoff [--out DIR] [--from T] RUN_COARSE ... RUN_FINEST\n");
    return 2;
  }
  tradeoff_row row[MAX_RUNS];
  for (int r = 0; r < nrun; r++)
    if (tradeoff_run(runs[r], t_from, t_to, &row[r])) {
      vfb_error_print();
      return 2;
    }
  if (vfb_mkdir_p(out)) {
    vfb_error_print();
    return 6;
  }
  char path[4300];
  snprintf(path, sizeof path, "%s/tfm2d-tradeoff.dat", out);
  FILE *f = vfb_table_open(
      path,
      "tfm2d grid trade-off: time averages from t_from; errors relative to the "
      "finest run (last row); dp5 = plate dp amplitude at 5 Hz; bubbles: eps_s < 0.4 "
      "below the mean bed height (fraction of cells, groups of >= 2 cells)",
      "dx_mm wall_s_per_simulated_s bed_height_m dp5_Pa bubble_frac bubble_count err_height "
      "err_dp5 "
      "err_frac err_count");
  if (!f) {
    fprintf(stderr, "vfb tfm2d-tradeoff: cannot write %s\n", path);
    return 6;
  }
  const tradeoff_row *ref = &row[nrun - 1];
  for (int r = 0; r < nrun; r++)
    fprintf(f, "%g %.4g %.6g %.6g %.6g %.4g %.4g %.4g %.4g %.4g\n", row[r].dx_mm, row[r].wall,
            row[r].h_mean, row[r].dp5, row[r].frac, row[r].count,
            fabs(row[r].h_mean - ref->h_mean) / ref->h_mean, fabs(row[r].dp5 - ref->dp5) / ref->dp5,
            ref->frac > 0 ? fabs(row[r].frac - ref->frac) / ref->frac : NAN,
            ref->count > 0 ? fabs(row[r].count - ref->count) / ref->count : NAN);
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
  fprintf(g,
          "set logscale xy\nset xlabel 'wall time per simulated second [s]'\n"
          "set ylabel 'relative error vs finest grid'\n"
          "set key top right\nset grid\n"
          "plot 'tfm2d-tradeoff.dat' every ::0::%d using 2:($7+1e-6):(sprintf('%%g mm',$1)) "
          "with labels offset 0,1 notitle, \\\n"
          "     '' every ::0::%d using 2:($7+1e-6) with linespoints title 'bed height', \\\n"
          "     '' every ::0::%d using 2:($8+1e-6) with linespoints title 'dp at 5 Hz', \\\n"
          "     '' every ::0::%d using 2:($9+1e-6) with linespoints title 'bubble fraction', \\\n"
          "     '' every ::0::%d using 2:($10+1e-6) with linespoints title 'bubble count'\n",
          nrun - 2, nrun - 2, nrun - 2, nrun - 2, nrun - 2);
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
