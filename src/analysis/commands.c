/**
 * # `vfb analyze`: bubble statistics of a run folder or of camera frames
 *
 *     vfb analyze RUN_DIR [options]
 *     vfb analyze --frames DIR --fps 50 --px 1e-4 --frequency 5 [options]
 *     vfb analyze --make-synthetic DIR [--pattern lattice|columns|layers|random]
 *                 [--dx M] [--count N]
 *
 * A run folder gives its snapshots (fields/index.txt), its vibration
 * frequency and whether x is periodic (scene.resolved); the outputs go into
 * the run folder and its summary.txt gains the bubble keys. A frame folder
 * needs the frame rate, the pixel size and the frequency (or --lag); the
 * outputs go into --out (default DIR-analysis). Bad input: one line, exit 2,
 * nothing written.
 */
#include "analysis/bubbles.h"

#include "core/fpe.h"
#include "core/stage.h"
#include "core/status.h"

#include <ctype.h>
#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define EXIT_USAGE 2

static const char usage_analyze[] =
    "usage: vfb analyze RUN_DIR [options]\n"
    "       vfb analyze --frames DIR --fps 50 --px 1e-4 --frequency 5 [options]\n"
    "       vfb analyze --make-synthetic DIR [--pattern lattice|columns|layers|random]\n"
    "                   [--dx M] [--count N]\n"
    "  Bubble statistics as the experiments measure them (D_b, sigma_Db, u_b, lambda_H,\n"
    "  lambda_V, correlation coefficient), the structure (lattice, columns, layers,\n"
    "  irregular) and the surface roughness, per frame and as mean +- sd of segment averages.\n"
    "  Writes bubbles.dat, tracks.dat, bubbles.md, bubbles_frame.png (+ .gp, .dat) into\n"
    "  RUN_DIR (or --out) and adds the keys to summary.txt.\n"
    "options:\n"
    "  --out DIR              output folder (RUN_DIR; for --frames: DIR-analysis)\n"
    "  --fps F, --px M        frames: frame rate [1/s], pixel size [m] (required)\n"
    "  --frequency HZ         vibration frequency (run: from scene.resolved)\n"
    "  --bubbles light|dark   frames: which side is bubble (light)\n"
    "  --threshold V          gas where eps_g (or normalized intensity) > V (0.55; frames 0.5)\n"
    "  --connectivity 8|4     neighbours of a cell (8)\n"
    "  --min-diameter M       smallest bubble, equivalent diameter [m] (0.003)\n"
    "  --min-area CELLS       smallest bubble in gas cells instead (overrides --min-diameter)\n"
    "  --periodic on|off      x wraps (run: from the scene, default on; frames: off)\n"
    "  --surface on|off       cut the freeboard above the bed surface, column by column (on)\n"
    "  --region X0,X1,Z0,Z1   bed region [m] (whole frame)\n"
    "  --lag N                frames in one pattern period (2 vibration periods)\n"
    "  --lag-1t N             frames in one vibration period (fps / frequency)\n"
    "  --map binary|grayscale bubble map for the correlation (binary)\n"
    "  --segment M            frames per segment (1000)\n"
    "  --max-jump M           largest centroid move between frames [m] (the bubble's D)\n"
    "  --figure-frame K       frame drawn in bubbles_frame.png (the middle one)\n"
    "  --from T               skip the frames before T seconds (the start-up transient)\n"
    "  --no-figure            no figure\n"
    "synthetic beds:\n"
    "  --pattern P            lattice (rows alternate, repeat 2T), columns (aligned, repeat\n"
    "                         T), layers (flat lens-shaped voids in rows), random (lattice)\n"
    "  --dx M                 the grid-study bed (100 x 120 mm, D 6 mm, lambda_H 16.7 mm,\n"
    "                         smooth voids of eps_s 0.05 in 0.58) area-averaged onto cells\n"
    "                         of M (a divisor of 0.1 m); without it: sharp 8 mm voids, 0.5 mm\n"
    "  --count N              frames (100)\n";

