/**
 * # Subcommands of the column1d stage
 *
 * - `vfb column1d-compare DIR... --out FOLDER --name NAME`: runs side by side
 *   (figures.c).
 * - `vfb tradeoff SCENE --grid N1,N2,... --rtol R1,R2,...`: speed against
 *   accuracy (below).
 */
#include "column1d/column1d.h"

#include "core/stage.h"
#include "core/status.h"

#include "core/output.h"
#include "core/run.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char usage_compare[] =
    "usage: vfb column1d-compare RUN_DIR... [--out FOLDER] [--name NAME]\n"
    "  Space-time maps of eps_s of column1d runs side by side on one colour scale (the\n"
    "  last two cycles), with the plate pressure drop and the bed surface under each;\n"
    "  writes FOLDER/NAME.gp, NAME.png and the windowed data (default: figures,\n"
    "  column1d-compare).\n";

static int cmd_compare(int argc, char **argv) {
  const char *out = "figures", *name = "column1d-compare";
  char *runs[6];
  int n = 0;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
      fputs(usage_compare, stdout);
      return 0;
    } else if (!strcmp(argv[i], "--out") && i + 1 < argc) {
      out = argv[++i];
    } else if (!strcmp(argv[i], "--name") && i + 1 < argc) {
      name = argv[++i];
    } else if (argv[i][0] == '-' || n == 6) {
      fprintf(stderr, "vfb: column1d-compare: bad argument '%s'\n%s", argv[i], usage_compare);
      return 2;
    } else {
      runs[n++] = argv[i];
    }
  }
  if (n == 0) {
    fputs(usage_compare, stderr);
    return 2;
  }
  int st = vfb_column1d_compare(n, runs, out, name);
  if (st) {
    fprintf(stderr, "vfb: %s\n", vfb_last_error());
    return st == VFB_EINVAL ? 2 : 1;
  }
  printf("wrote %s/%s.png\n", out, name);
  return 0;
}

/**
 * ## vfb tradeoff
 * Every (N, rtol) of the two lists runs the scene's column to run.t_end and
 * keeps eps_s(z, t) over the last cycle (the last fifth of the run when
 * nothing oscillates), every column1d.sample_interval. The finest run
 * (largest N, smallest rtol) is the reference; each run's error is the
 * space-time L1 norm against it (window.c; N must divide the finest N).
 * atol is min(column1d.atol, rtol/100) so that rtol sets the accuracy.
 * Writes OUT/column1d-tradeoff.dat (N rtol wall_s cvode_steps error) and
 * column1d-tradeoff.gp/png: error against wall time, one line per N.
 */
static const char usage_tradeoff[] =
    "usage: vfb tradeoff SCENE [--grid N1,N2,...] [--rtol R1,R2,...] [--set k=v]... [--out DIR]\n"
    "  Speed against accuracy of a column1d scene: runs every N of --grid (default\n"
    "  25,50,100,200,400) with every rtol of --rtol (default 1e-3,1e-4,1e-5,1e-6,1e-8),\n"
    "  takes the finest run as the reference and writes DIR/column1d-tradeoff.dat\n"
    "  (N, rtol, wall s, CVODE steps, L1 error of eps_s(z,t) over the last cycle) and\n"
    "  column1d-tradeoff.png (error against wall time, one line per N). DIR: figures.\n";

static int parse_list(const char *text, double *v, int max) {
  int n = 0;
  const char *p = text;
  while (*p && n < max) {
    char *end;
    v[n] = strtod(p, &end);
    if (end == p || !(v[n] > 0)) return -1;
    n++;
    if (*end == ',')
      end++;
    else if (*end)
      return -1;
    p = end;
  }
  return *p ? -1 : n;
}

