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
#define NCOL 8

/* the snapshot file of a run nearest to time t */
static int nearest_snapshot(const char *run, double t, char *file, size_t n, double *tf) {
  char idx[4200];
  snprintf(idx, sizeof idx, "%s/fields/index.txt", run);
  FILE *f = fopen(idx, "r");
  if (!f) VFB_ERROR(VFB_EINVAL, "%s: no snapshots (fields/index.txt); allowed: a tfm2d run folder", run);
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
    if (!strcmp(argv[i], "--out") && i + 1 < argc) out = argv[++i];
    else if (!strcmp(argv[i], "--name") && i + 1 < argc) name = argv[++i];
    else if (!strcmp(argv[i], "--t0") && i + 1 < argc) t0 = atof(argv[++i]);
    else if (!strcmp(argv[i], "--period") && i + 1 < argc) period = atof(argv[++i]);
    else if (argv[i][0] != '-' && nrun < MAX_RUNS) runs[nrun++] = argv[i];
    else {
      fprintf(stderr, "vfb tfm2d-figure: unknown argument '%s'; allowed: --out DIR --name NAME --t0 T "
                      "--period P RUN...\n", argv[i]);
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
    if (vfb_summary_read(sp, "friction", label[r], sizeof label[r])) snprintf(label[r], sizeof label[r], "run %d", r + 1);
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
          fprintf(o, "%.4g %.4g %.5f\n", (i + 0.5) * f.dx * 1e3, (j + 0.5) * f.dz * 1e3, f.data[k][j * f.nx + i]);
        fputc('\n', o);
      }
      fclose(o);
      W = f.nx * f.dx * 1e3;
      H = f.nz * f.dz * 1e3;
      vfb_vtk_free(&f);
    }
  }
  char gp[4300];
  snprintf(gp, sizeof gp, "%s/%s.gp", out, name);
  FILE *g = fopen(gp, "w");
  if (!g) {
    fprintf(stderr, "vfb tfm2d-figure: cannot write %s\n", gp);
    return 6;
  }
  fprintf(g, "# %s: eps_s maps, rows = frictional models, columns = phases over two cycles\n"
             "# (t0 = %g s, period %g s, step period/4); made by vfb tfm2d-figure; edit and rerun\n"
             "set terminal pngcairo size %d,%d font ',10'\nset output '%s.png'\n"
             "set multiplot layout %d,%d margins 0.06,0.92,0.04,0.92 spacing 0.005,0.02 title "
             "'%s: solids fraction (TFM, vfb tfm2d)'\n"
             "set cbrange [0:0.65]\nset palette defined (0 'white', 0.3 '#9ecae1', 0.5 '#3182bd', 0.65 '#08306b')\n"
             "unset xtics\nunset ytics\nunset colorbox\nset size ratio %g\n"
             "set xrange [0:%g]\nset yrange [0:%g]\n",
          name, t0, period, 200 * NCOL, 180 * nrun + 80, name, nrun, NCOL, name, H / W, W, H);
  for (int r = 0; r < nrun; r++)
    for (int c = 0; c < NCOL; c++) {
      if (r == 0) fprintf(g, "set title '%d/4 T'\n", c);
      else fprintf(g, "unset title\n");
      if (c == 0) fprintf(g, "set ylabel '%s'\n", label[r]);
      else fprintf(g, "unset ylabel\n");
      if (r == nrun - 1 && c == NCOL - 1) fprintf(g, "set colorbox vertical user origin 0.93,0.1 size 0.015,0.7\n");
      fprintf(g, "plot '%s-r%d-c%d.dat' using 1:2:3 with image notitle\n", name, r, c);
    }
  fprintf(g, "unset multiplot\n");
  fclose(g);
  /* the time series of each run */
  snprintf(gp, sizeof gp, "%s/%s-series.gp", out, name);
  g = fopen(gp, "w");
  if (g) {
    fprintf(g, "# plate pressure drop and bed height of each run (%s); made by vfb tfm2d-figure\n"
               "set terminal pngcairo size 1000,700 font ',10'\nset output '%s-series.png'\n"
               "set multiplot layout 2,1\nset xlabel 't [s]'\nset ylabel 'plate dp / W'\nset key outside\n",
            name, name);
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
      fprintf(g, "%s'%s-series-r%d.dat' using 1:3 with lines title '%s'", r ? ", " : "", name, r, label[r]);
    fprintf(g, "\nset ylabel 'bed height [mm]'\nplot ");
    for (int r = 0; r < nrun; r++)
      fprintf(g, "%s'%s-series-r%d.dat' using 1:($5*1e3) with lines title '%s'", r ? ", " : "", name, r, label[r]);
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

const vfb_command vfb_tfm2d_commands[] = {
    {"tfm2d-figure", "Figs. S5/S6: eps_s maps of tfm2d runs, models x phases (gnuplot)", figure_main},
    {NULL, NULL, NULL},
};