static int usage_error(const char *fmt, const char *a, const char *b) {
  fprintf(stderr, "vfb analyze: ");
  fprintf(stderr, fmt, a, b);
  fprintf(stderr, "\n%s", usage_analyze);
  return EXIT_USAGE;
}

static int parse_num(const char *opt, const char *v, double lo, double hi, bool lo_open,
                     const char *allowed, double *out) {
  char *end;
  double x = strtod(v, &end);
  if (end == v || *end || !isfinite(x) || (lo_open ? !(x > lo) : !(x >= lo)) || !(x <= hi)) {
    fprintf(stderr, "vfb analyze: %s %s: allowed: %s\n", opt, v, allowed);
    return EXIT_USAGE;
  }
  *out = x;
  return 0;
}

static int parse_int(const char *opt, const char *v, long lo, long hi, const char *allowed,
                     int *out) {
  char *end;
  long x = strtol(v, &end, 10);
  if (end == v || *end || x < lo || x > hi) {
    fprintf(stderr, "vfb analyze: %s %s: allowed: %s\n", opt, v, allowed);
    return EXIT_USAGE;
  }
  *out = (int)x;
  return 0;
}

static int parse_onoff(const char *opt, const char *v, const char *on, const char *off, bool *out) {
  if (!strcmp(v, on))
    *out = true;
  else if (!strcmp(v, off))
    *out = false;
  else {
    fprintf(stderr, "vfb analyze: %s %s: allowed: %s or %s\n", opt, v, on, off);
    return EXIT_USAGE;
  }
  return 0;
}

/* ---- scene.resolved of a run folder: the few keys we need ---- */

typedef struct {
  double vib_frequency, vib_amplitude, flow_frequency;
  bool pulsed;
  int periodic; /* -1 unknown, 0 off, 1 on */
} run_scene;

static char *trim(char *s) {
  while (isspace((unsigned char)*s)) s++;
  char *e = s + strlen(s);
  while (e > s && isspace((unsigned char)e[-1])) *--e = 0;
  return s;
}

static void read_run_scene(const char *run_dir, run_scene *rs) {
  rs->vib_frequency = rs->vib_amplitude = rs->flow_frequency = NAN;
  rs->pulsed = false;
  rs->periodic = -1;
  char path[4200], line[1024], section[128] = "";
  snprintf(path, sizeof path, "%s/scene.resolved", run_dir);
  FILE *f = fopen(path, "r");
  if (!f) return;
  while (fgets(line, sizeof line, f)) {
    char *h = strchr(line, '#');
    if (h) *h = 0;
    char *p = trim(line);
    if (*p == '[') {
      char *e = strchr(p, ']');
      if (e) {
        *e = 0;
        snprintf(section, sizeof section, "%s", p + 1);
      }
      continue;
    }
    char *eq = strchr(p, '=');
    if (!eq) continue;
    *eq = 0;
    char *key = trim(p), *val = trim(eq + 1);
    if (!strcmp(section, "vibration") && !strcmp(key, "frequency"))
      rs->vib_frequency = atof(val);
    else if (!strcmp(section, "vibration") && !strcmp(key, "amplitude"))
      rs->vib_amplitude = atof(val);
    else if (!strcmp(section, "flow") && !strcmp(key, "frequency"))
      rs->flow_frequency = atof(val);
    else if (!strcmp(section, "flow") && !strcmp(key, "mode"))
      rs->pulsed = !strcmp(val, "pulsed");
    else if (strstr(key, "periodic") && (strstr(key, "x") || !strcmp(key, "periodic")))
      rs->periodic =
          !strcmp(val, "true") || !strcmp(val, "yes") || !strcmp(val, "on") || !strcmp(val, "1");
  }
  fclose(f);
}

/* ---- vfb analyze ---- */

/* The command line of vfb analyze. */
typedef struct {
  const char *run_dir, *frames, *out_dir, *synth;
  double fps, px, frequency;
  bool bubble_light, periodic, periodic_given, threshold_given, figure, min_area_given;
  vfb_pattern pattern;
  double synth_dx;
  int synth_count, figure_frame;
  double t_from;
  vfb_bubble_opts o;
  char out_buf[4200], desc[4400];
} analyze_cli;

