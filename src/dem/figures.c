/**
 * # `vfb dem-figure`: SI Fig. S3 from a dem run
 *
 *     vfb dem-figure RUN_DIR [--out DIR] [--from T]
 *
 * Eight particle snapshots over two vibration cycles (phases 0, 90, 180,
 * 270 degrees of each cycle, from time T; default: the last two cycles of
 * the run), each particle drawn at its x-z position and coloured by the sum
 * of its contact-force magnitudes over its weight (log scale), as SI
 * Fig. S3; under them the gas pressure drop over the bed weight and the bed
 * height against time (series.dat). Writes figS3.png, figS3.gp and the
 * figS3_*.dat tables into DIR (default RUN_DIR); gnuplot (pngcairo) draws.
 */
#include "core/output.h"
#include "core/run.h"
#include "core/stage.h"
#include "core/status.h"
#include "dem/dem.h"
#include "dem/dem_scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Snapshot of the index nearest to time t (returns its file name in `name`). */
static int nearest_snapshot(const char *run_dir, double t, char *name, size_t n, double *t_found) {
  char path[4200];
  snprintf(path, sizeof path, "%s/particles/index.txt", run_dir);
  int found = vfb_snapshot_nearest(path, t, name, n, t_found);
  if (found == -1)
    VFB_ERROR(VFB_EINVAL,
              "%s: no particle snapshots; allowed: a dem run with "
              "dem.particle_snapshots = true",
              path);
  if (found) VFB_ERROR(VFB_EINVAL, "%s: empty index", path);
  return VFB_SUCCESS;
}

static int read_resolved(const char *run_dir, const char *key, double *v) {
  char path[4200], line[1024], want[128];
  snprintf(path, sizeof path, "%s/scene.resolved", run_dir);
  FILE *f = fopen(path, "r");
  if (!f) return VFB_EINVAL;
  const char *dot = strchr(key, '.');
  char section[64];
  snprintf(section, sizeof section, "[%.*s]", (int)(dot - key), key);
  snprintf(want, sizeof want, "%s", dot + 1);
  int in = 0, found = 0;
  while (fgets(line, sizeof line, f)) {
    if (line[0] == '[') in = !strncmp(line, section, strlen(section));
    char k[128];
    double val;
    if (in && sscanf(line, " %127[^ =] = %lf", k, &val) == 2 && !strcmp(k, want)) {
      *v = val;
      found = 1;
      break;
    }
  }
  fclose(f);
  return found ? VFB_SUCCESS : VFB_EINVAL;
}