static int cmd_tradeoff(int argc, char **argv) {
  const char *scene_path = NULL, *out = "figures";
  const char *sets[64];
  int nset = 0;
  double grid[16] = {25, 50, 100, 200, 400}, rtol[16] = {1e-3, 1e-4, 1e-5, 1e-6, 1e-8};
  int ng = 5, nr = 5;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
      fputs(usage_tradeoff, stdout);
      return 0;
    } else if (!strcmp(argv[i], "--grid") && i + 1 < argc) {
      if ((ng = parse_list(argv[++i], grid, 16)) < 1) goto bad;
    } else if (!strcmp(argv[i], "--rtol") && i + 1 < argc) {
      if ((nr = parse_list(argv[++i], rtol, 16)) < 1) goto bad;
    } else if (!strcmp(argv[i], "--set") && i + 1 < argc && nset < 64) {
      sets[nset++] = argv[++i];
    } else if (!strcmp(argv[i], "--out") && i + 1 < argc) {
      out = argv[++i];
    } else if (argv[i][0] != '-' && !scene_path) {
      scene_path = argv[i];
    } else {
      goto bad;
    }
    continue;
  bad:
    fprintf(stderr, "vfb: tradeoff: bad argument '%s'\n%s", argv[i], usage_tradeoff);
    return 2;
  }
  if (!scene_path) {
    fputs(usage_tradeoff, stderr);
    return 2;
  }
  vfb_scene *sc = NULL;
  if (vfb_scene_load(scene_path, sets, nset, &sc)) {
    fprintf(stderr, "%s\n", vfb_last_error());
    return 2;
  }
  if (!vfb_scene_is(sc, "run.stage", "column1d")) {
    fprintf(stderr, "vfb: tradeoff: %s is not a column1d scene; allowed: [run] stage = column1d\n",
            scene_path);
    vfb_scene_free(sc);
    return 2;
  }
  double n_fine = 0, r_fine = 1;
  for (int g = 0; g < ng; g++) n_fine = fmax(n_fine, grid[g]);
  for (int r = 0; r < nr; r++) r_fine = fmin(r_fine, rtol[r]);
  for (int g = 0; g < ng; g++)
    if (fmod(n_fine, grid[g]) != 0 || grid[g] != floor(grid[g]) || grid[g] < 4) {
      fprintf(stderr, "vfb: tradeoff: --grid %g: allowed: integers >= 4 dividing %g\n", grid[g],
              n_fine);
      vfb_scene_free(sc);
      return 2;
    }
  vfb_flow flow;
  vfb_column c;
  int st = vfb_column1d_flow_from_scene(sc, &flow);
  if (!st) st = vfb_column_from_scene(sc, &flow, &c);
  if (st) {
    fprintf(stderr, "%s\n", vfb_last_error());
    vfb_scene_free(sc);
    return 2;
  }
  double t_end = vfb_scene_num(sc, "run.t_end"), dt = vfb_scene_num(sc, "column1d.sample_interval");
  double period = c.vib.amplitude > 0                               ? 1.0 / c.vib.frequency
                  : flow.mode == VFB_FLOW_PULSED && flow.f_flow > 0 ? 1.0 / flow.f_flow
                                                                    : 0.2 * t_end;
  double t0 = t_end > period ? t_end - period : 0.0;
  /* the reference */
  fprintf(stderr, "tradeoff: reference N = %g, rtol = %g ...\n", n_fine, r_fine);
  c.n_cells = (int)n_fine;
  c.dz = c.length / c.n_cells;
  c.rtol = r_fine;
  double atol_scene = c.atol;
  c.atol = fmin(atol_scene, 1e-2 * r_fine);
  double *ref = NULL;
  int nref;
  vfb_column_stats s;
  if (vfb_column_window(&c, t_end, t0, dt, &ref, &nref, &s)) {
    fprintf(stderr, "vfb: tradeoff: the reference run failed: %s\n", vfb_last_error());
    vfb_scene_free(sc);
    return 1;
  }
  if (vfb_mkdir_p(out)) {
    fprintf(stderr, "vfb: tradeoff: cannot create %s\n", out);
    free(ref);
    vfb_scene_free(sc);
    return 1;
  }
  char path[4096];
  snprintf(path, sizeof path, "%s/column1d-tradeoff.dat", out);
  char comment[512];
  snprintf(comment, sizeof comment,
           "vfb tradeoff %s: L1 error of eps_s(z,t) over t in [%g, %g] s against N = %g, "
           "rtol = %g\nblocks: one per N (gnuplot index)",
           scene_path, t0, t_end, n_fine, r_fine);
  FILE *f = vfb_table_open(path, comment, "N rtol wall_s cvode_steps error");
  if (!f) {
    fprintf(stderr, "vfb: tradeoff: cannot write %s\n", path);
    free(ref);
    vfb_scene_free(sc);
    return 1;
  }
  int failures = 0;
  for (int g = 0; g < ng; g++) {
    for (int r = 0; r < nr; r++) {
      c.n_cells = (int)grid[g];
      c.dz = c.length / c.n_cells;
      c.rtol = rtol[r];
      c.atol = fmin(atol_scene, 1e-2 * rtol[r]);
      double *p;
      int np;
      double err = NAN;
      if (grid[g] == n_fine && rtol[r] == r_fine) {
        fprintf(f, "%d %g %.4g %ld 0\n", c.n_cells, rtol[r], s.wall_s, s.steps);
        continue;
      }
      vfb_column_stats sr;
      if (vfb_column_window(&c, t_end, t0, dt, &p, &np, &sr)) {
        fprintf(stderr, "tradeoff: N = %d rtol = %g failed: %s\n", c.n_cells, rtol[r],
                vfb_last_error());
        failures++;
        continue;
      }
      if (np == nref) err = vfb_column_window_error(p, c.n_cells, ref, (int)n_fine, np);
      free(p);
      fprintf(f, "%d %g %.4g %ld %.4e\n", c.n_cells, rtol[r], sr.wall_s, sr.steps, err);
      fprintf(stderr, "tradeoff: N = %3d rtol = %-6g wall %7.3f s  steps %7ld  error %.3e\n",
              c.n_cells, rtol[r], sr.wall_s, sr.steps, err);
    }
    fprintf(f, "\n\n");
  }
  fclose(f);
  free(ref);
  f = vfb_gp_open(out, "column1d-tradeoff", 800, 560, "font ',11'",
                  "speed against accuracy of the column (vfb tradeoff %s)", scene_path);
  if (f) {
    fprintf(f, "set logscale xy\nset xlabel 'wall time [s]'\n"
               "set ylabel 'L1 error of {/Symbol e}_s(z,t) over the last cycle'\nset grid\n"
               "set key outside right\nset format y '10^{%%L}'\nplot ");
    for (int g = 0; g < ng; g++)
      fprintf(f,
              "%s'column1d-tradeoff.dat' index %d u 3:($5 > 0 ? $5 : 1/0) w lp pt 7 lw 2 "
              "t 'N = %g'",
              g ? ", \\\n     " : "", g, grid[g]);
    fprintf(f, "\n");
    fclose(f);
    if (vfb_gnuplot_available() && vfb_gnuplot(out, "column1d-tradeoff.gp"))
      fprintf(stderr, "tradeoff: gnuplot failed (the table is written)\n");
  }
  vfb_scene_free(sc);
  printf("wrote %s/column1d-tradeoff.dat%s\n", out, failures ? " (some runs failed)" : "");
  return failures ? 1 : 0;
}

const vfb_command vfb_column1d_commands[] = {
    {"tradeoff", "speed against accuracy of a column1d scene (N x rtol grid)", cmd_tradeoff},
    {"column1d-compare", "column1d runs side by side: space-time maps of eps_s", cmd_compare},
    {NULL, NULL, NULL},
};