/* Options of the source (a run, frames, a synthetic bed) and of the outputs:
 * 0, EXIT_USAGE with a message, or -1 when `name` is none of them. */
static int parse_source_option(analyze_cli *c, const char *name, const char *v) {
  int st = 0;
  if (!strcmp(name, "--frames"))
    c->frames = v;
  else if (!strcmp(name, "--out"))
    c->out_dir = v;
  else if (!strcmp(name, "--make-synthetic"))
    c->synth = v;
  else if (!strcmp(name, "--pattern")) {
    int p = 0;
    while (p < 4 && strcmp(v, vfb_pattern_name((vfb_pattern)p))) p++;
    if (p == 4) {
      fprintf(stderr, "vfb analyze: --pattern %s: allowed: lattice, columns, layers or random\n",
              v);
      st = EXIT_USAGE;
    }
    c->pattern = (vfb_pattern)p;
  } else if (!strcmp(name, "--dx")) {
    st = parse_num(name, v, 0, 0.1, true, "a cell size > 0 [m], a divisor of 0.1 m", &c->synth_dx);
    if (!st && fabs(0.1 / c->synth_dx - lround(0.1 / c->synth_dx)) > 1e-6) {
      fprintf(stderr, "vfb analyze: --dx %s: allowed: a divisor of 0.1 m (0.004, 0.002, ...)\n", v);
      st = EXIT_USAGE;
    }
  } else if (!strcmp(name, "--count"))
    st = parse_int(name, v, 1, 100000, "an integer from 1 to 100000", &c->synth_count);
  else if (!strcmp(name, "--fps"))
    st = parse_num(name, v, 0, 1e7, true, "a frame rate > 0 [1/s]", &c->fps);
  else if (!strcmp(name, "--px"))
    st = parse_num(name, v, 0, 1e3, true, "a pixel size > 0 [m]", &c->px);
  else if (!strcmp(name, "--frequency"))
    st = parse_num(name, v, 0, 1e6, true, "a frequency > 0 [Hz]", &c->frequency);
  else if (!strcmp(name, "--bubbles"))
    st = parse_onoff(name, v, "light", "dark", &c->bubble_light);
  else if (!strcmp(name, "--from"))
    st = parse_num(name, v, 0, 1e9, false, "a time >= 0 [s]", &c->t_from);
  else if (!strcmp(name, "--figure-frame"))
    st = parse_int(name, v, 0, 100000000, "a frame index >= 0", &c->figure_frame);
  else
    return -1;
  return st;
}

/* Options of the detection and the statistics (vfb_bubble_opts): 0,
 * EXIT_USAGE with a message, or -1 when `name` is none of them. */
static int parse_detection_option(analyze_cli *c, const char *name, const char *v) {
  vfb_bubble_opts *o = &c->o;
  int st = 0;
  if (!strcmp(name, "--threshold")) {
    st = parse_num(name, v, 0, 1, false, "a number from 0 to 1", &o->threshold);
    c->threshold_given = true;
  } else if (!strcmp(name, "--connectivity")) {
    st = parse_int(name, v, 4, 8, "8 or 4", &o->connectivity);
    if (!st && o->connectivity != 4 && o->connectivity != 8) {
      fprintf(stderr, "vfb analyze: --connectivity %s: allowed: 8 or 4\n", v);
      st = EXIT_USAGE;
    }
  } else if (!strcmp(name, "--min-area")) {
    st = parse_num(name, v, 0, 1e12, false, "a number of cells >= 0", &o->min_area);
    c->min_area_given = true;
  } else if (!strcmp(name, "--min-diameter"))
    st = parse_num(name, v, 0, 1, false, "a diameter >= 0 [m]", &o->min_diameter);
  else if (!strcmp(name, "--periodic")) {
    st = parse_onoff(name, v, "on", "off", &c->periodic);
    c->periodic_given = true;
  } else if (!strcmp(name, "--surface"))
    st = parse_onoff(name, v, "on", "off", &o->find_surface);
  else if (!strcmp(name, "--region")) {
    double r[4];
    char tail;
    if (sscanf(v, "%lf,%lf,%lf,%lf%c", &r[0], &r[1], &r[2], &r[3], &tail) != 4 || !(r[1] > r[0]) ||
        !(r[3] > r[2])) {
      fprintf(stderr,
              "vfb analyze: --region %s: allowed: X0,X1,Z0,Z1 in m with X0 < X1, "
              "Z0 < Z1\n",
              v);
      st = EXIT_USAGE;
    } else {
      memcpy(o->region, r, sizeof r);
      o->region_set = true;
    }
  } else if (!strcmp(name, "--lag"))
    st = parse_int(name, v, 1, 10000000, "an integer number of frames >= 1", &o->lag);
  else if (!strcmp(name, "--lag-1t"))
    st = parse_int(name, v, 1, 10000000, "an integer number of frames >= 1", &o->lag_1t);
  else if (!strcmp(name, "--map")) {
    bool bin = true; /* parse_onoff leaves it unset on a bad value */
    st = parse_onoff(name, v, "binary", "grayscale", &bin);
    o->grayscale_map = !bin;
  } else if (!strcmp(name, "--segment"))
    st = parse_int(name, v, 1, 100000000, "an integer number of frames >= 1", &o->segment);
  else if (!strcmp(name, "--max-jump"))
    st = parse_num(name, v, 0, 1e3, false, "a distance >= 0 [m] (0: the bubble's D)", &o->max_jump);
  else
    return -1;
  return st;
}