static int dem_figure_main(int argc, char **argv) {
  const char *run_dir = NULL, *out = NULL;
  double from = NAN;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--out") && i + 1 < argc)
      out = argv[++i];
    else if (!strcmp(argv[i], "--from") && i + 1 < argc) {
      char *end = NULL;
      const char *text = argv[++i];
      from = strtod(text, &end);
      if (end == text || *end || !isfinite(from) || from < 0) {
        fprintf(stderr, "vfb dem-figure: --from '%s' is not a number; allowed: a time in s >= 0\n",
                text);
        return 2;
      }
    } else if (!strcmp(argv[i], "--help")) {
      printf("usage: vfb dem-figure RUN_DIR [--out DIR] [--from T]\n"
             "  SI Fig. S3 from a dem run: particles coloured by contact force over weight at\n"
             "  eight phases of two vibration cycles from T (default: the last two), and the\n"
             "  gas pressure drop and bed height against time. Writes figS3.png (+ .gp, .dat).\n");
      return 0;
    } else if (!run_dir && argv[i][0] != '-')
      run_dir = argv[i];
    else {
      fprintf(stderr,
              "vfb dem-figure: unknown argument '%s'; allowed: RUN_DIR --out DIR --from T\n",
              argv[i]);
      return 2;
    }
  }
  if (!run_dir) {
    fprintf(stderr, "vfb dem-figure: no RUN_DIR; allowed: vfb dem-figure RUN_DIR [--out DIR]\n");
    return 2;
  }
  if (!out) out = run_dir;
  double f_vib = 5, t_end = 0, lx = 0.01, lz = 0.03, amp = 0;
  read_resolved(run_dir, "vibration.frequency", &f_vib);
  read_resolved(run_dir, "vibration.amplitude", &amp);
  read_resolved(run_dir, "run.t_end", &t_end);
  read_resolved(run_dir, "domain.width", &lx);
  read_resolved(run_dir, "domain.height", &lz);
  if (!(f_vib > 0)) f_vib = 5;
  double period = 1.0 / f_vib;
  if (!isfinite(from)) from = fmax(0, t_end - 2 * period);
  double zmax = 0;
  char names[8][300];
  double times[8];
  /* the eight snapshots found before the output folder is made */
  for (int k = 0; k < 8; k++) {
    char file[256];
    double t_found;
    if (nearest_snapshot(run_dir, from + k * 0.25 * period, file, sizeof file, &t_found)) {
      fprintf(stderr, "vfb dem-figure: %s\n", vfb_last_error());
      return 2;
    }
  }
  if (vfb_mkdir_p(out)) {
    fprintf(stderr, "vfb dem-figure: %s\n", vfb_last_error());
    return 1;
  }
  for (int k = 0; k < 8; k++) {
    char file[256];
    double t_want = from + k * 0.25 * period, t_found = NAN;
    if (nearest_snapshot(run_dir, t_want, file, sizeof file, &t_found)) {
      fprintf(stderr, "vfb dem-figure: %s\n", vfb_last_error());
      return 2;
    }
    char path[4200];
    snprintf(path, sizeof path, "%s/particles/%s", run_dir, file);
    double *p;
    int n;
    double t;
    if (vfb_dem_read_vtk(path, &p, &n, &t)) {
      fprintf(stderr, "vfb dem-figure: %s\n", vfb_last_error());
      return 2;
    }
    snprintf(names[k], sizeof names[k], "figS3_%d.dat", k);
    snprintf(path, sizeof path, "%s/%s", out, names[k]);
    FILE *d = vfb_table_open(path, "particles of one snapshot (mm); fow = contact force / weight",
                             "x_mm z_mm r_mm fow");
    if (!d) {
      free(p);
      return 1;
    }
    for (int i = 0; i < n; i++) {
      fprintf(d, "%.5g %.5g %.4g %.4g\n", 1e3 * p[4 * i], 1e3 * p[4 * i + 1], 1e3 * p[4 * i + 2],
              p[4 * i + 3]);
      zmax = fmax(zmax, p[4 * i + 1]);
    }
    fclose(d);
    free(p);
    times[k] = t_found;
  }
  char gp[4200];
  snprintf(gp, sizeof gp, "%s/figS3.gp", out);
  FILE *g = vfb_gp_open(out, "figS3", 1600, 1100, "font ',11'",
                        "SI Fig. S3 from a vfb dem run (vfb dem-figure)");
  if (!g) {
    fprintf(stderr, "vfb dem-figure: %s\n", vfb_last_error());
    return 1;
  }
  /* series.dat is in the run folder: name it relative to the figure folder
   * when they are the same, else by its path */
  char series[4300];
  if (!strcmp(out, run_dir))
    snprintf(series, sizeof series, "series.dat");
  else
    snprintf(series, sizeof series, "%s/series.dat", run_dir);
  double ztop = fmin(lz, 1.3 * zmax + 1e-3) * 1e3;
  fprintf(g,
          "set multiplot title 'DEM slab, f = %g Hz, A = %g mm: contact force / weight'\n"
          "set logscale cb\nset cbrange [0.1:30]\nset palette defined (0 'navy', 1 'blue', "
          "2 'cyan', 3 'yellow', 4 'red')\nset size ratio -1\nunset key\n",
          f_vib, amp * 1e3);
  for (int k = 0; k < 8; k++) {
    int row = k / 4, col = k % 4;
    fprintf(g, "set origin %g,%g\nset size 0.25,0.31\n", 0.25 * col, 0.655 - 0.31 * row);
    fprintf(g, "set title 't = %.3f s (phase %d deg)'\nset xrange [0:%g]\nset yrange [0:%g]\n",
            times[k], 90 * (k % 4), lx * 1e3, ztop);
    fprintf(g, "set xlabel '%s'\nset ylabel 'z (mm)'\n%s\n", row ? "x (mm)" : "",
            k == 7 ? "set colorbox" : "unset colorbox");
    fprintf(g, "plot '%s' using 1:2:3:4 with circles fill solid noborder lc palette\n", names[k]);
    if (k == 7) fprintf(g, "unset colorbox\n");
  }
  fprintf(g,
          "set size noratio\nset origin 0.03,0.0\nset size 0.94,0.33\nunset logscale cb\n"
          "set title 'gas pressure drop / bed weight and bed height'\nset xrange [*:*]\n"
          "set yrange [*:*]\nset xlabel 't (s)'\nset ylabel 'dp / W_0 (static bed weight)'\nset "
          "y2label 'h_{bed} (mm)'\n"
          "set ytics nomirror\nset y2tics\nset key top right\n"
          "plot '%s' using 1:($8/$9) with lines lw 2 title 'dp_{gas} / W_0', \\\n"
          "     '' using 1:($4*1e3) axes x1y2 with lines lw 2 title 'h_{bed}'\n"
          "unset multiplot\n",
          series);
  fclose(g);
  if (vfb_gnuplot(out, "figS3.gp")) {
    fprintf(stderr, "vfb dem-figure: gnuplot failed on %s\n", gp);
    return 1;
  }
  printf("wrote %s/figS3.png\n", out);
  return 0;
}

const vfb_command vfb_dem_commands[] = {
    {"dem-figure", "SI Fig. S3 (particles by contact force / weight) from a dem run",
     dem_figure_main},
    {"export", "a dem scene as a LIGGGHTS input for MPI runs (vfb export liggghts SCENE --out DIR)",
     vfb_dem_export_main},
    {"import", "a LIGGGHTS run of an exported scene as a dem run folder (vfb import liggghts DIR)",
     vfb_dem_import_main},
    {NULL, NULL, NULL},
};
