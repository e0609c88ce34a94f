/**
 * # Figures of the column: space-time maps of eps_s, plate pressure, surface
 *
 * Every figure is an editable gnuplot script (pngcairo) beside its data.
 *
 * - `column1d.gp` in a run folder: the map of eps_s(z, t) over the last two
 *   cycles (the whole run when nothing oscillates), and under it the plate
 *   pressure drop over W and the bed surface against t.
 * - `vfb column1d-compare DIR... --out FOLDER --name NAME`: the same for
 *   several runs side by side on one colour scale (the 1D mirror of the SI's
 *   Figs. S5 and S6): it writes NAME-<friction>-map.dat and
 *   NAME-<friction>-series.dat (the window only, every second sample) and
 *   NAME.gp, and renders NAME.png.
 */
#include "column1d/column1d.h"

#include "core/output.h"
#include "core/run.h"
#include "core/stage.h"
#include "core/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CB_MAX 0.65 /* top of the eps_s colour scale */

static void palette(FILE *f) {
  fprintf(f, "set palette defined (0 'white', 0.15 '#fde725', 0.35 '#5ec962', 0.5 '#21918c', "
             "0.58 '#3b528b', 0.65 '#440154')\n");
}

int vfb_column1d_figures(const vfb_column *c, const char *dir, double t_end, double period) {
  double t0 = period > 0 && t_end > 2.0 * period ? t_end - 2.0 * period : 0.0;
  FILE *f = vfb_gp_open(dir, "column1d", 900, 800, "font ',11'",
                        "eps_s(z,t) of the column (%s), plate pressure drop and bed surface\n"
                        "(vfb column1d)",
                        vfb_friction_name(c->fric_model));
  if (!f) return VFB_EIO;
  fprintf(f, "t0 = %.6g; t1 = %.6g; w = %.6g\n", t0, t_end, c->weight);
  palette(f);
  fprintf(f,
          "set multiplot layout 2,1\nset lmargin at screen 0.1\nset rmargin at screen 0.85\n"
          "set xrange [t0:t1]\nset yrange [0:%.6g]\nset cbrange [0:%g]\n"
          "set ylabel 'z [m]'\nset cblabel '{/Symbol e}_s'\nunset xlabel\n"
          "set title 'friction: %s'\n"
          "plot 'column.dat' u 1:2:3 w image notitle\n"
          "unset title\nset xlabel 't [s]'\nset yrange [*:*]\nset ylabel '{/Symbol D}p / W'\n"
          "set y2label 'bed surface [mm]'\nset y2tics\nset ytics nomirror\nset key top left\n"
          "plot 'series.dat' u 1:5 w l lw 2 t '{/Symbol D}p_{plate} / W', "
          "'series.dat' u 1:($7*1e3) axes x1y2 w l lw 2 t 'surface'\n"
          "unset multiplot\n",
          c->length, CB_MAX, vfb_friction_name(c->fric_model));
  fclose(f);
  return vfb_gnuplot(dir, "column1d.gp");
}

/* Copy the window [t0, t1] of a run's column.dat (every `stride`-th sample)
 * and series.dat into the output folder. */
static int copy_window(const char *run, const char *out, const char *stem, double t0, int stride) {
  char in_path[4096], out_path[4096], line[512];
  snprintf(in_path, sizeof in_path, "%s/column.dat", run);
  snprintf(out_path, sizeof out_path, "%s/%s-map.dat", out, stem);
  FILE *in = fopen(in_path, "r"), *o = fopen(out_path, "w");
  if (!in || !o) {
    if (in) fclose(in);
    if (o) fclose(o);
    VFB_ERROR(VFB_EIO, "cannot read %s or write %s", in_path, out_path);
  }
  fprintf(o, "# eps_s(z,t) of %s from t = %g s (every %d-th sample)\n# t z eps_s\n", run, t0,
          stride);
  long block = -1;
  double last_t = -1;
  while (fgets(line, sizeof line, in)) {
    double t, z, e;
    if (line[0] == '#' || sscanf(line, "%lf %lf %lf", &t, &z, &e) != 3) continue;
    if (t < t0 - 1e-9) continue;
    if (t != last_t) {
      block++;
      last_t = t;
      if (block % stride == 0 && block > 0) fputc('\n', o);
    }
    if (block % stride == 0) fprintf(o, "%.5g %.4g %.4g\n", t, z, e);
  }
  fclose(in);
  fclose(o);
  snprintf(in_path, sizeof in_path, "%s/series.dat", run);
  snprintf(out_path, sizeof out_path, "%s/%s-series.dat", out, stem);
  in = fopen(in_path, "r");
  o = fopen(out_path, "w");
  if (!in || !o) {
    if (in) fclose(in);
    if (o) fclose(o);
    VFB_ERROR(VFB_EIO, "cannot read %s or write %s", in_path, out_path);
  }
  fprintf(o, "# from %s, t >= %g s\n# t U dp_over_weight surface\n", in_path, t0);
  while (fgets(line, sizeof line, in)) {
    double v[7];
    if (line[0] == '#' || sscanf(line, "%lf %lf %lf %lf %lf %lf %lf", &v[0], &v[1], &v[2], &v[3],
                                 &v[4], &v[5], &v[6]) != 7)
      continue;
    if (v[0] >= t0 - 1e-9) fprintf(o, "%.6g %.5g %.5g %.5g\n", v[0], v[1], v[4], v[6]);
  }
  fclose(in);
  fclose(o);
  return VFB_SUCCESS;
}