/* Parse the command line into *c: 0, EXIT_USAGE with a message, or -1 when
 * --help printed the usage. */
static int parse_analyze_args(int argc, char **argv, analyze_cli *c) {
  memset(c, 0, sizeof *c);
  c->fps = c->px = c->frequency = c->synth_dx = NAN;
  c->bubble_light = c->periodic = c->figure = true;
  c->pattern = VFB_PATTERN_LATTICE;
  c->synth_count = 100;
  c->figure_frame = -1;
  vfb_bubble_opts_default(&c->o);
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      fputs(usage_analyze, stdout);
      return -1;
    }
    if (!strcmp(a, "--no-figure")) {
      c->figure = false;
      continue;
    }
    if (a[0] != '-') {
      if (c->run_dir) return usage_error("unexpected argument '%s'%s", a, "");
      c->run_dir = a;
      continue;
    }
    /* Every other option takes a value: "--opt V" or "--opt=V". */
    char name[64];
    const char *v = NULL;
    const char *eq = strchr(a, '=');
    if (eq) {
      snprintf(name, sizeof name, "%.*s", (int)(eq - a), a);
      v = eq + 1;
    } else {
      snprintf(name, sizeof name, "%s", a);
      if (i + 1 < argc) v = argv[++i];
    }
    if (!v) return usage_error("option '%s' needs a value%s", name, "");
    int st = parse_source_option(c, name, v);
    if (st < 0) st = parse_detection_option(c, name, v);
    if (st < 0) return usage_error("unknown option '%s'%s", name, "");
    if (st) return st;
  }
  if (c->min_area_given) c->o.min_diameter = 0; /* the explicit count replaces the diameter */
  return 0;
}

/* --make-synthetic DIR: write the snapshots of a synthetic bed. */
static int make_synthetic(const analyze_cli *c) {
  vfb_synthetic_bed sb;
  vfb_synthetic_default(&sb);
  if (isfinite(c->synth_dx)) vfb_synthetic_grid(&sb, c->synth_dx, c->pattern);
  sb.pattern = c->pattern;
  if (isfinite(c->frequency)) sb.frequency = c->frequency;
  if (isfinite(c->fps)) sb.fps = c->fps;
  int st = vfb_synthetic_run(&sb, c->synth_count, c->synth);
  if (st) {
    vfb_error_print();
    return st == VFB_EINVAL ? EXIT_USAGE : 1;
  }
  printf("wrote %d snapshots of a synthetic %s bed into %s/fields (%g mm cells, D = %g mm, "
         "lambda_H = %g mm, u_b = %g m/s, lambda_V = %g mm)\n",
         c->synth_count, vfb_pattern_name(c->pattern), c->synth, 1e3 * sb.dx, 1e3 * sb.diameter,
         1e3 * sb.lambda_h, sb.u_rise, 1e3 * sb.u_rise / sb.frequency);
  return 0;
}

/* Open the frames (--frames DIR) or the run's snapshots, with the output
 * folder, the description and what the run's scene says (frequency,
 * periodic x): 0, or the exit status with a message. */
static int open_source(analyze_cli *c, vfb_frame_source **src) {
  int st;
  if (c->frames) {
    if (!isfinite(c->fps))
      return usage_error("--frames needs --fps F (frames per second)%s%s", "", "");
    if (!isfinite(c->px)) return usage_error("--frames needs --px M (pixel size in m)%s%s", "", "");
    if (!isfinite(c->frequency) && !c->o.lag)
      return usage_error("--frames needs --frequency HZ (or --lag N)%s%s", "", "");
    if (!c->threshold_given) c->o.threshold = 0.5;
    c->o.periodic_x = c->periodic_given ? c->periodic : false;
    st = vfb_source_open_png(c->frames, c->fps, c->px, c->bubble_light, src);
    if (!c->out_dir) {
      size_t l = strlen(c->frames);
      while (l > 1 && c->frames[l - 1] == '/') l--;
      snprintf(c->out_buf, sizeof c->out_buf, "%.*s-analysis", (int)l, c->frames);
      c->out_dir = c->out_buf;
    }
    snprintf(c->desc, sizeof c->desc, "camera frames %s (%g fps, %g m/px, %s bubbles)", c->frames,
             c->fps, c->px, c->bubble_light ? "light" : "dark");
  } else {
    run_scene rs;
    read_run_scene(c->run_dir, &rs);
    if (!isfinite(c->frequency)) {
      if (rs.vib_amplitude > 0 && rs.vib_frequency > 0)
        c->frequency = rs.vib_frequency;
      else if (rs.pulsed && rs.flow_frequency > 0)
        c->frequency = rs.flow_frequency;
    }
    c->o.periodic_x =
        c->periodic_given ? c->periodic : (rs.periodic >= 0 ? rs.periodic == 1 : true);
    st = vfb_source_open_run(c->run_dir, src);
    if (!c->out_dir) c->out_dir = c->run_dir;
    snprintf(c->desc, sizeof c->desc, "eps_s snapshots of run %s (eps_g = 1 - eps_s)", c->run_dir);
  }
  if (st) {
    vfb_error_print();
    return st == VFB_EINVAL ? EXIT_USAGE : 1;
  }
  return 0;
}

/* The frame rate of a run: the median spacing of the first snapshot times
 * (from the index; from the files when it has none). 0, or the exit status
 * with a message. */
static int measure_frame_rate(vfb_frame_source *src, int n, double *fps) {
  enum { NT = 64 };
  double t[NT], dt[NT];
  int m = n < NT ? n : NT, st = 0;
  vfb_frame f0 = {0};
  for (int k = 0; !st && k < m; k++) {
    t[k] = vfb_source_time(src, k);
    if (!isfinite(t[k]) && !(st = vfb_source_read(src, k, &f0))) t[k] = f0.time;
  }
  vfb_frame_free(&f0);
  if (st) {
    vfb_error_print();
    return st == VFB_EINVAL ? EXIT_USAGE : 1;
  }
  for (int k = 1; k < m; k++) dt[k - 1] = t[k] - t[k - 1];
  gsl_sort(dt, 1, (size_t)(m - 1));
  double med = gsl_stats_median_from_sorted_data(dt, 1, (size_t)(m - 1));
  if (med > 0) *fps = 1.0 / med;
  return 0;
}

/* The lags from the frame rate and the frequency: one and two periods. */
static void set_lags(analyze_cli *c) {
  if (!isfinite(c->frequency) || !isfinite(c->fps)) return;
  vfb_bubble_opts *o = &c->o;
  double per = c->fps / c->frequency;
  if (!o->lag_1t) o->lag_1t = (int)lround(per);
  if (!o->lag) o->lag = 2 * (int)lround(per);
  if (fabs(per - lround(per)) > 0.05)
    fprintf(stderr,
            "vfb analyze: warning: %g frames per vibration period is not an integer; "
            "lags rounded to %d and %d frames\n",
            per, o->lag_1t, o->lag);
}