int vfb_column1d_compare(int nrun, char *const *runs, const char *out, const char *name) {
  if (nrun < 1 || nrun > 6) VFB_ERROR(VFB_EINVAL, "column1d-compare: 1 to 6 run folders");
  char stems[6][512], labels[6][64];
  double t0 = 0, t1 = 0, length = 0.16;
  if (strlen(name) > 400) VFB_ERROR(VFB_EINVAL, "column1d-compare: --name is too long");
  /* every run read before the output folder is made */
  for (int k = 0; k < nrun; k++) {
    char sp[4096];
    snprintf(sp, sizeof sp, "%s/summary.txt", runs[k]);
    if (vfb_summary_read(sp, "friction", labels[k], sizeof labels[k]))
      VFB_ERROR(VFB_EINVAL, "%s: no column1d summary (friction)", sp);
    for (int j = 0; j < 2; j++) {
      snprintf(sp, sizeof sp, "%s/%s", runs[k], j ? "series.dat" : "column.dat");
      FILE *f = fopen(sp, "r");
      if (!f) VFB_ERROR(VFB_EINVAL, "cannot read %s; allowed: a column1d run folder", sp);
      fclose(f);
    }
  }
  VFB_TRY(vfb_mkdir_p(out));
  for (int k = 0; k < nrun; k++) {
    char sp[4096], v[128];
    snprintf(sp, sizeof sp, "%s/summary.txt", runs[k]);
    if (vfb_summary_read(sp, "friction", labels[k], sizeof labels[k]))
      VFB_ERROR(VFB_EINVAL, "%s: no column1d summary (friction)", sp);
    double period = 0;
    if (!vfb_summary_read(sp, "period_s", v, sizeof v)) period = atof(v);
    if (!vfb_summary_read(sp, "t_end", v, sizeof v)) t1 = atof(v);
    if (!vfb_summary_read(sp, "column_height", v, sizeof v)) length = atof(v);
    t0 = period > 0 && t1 > 2 * period ? t1 - 2 * period : 0.0;
    if (strlen(name) > 400) VFB_ERROR(VFB_EINVAL, "column1d-compare: --name is too long");
    snprintf(stems[k], sizeof stems[k], "%.400s-%.60s", name, labels[k]);
    VFB_TRY(copy_window(runs[k], out, stems[k], t0, 2));
  }
  FILE *f = vfb_gp_open(out, name, 360 * nrun + 120, 760, "font ',11'",
                        "eps_s(z,t) of the vibrated column, frictional models side by side on one\n"
                        "colour scale; under each, the plate pressure drop over W and the bed\n"
                        "surface (vfb column1d-compare)");
  if (!f) return VFB_EIO;
  palette(f);
  fprintf(f,
          "set multiplot\nset xrange [%.6g:%.6g]\nset cbrange [0:%g]\nunset colorbox\n"
          "set xtics %.3g\n",
          t0, t1, CB_MAX, (t1 - t0) / 4);
  double wpan = 0.86 / nrun;
  for (int k = 0; k < nrun; k++) {
    double l = 0.08 + k * wpan, r = l + wpan - 0.02;
    fprintf(f,
            "set lmargin at screen %.4f\nset rmargin at screen %.4f\n"
            "set tmargin at screen 0.93\nset bmargin at screen 0.42\n"
            "set title '%s'\nset yrange [0:%.6g]\nunset xlabel\nset format x ''\n"
            "set ylabel %s\nset format y %s\n%s"
            "plot '%s-map.dat' u 1:2:3 w image notitle\n"
            "unset title\nunset colorbox\nset tmargin at screen 0.38\nset bmargin at screen 0.08\n"
            "set format x '%%g'\nset xlabel 't [s]'\nset yrange [0:2.2]\nset ylabel %s\n"
            "set y2range [90:130]\n%s\nset ytics nomirror\nset key top left font ',9'\n"
            "set y2label %s\n"
            "plot '%s-series.dat' u 1:3 w l lw 2 t '{/Symbol D}p / W', "
            "'' u 1:($4*1e3) axes x1y2 w l lw 2 t 'surface [mm]'\nunset y2tics\nset ytics mirror\n"
            "unset y2label\n",
            l, r, labels[k], length, k == 0 ? "'z [m]'" : "''", k == 0 ? "'%g'" : "''",
            k == nrun - 1 ? "set colorbox user origin screen 0.95, screen 0.42 size screen "
                            "0.015, screen 0.51\nset cblabel '{/Symbol e}_s'\n"
                          : "",
            stems[k], k == 0 ? "'{/Symbol D}p / W'" : "''",
            k == nrun - 1 ? "set y2tics format '%g'" : "set y2tics format ''",
            k == nrun - 1 ? "'surface [mm]'" : "''", stems[k]);
  }
  fprintf(f, "unset multiplot\n");
  fclose(f);
  char path[4096];
  snprintf(path, sizeof path, "%s.gp", name);
  return vfb_gnuplot(out, path);
}