/* The headline numbers on stdout. */
static void print_results(const analyze_cli *c, const vfb_bubble_summary *sum,
                          const char *summary) {
  const vfb_bubble_opts *o = &c->o;
  if (!o->lag)
    fprintf(stderr, "vfb analyze: warning: no vibration frequency known (give --frequency or "
                    "--lag); correlations are nan\n");
  printf("%d frames, %d segments, %.2f bubbles per frame\n", sum->frames, sum->segments,
         sum->count.mean);
  printf("D_b = %.3g mm (sd over segments %.2g), u_b = %.3g m/s, lambda_H = %.3g mm, "
         "lambda_V = %.3g mm\n",
         1e3 * sum->d_b.mean, 1e3 * sum->d_b.sd, sum->u_b.mean, 1e3 * sum->lambda_h.mean,
         1e3 * sum->lambda_v.mean);
  printf("correlation %.3f at %d frames, %.3f at %d frames\n", sum->r.mean, o->lag, sum->r_1t.mean,
         o->lag_1t);
  printf("structure %s: compact bubbles r2c %.3f, r1c %.3f, lattice index %.3f, compact "
         "fraction %.3f; surface roughness %.3g mm\n",
         vfb_structure_classify(sum), sum->r_c.mean, sum->r_1t_c.mean, sum->lattice_index.mean,
         sum->compact_fraction.mean, 1e3 * sum->surface_sd.mean);
  printf("wrote %s/bubbles.dat, tracks.dat, bubbles.md%s; keys in %s\n", c->out_dir,
         c->figure ? ", bubbles_frame.png" : "", summary);
}

/* vfb analyze: parse, open the frames, the frame rate and lags, measure,
 * report. */
static int cmd_analyze(int argc, char **argv) {
  /* NAN is this command's documented "not measurable" (no bubble, no
   * partner, one frame), compared and averaged on purpose: the floating-point
   * traps of the debug build would stop it, so they are off here. */
  vfb_fpe_disable();
  analyze_cli c;
  int st = parse_analyze_args(argc, argv, &c);
  if (st) return st < 0 ? 0 : st;
  if (c.synth) return make_synthetic(&c);
  if (!!c.run_dir == !!c.frames)
    return usage_error("give either RUN_DIR or --frames DIR%s%s", "", "");
  vfb_frame_source *src = NULL;
  if ((st = open_source(&c, &src))) return st;
  if (c.t_from > 0 && vfb_source_skip_before(src, c.t_from) > 0 && vfb_source_count(src) == 0) {
    vfb_source_close(src);
    return usage_error("--from leaves no frame; allowed: a time before the last snapshot%s%s", "",
                       "");
  }
  int n = vfb_source_count(src);
  if (c.figure && c.figure_frame >= n) {
    vfb_source_close(src);
    fprintf(stderr, "vfb analyze: --figure-frame %d: there are %d frames; allowed: 0 to %d\n",
            c.figure_frame, n, n - 1);
    return EXIT_USAGE;
  }
  if (!isfinite(c.fps) && n >= 2 && (st = measure_frame_rate(src, n, &c.fps))) {
    vfb_source_close(src);
    return st;
  }
  set_lags(&c);
  char summary[4300];
  snprintf(summary, sizeof summary, "%s/summary.txt", c.out_dir);
  vfb_analysis_output out = {c.out_dir, summary, c.figure_frame, c.figure, c.frequency, c.desc};
  vfb_bubble_summary sum;
  st = vfb_analyze(src, &c.o, &out, &sum);
  vfb_source_close(src);
  if (st) {
    vfb_error_print();
    return st == VFB_EINVAL ? EXIT_USAGE : 1;
  }
  print_results(&c, &sum, summary);
  return 0;
}

const vfb_command vfb_analysis_commands[] = {
    {"analyze",
     "bubble statistics (D_b, u_b, lambda_H, lambda_V, correlation) of a run or of "
     "camera frames",
     cmd_analyze},
    {NULL, NULL, NULL}};
