/**
 * # Tests of the bubble statistics (src/analysis)
 *
 * Every input is made here: synthetic beds written as VTK snapshots
 * (vfb_series) or as PNG frames (libpng), and small hand-made frames.
 * Known answers:
 * - triangular lattice: D, lambda_H = L / n, lambda_V = u / f, u are the
 *   generator's inputs; each within 3 %, the correlation at two periods
 *   above 0.95 (the pattern repeats exactly), at one period well below;
 * - random placement each period: correlation below 0.3;
 * - a disc straddling the periodic boundary: one bubble whose cell count is
 *   the count of cell centres inside the disc, counted here independently;
 * - degenerate frames (empty, one bubble, all gas, freeboard only): a count,
 *   and nan (never 0) for what cannot be measured;
 * - bad inputs: a clear error and VFB_EINVAL (exit 2 in tests/analysis.sh).
 */
#include "vfb_test.h"

#include "analysis/bubbles.h"
#include "core/output.h"
#include "core/run.h"
#include "core/stage.h"
#include "stages/registry.h"
#include "core/status.h"

#include <png.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char tmp_root[256];

static const char *tmp_path(const char *name) {
  static char buf[8][512];
  static int k = 0;
  k = (k + 1) % 8;
  snprintf(buf[k], sizeof buf[k], "%s/%s", tmp_root, name);
  return buf[k];
}

static int setup_all(void **state) {
  (void)state;
  snprintf(tmp_root, sizeof tmp_root, "%s/vfb-analysis-XXXXXX",
           getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
  return mkdtemp(tmp_root) ? 0 : -1;
}

static int teardown_all(void **state) {
  (void)state;
  char cmd[600];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmp_root);
  return system(cmd) == 0 ? 0 : -1;
}

/* A lattice whose positions do not fall on the cell grid: 0.47 mm cells,
 * L = 213 cells = 100.11 mm, five bubbles per row (lambda_H = L / 5),
 * D = 8 mm, u = 0.0937 m/s, f = 5 Hz, 50 fps: lambda_V = u / f = 18.74 mm,
 * 1.874 mm = 3.99 cells of rise per frame. */
static void lattice_bed(vfb_synthetic_bed *s) {
  vfb_synthetic_default(s);
  s->nx = 213;
  s->nz = 240;
  s->dx = 0.47e-3;
  s->bed_height = 0.1;
  s->diameter = 8e-3;
  s->lambda_h = s->nx * s->dx / 5;
  s->u_rise = 0.0937;
  s->frequency = 5;
  s->z_release = 10e-3;
  s->z_vanish = 80e-3;
  s->fps = 50;
}

/* Write a grayscale PNG, `v` in [0, 1] with row 0 at the top. */
static void write_png(const char *path, int w, int h, int depth, const double *v) {
  FILE *fp = fopen(path, "wb");
  assert_non_null(fp);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
  png_infop info = png_create_info_struct(png);
  assert_non_null(png);
  assert_non_null(info);
  if (setjmp(png_jmpbuf(png))) fail_msg("libpng failed writing %s", path);
  png_init_io(png, fp);
  png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, depth, PNG_COLOR_TYPE_GRAY,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  unsigned char *row = malloc((size_t)w * 2);
  assert_non_null(row);
  double full = depth == 16 ? 65535 : 255;
  for (int r = 0; r < h; r++) {
    for (int i = 0; i < w; i++) {
      unsigned q = (unsigned)lround(v[i + (size_t)w * r] * full);
      if (depth == 16) {
        row[2 * i] = (unsigned char)(q >> 8); /* PNG is big-endian */
        row[2 * i + 1] = (unsigned char)(q & 0xff);
      } else {
        row[i] = (unsigned char)q;
      }
    }
    png_write_row(png, row);
  }
  png_write_end(png, NULL);
  png_destroy_write_struct(&png, &info);
  free(row);
  fclose(fp);
}

/* The synthetic bed as camera frames: light bubbles = eps_g, or dark. */
static void write_png_frames(const vfb_synthetic_bed *s, int frames, const char *dir, int depth,
                             bool dark) {
  assert_int_equal(vfb_mkdir_p(dir), VFB_SUCCESS);
  size_t n = (size_t)s->nx * s->nz;
  double *eps = malloc(n * sizeof *eps), *img = malloc(n * sizeof *img);
  assert_non_null(eps);
  assert_non_null(img);
  for (int k = 0; k < frames; k++) {
    vfb_synthetic_eps_s(s, k / s->fps, eps);
    for (int j = 0; j < s->nz; j++)
      for (int i = 0; i < s->nx; i++) {
        double g = 1 - eps[i + (size_t)s->nx * j];
        img[i + (size_t)s->nx * (s->nz - 1 - j)] = dark ? 1 - g : g;
      }
    char path[600];
    snprintf(path, sizeof path, "%s/frame%04d.png", dir, k);
    write_png(path, s->nx, s->nz, depth, img);
  }
  free(eps);
  free(img);
}

static void lattice_opts(vfb_bubble_opts *o) {
  vfb_bubble_opts_default(o);
  o->lag_1t = 10; /* 50 fps / 5 Hz */
  o->lag = 20;    /* two periods: the triangular pattern repeats */
  o->segment = 20;
}

/* Check the lattice statistics against the generator's inputs. */
static void check_lattice(const vfb_bubble_summary *s, const vfb_synthetic_bed *b) {
  print_message("lattice: D_b %+.2f %%, u_b %+.2f %%, lambda_H %+.2f %%, lambda_V %+.2f %%, "
                "r %.4f, r_1t %.4f, sd_D/D %.4f\n",
                100 * (s->d_b.mean / b->diameter - 1), 100 * (s->u_b.mean / b->u_rise - 1),
                100 * (s->lambda_h.mean / b->lambda_h - 1),
                100 * (s->lambda_v.mean * b->frequency / b->u_rise - 1), s->r.mean, s->r_1t.mean,
                s->rel_sd_d_b.mean);
  assert_rel(s->d_b.mean, b->diameter, 0.03);
  assert_rel(s->u_b.mean, b->u_rise, 0.03);
  assert_rel(s->lambda_h.mean, b->lambda_h, 0.03);
  assert_rel(s->lambda_v.mean, b->u_rise / b->frequency, 0.03);
  if (!(s->r.mean > 0.95)) fail_msg("correlation at 2 periods = %g, expected > 0.95", s->r.mean);
  if (!(s->r_1t.mean < 0.5))
    fail_msg("correlation at one period = %g: alternating rows should decorrelate", s->r_1t.mean);
  assert_true(s->rel_sd_d_b.mean < 0.03); /* identical discs: a spread of pixelation only */
}

static void test_lattice_run_folder(void **state) {
  (void)state;
  vfb_synthetic_bed b;
  lattice_bed(&b);
  const char *dir = tmp_path("lattice-run");
  assert_int_equal(vfb_synthetic_run(&b, 80, dir), VFB_SUCCESS);
  vfb_frame_source *src;
  assert_int_equal(vfb_source_open_run(dir, &src), VFB_SUCCESS);
  assert_int_equal(vfb_source_count(src), 80);
  vfb_bubble_opts o;
  lattice_opts(&o);
  vfb_analysis_output out = {dir, tmp_path("lattice-run/summary.txt"), -1, false, 5, "test"};
  vfb_bubble_summary s;
  assert_int_equal(vfb_analyze(src, &o, &out, &s), VFB_SUCCESS);
  vfb_source_close(src);
  assert_int_equal(s.frames, 80);
  assert_int_equal(s.segments, 4);
  check_lattice(&s, &b);
  /* The segments agree: their sd is small against the mean. */
  assert_true(isfinite(s.d_b.sd) && s.d_b.sd < 0.01 * s.d_b.mean);
  /* summary.txt: our keys added, the run's own lines kept. */
  char v[64];
  assert_int_equal(vfb_summary_read(out.summary, "status", v, sizeof v), 0);
  assert_string_equal(v, "ok");
  assert_int_equal(vfb_summary_read(out.summary, "d_b_mm", v, sizeof v), 0);
  assert_rel(atof(v), 8.0, 0.03);
  assert_int_equal(vfb_summary_read(out.summary, "segments", v, sizeof v), 0);
  assert_string_equal(v, "4");
  /* A second analysis replaces the keys instead of repeating them. */
  assert_int_equal(vfb_source_open_run(dir, &src), VFB_SUCCESS);
  assert_int_equal(vfb_analyze(src, &o, &out, &s), VFB_SUCCESS);
  vfb_source_close(src);
  FILE *f = fopen(out.summary, "r");
  assert_non_null(f);
  char line[256];
  int n_db = 0, n_status = 0;
  while (fgets(line, sizeof line, f)) {
    if (!strncmp(line, "d_b_mm =", 8)) n_db++;
    if (!strncmp(line, "status =", 8)) n_status++;
  }
  fclose(f);
  assert_int_equal(n_db, 1);
  assert_int_equal(n_status, 1);
}

static void test_lattice_png_8bit_light(void **state) {
  (void)state;
  vfb_synthetic_bed b;
  lattice_bed(&b);
  const char *dir = tmp_path("lattice-png8");
  write_png_frames(&b, 60, dir, 8, false);
  vfb_frame_source *src;
  assert_int_equal(vfb_source_open_png(dir, 50, b.dx, true, &src), VFB_SUCCESS);
  vfb_bubble_opts o;
  lattice_opts(&o);
  o.threshold = 0.8;
  vfb_bubble_summary s;
  assert_int_equal(vfb_analyze(src, &o, NULL, &s), VFB_SUCCESS);
  vfb_source_close(src);
  check_lattice(&s, &b);
  /* The same through the command line: `vfb analyze --frames DIR ...`. */
  char px[32];
  snprintf(px, sizeof px, "%.17g", b.dx);
  const char *out = tmp_path("lattice-png8-out");
  char *argv[] = {"analyze", "--frames",    (char *)dir, "--fps",       "50",  "--px",
                  px,        "--frequency", "5",         "--threshold", "0.8", "--segment",
                  "20",      "--no-figure", "--out",     (char *)out,   NULL};
  assert_string_equal(vfb_analysis_commands[0].name, "analyze");
  assert_int_equal(vfb_analysis_commands[0].main(16, argv), 0);
  char path[600], v[64];
  snprintf(path, sizeof path, "%s/summary.txt", out);
  assert_int_equal(vfb_summary_read(path, "d_b_mm", v, sizeof v), 0);
  assert_rel(atof(v), 8.0, 0.03);
  assert_int_equal(vfb_summary_read(path, "lambda_v_mm", v, sizeof v), 0);
  assert_rel(atof(v), 1e3 * b.u_rise / b.frequency, 0.03);
  assert_int_equal(vfb_summary_read(path, "correlation", v, sizeof v), 0);
  assert_true(atof(v) > 0.95);
  assert_int_equal(vfb_summary_read(path, "segments", v, sizeof v), 0);
  assert_string_equal(v, "3");
}

static void test_lattice_png_16bit_dark(void **state) {
  (void)state;
  vfb_synthetic_bed b;
  lattice_bed(&b);
  const char *dir = tmp_path("lattice-png16");
  write_png_frames(&b, 60, dir, 16, true);
  vfb_frame_source *src;
  assert_int_equal(vfb_source_open_png(dir, 50, b.dx, false, &src), VFB_SUCCESS);
  vfb_bubble_opts o;
  lattice_opts(&o);
  o.threshold = 0.8;
  vfb_bubble_summary s;
  assert_int_equal(vfb_analyze(src, &o, NULL, &s), VFB_SUCCESS);
  vfb_source_close(src);
  check_lattice(&s, &b);
  /* Grayscale maps repeat as well. */
  assert_int_equal(vfb_source_open_png(dir, 50, b.dx, false, &src), VFB_SUCCESS);
  o.grayscale_map = true;
  assert_int_equal(vfb_analyze(src, &o, NULL, &s), VFB_SUCCESS);
  vfb_source_close(src);
  assert_true(s.r.mean > 0.95);
}

static void test_random_placement(void **state) {
  (void)state;
  vfb_synthetic_bed b;
  lattice_bed(&b);
  b.pattern = VFB_PATTERN_RANDOM;
  const char *dir = tmp_path("random-run");
  assert_int_equal(vfb_synthetic_run(&b, 80, dir), VFB_SUCCESS);
  vfb_frame_source *src;
  assert_int_equal(vfb_source_open_run(dir, &src), VFB_SUCCESS);
  vfb_bubble_opts o;
  lattice_opts(&o);
  vfb_bubble_summary s;
  assert_int_equal(vfb_analyze(src, &o, NULL, &s), VFB_SUCCESS);
  vfb_source_close(src);
  print_message("random: r %.4f, r_1t %.4f\n", s.r.mean, s.r_1t.mean);
  if (!(s.r.mean < 0.3)) fail_msg("random placement: correlation %g, expected < 0.3", s.r.mean);
  /* The same discs: D_b is still measured right. */
  assert_rel(s.d_b.mean, b.diameter, 0.03);
}

/* ---- Hand-made frames ---- */

static vfb_frame make_frame(int nx, int nz, double dx, double value) {
  vfb_frame f = {nx, nz, dx, dx, 0, 0, 0, malloc((size_t)nx * nz * sizeof(double))};
  assert_non_null(f.gas);
  for (size_t c = 0; c < (size_t)nx * nz; c++) f.gas[c] = value;
  return f;
}

/* Gas = 1 where the cell centre lies inside the disc (x periodic); returns
 * the number of such cells; *x_mean: their mean x taken about xc. */
static double x_mean_painted;
static int paint_disc(vfb_frame *f, double xc, double zc, double r) {
  int n = 0;
  double sx = 0;
  double L = f->nx * f->dx;
  for (int j = 0; j < f->nz; j++)
    for (int i = 0; i < f->nx; i++) {
      double dx = (i + 0.5) * f->dx - xc, dz = (j + 0.5) * f->dz - zc;
      dx -= L * round(dx / L);
      if (dx * dx + dz * dz < r * r) {
        f->gas[i + (size_t)f->nx * j] = 1.0;
        sx += xc + dx;
        n++;
      }
    }
  x_mean_painted = n ? sx / n : NAN;
  return n;
}

static void test_periodic_straddle(void **state) {
  (void)state;
  vfb_frame f = make_frame(100, 80, 1e-3, 0.45);
  int cells = paint_disc(&f, 0.0013, 0.03, 6e-3); /* centre 1.3 mm right of the boundary */
  vfb_bubble_opts o;
  vfb_bubble_opts_default(&o);
  vfb_bubble_work w = {0};
  vfb_bubble_list l = {0};
  assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
  assert_int_equal(l.n, 1);
  assert_int_equal(l.b[0].ncells, cells);
  assert_rel(l.b[0].area, M_PI * 36e-6, 0.03);
  /* The centroid of the painted cells (unwrapped about the disc), exactly. */
  assert_abs(l.b[0].x, x_mean_painted, 1e-12);
  assert_abs(l.b[0].x, 0.0013, 0.5e-3); /* and within half a cell of the disc's centre */
  assert_abs(l.b[0].z, 0.03, 1e-4);
  /* Without the periodic wrap the two halves are two bubbles. */
  o.periodic_x = false;
  assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
  assert_int_equal(l.n, 2);
  assert_int_equal(l.b[0].ncells + l.b[1].ncells, cells);
  /* lambda_H across the boundary: two discs 10 mm apart through x = 0. */
  for (size_t c = 0; c < 100 * 80; c++) f.gas[c] = 0.45;
  paint_disc(&f, 0.095, 0.03, 3e-3);
  paint_disc(&f, 0.005, 0.03, 3e-3);
  o.periodic_x = true;
  assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
  assert_int_equal(l.n, 2);
  double lh, lv;
  vfb_bubbles_spacing(&l, 0.1, true, &lh, &lv);
  assert_abs(lh, 0.010, 1e-4);
  assert_true(isnan(lv)); /* nothing above */
  vfb_bubbles_spacing(&l, 0.1, false, &lh, &lv);
  assert_abs(lh, 0.090, 1e-4);
  vfb_bubble_list_free(&l);
  vfb_bubble_work_free(&w);
  vfb_frame_free(&f);
}

static void test_connectivity_and_min_area(void **state) {
  (void)state;
  vfb_frame f = make_frame(40, 40, 1e-3, 0.4);
  /* Two 4x4 squares touching at a corner only. */
  for (int j = 10; j < 14; j++)
    for (int i = 10; i < 14; i++) f.gas[i + 40 * j] = f.gas[(i + 4) + 40 * (j + 4)] = 1;
  /* A 2x3 speck (6 cells < 7.07). */
  for (int j = 30; j < 32; j++)
    for (int i = 30; i < 33; i++) f.gas[i + 40 * j] = 1;
  vfb_bubble_opts o;
  vfb_bubble_opts_default(&o);
  vfb_bubble_work w = {0};
  vfb_bubble_list l = {0};
  assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
  assert_int_equal(l.n, 1);
  assert_int_equal(l.b[0].ncells, 32);
  o.connectivity = 4;
  assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
  assert_int_equal(l.n, 2);
  o.min_diameter = 0; /* the speck is D = 2.76 mm, below the 3 mm default */
  assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
  assert_int_equal(l.n, 3);
  o.min_diameter = VFB_MIN_DIAMETER;
  o.min_area = 17; /* and a count bound: the 16-cell squares go */
  assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
  assert_int_equal(l.n, 0);
  o.min_area = 0;
  /* A band of gas across the whole periodic width is a slug, not a bubble;
   * with the wrap off it still spans every column. */
  for (int i = 0; i < 40; i++)
    for (int j = 20; j < 23; j++) f.gas[i + 40 * j] = 1;
  o.connectivity = 8;
  assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
  assert_int_equal(l.n, 1);
  assert_int_equal(l.bands, 1);
  o.periodic_x = false;
  assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
  assert_int_equal(l.bands, 1);
  /* A threshold above every value: nothing. */
  o.threshold = 1.0;
  assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
  assert_int_equal(l.n, 0);
  vfb_bubble_list_free(&l);
  vfb_bubble_work_free(&w);
  vfb_frame_free(&f);
}

static void test_freeboard_and_region(void **state) {
  (void)state;
  /* Bed up to row 50 with a bumpy surface, freeboard above, one bubble
   * inside and one erupting into the freeboard. */
  vfb_frame f = make_frame(60, 80, 1e-3, 0.45);
  for (int i = 0; i < 60; i++)
    for (int j = 50 + (i % 7); j < 80; j++) f.gas[i + 60 * j] = 1.0;
  paint_disc(&f, 0.030, 0.020, 4e-3);
  paint_disc(&f, 0.010, 0.049, 4e-3); /* touches the freeboard */
  vfb_bubble_opts o;
  vfb_bubble_opts_default(&o);
  vfb_bubble_work w = {0};
  vfb_bubble_list l = {0};
  assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
  assert_int_equal(l.n, 1);
  assert_abs(l.b[0].z, 0.020, 1e-4);
  for (int i = 0; i < 60; i++)
    if (i < 5 || i > 16) assert_int_equal(w.surface[i], 50 + (i % 7));
  /* Without the surface cut the freeboard (with the eruption) is one region
   * across the whole width: a band, not a bubble. */
  o.find_surface = false;
  assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
  assert_int_equal(l.n, 1);
  assert_int_equal(l.bands, 1);
  /* A region below the eruption keeps only the inner bubble, and its wrap
   * is off (it does not span the width). */
  o.find_surface = true;
  o.region_set = true;
  o.region[0] = 0.02;
  o.region[1] = 0.05;
  o.region[2] = 0;
  o.region[3] = 0.04;
  vfb_region rg;
  assert_int_equal(vfb_bubble_region(&f, &o, &rg), VFB_SUCCESS);
  assert_int_equal(rg.i0, 20);
  assert_int_equal(rg.i1, 50);
  assert_int_equal(rg.j1, 40);
  assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
  assert_int_equal(l.n, 1);
  o.region[0] = 0.2; /* outside the frame */
  o.region[1] = 0.3;
  assert_int_equal(vfb_bubble_region(&f, &o, &rg), VFB_EINVAL);
  vfb_bubble_list_free(&l);
  vfb_bubble_work_free(&w);
  vfb_frame_free(&f);
}

static void test_tracking_split_and_merge(void **state) {
  (void)state;
  vfb_bubble b0 = {0.01, 0.02, 0, 0.004, 10, 1, -1, NAN, 1};
  vfb_bubble_list prev = {0}, next = {0};
  prev.b = calloc(4, sizeof *prev.b);
  next.b = calloc(4, sizeof *next.b);
  /* One bubble rises 1 mm in 0.02 s: u = 0.05 m/s. */
  prev.b[0] = b0;
  prev.n = 1;
  next.b[0] = b0;
  next.b[0].z += 1e-3;
  next.n = 1;
  int id = 0;
  assert_int_equal(vfb_bubbles_track(&prev, &next, 0.02, 0.1, true, 0, &id), 1);
  assert_rel(prev.b[0].u_rise, 0.05, 1e-12);
  assert_int_equal(next.b[0].track, prev.b[0].track);
  /* Split: two bubbles of the next frame both nearest to the one: no match. */
  prev.b[0].track = -1;
  next.b[0] = b0;
  next.b[0].x -= 1e-3;
  next.b[1] = b0;
  next.b[1].x += 1e-3;
  next.n = 2;
  assert_int_equal(vfb_bubbles_track(&prev, &next, 0.02, 0.1, true, 0, &id), 0);
  assert_true(isnan(prev.b[0].u_rise));
  /* Coalescence: the reverse. */
  assert_int_equal(vfb_bubbles_track(&next, &prev, 0.02, 0.1, true, 0, &id), 0);
  /* Beyond the largest jump: no match. */
  next.b[0] = b0;
  next.b[0].z += 5e-3;
  next.n = 1;
  assert_int_equal(vfb_bubbles_track(&prev, &next, 0.02, 0.1, true, 0, &id), 0);
  assert_int_equal(vfb_bubbles_track(&prev, &next, 0.02, 0.1, true, 6e-3, &id), 1);
  /* Across the periodic boundary: x 0.099 -> 0.001 is 2 mm, not 98. */
  prev.b[0].x = 0.099;
  next.b[0] = prev.b[0];
  next.b[0].x = 0.001;
  assert_int_equal(vfb_bubbles_track(&prev, &next, 0.02, 0.1, true, 0, &id), 1);
  assert_abs(prev.b[0].u_rise, 0, 1e-12);
  free(prev.b);
  free(next.b);
}

/* Read one column (0-based) of bubbles.dat rows as text. */
static int dat_rows(const char *path, char rows[][256], int max) {
  FILE *f = fopen(path, "r");
  assert_non_null(f);
  int n = 0;
  while (n < max && fgets(rows[n], 256, f))
    if (rows[n][0] != '#') n++;
  fclose(f);
  return n;
}

/* Degenerate frames through the whole pipeline and its files. */
static void degenerate_run(const char *name, double value_bed, double surface, int ndisc,
                           int frames, vfb_bubble_summary *s) {
  const char *dir = tmp_path(name);
  char fields[600];
  snprintf(fields, sizeof fields, "%s/fields", dir);
  vfb_series ser;
  assert_int_equal(vfb_series_open(&ser, fields, false), VFB_SUCCESS);
  vfb_field2d fld = {0};
  fld.nx = 50;
  fld.nz = 60;
  fld.dx = fld.dz = 1e-3;
  fld.nfields = 1;
  strcpy(fld.names[0], "eps_s");
  fld.data[0] = malloc(50 * 60 * sizeof(double));
  for (int k = 0; k < frames; k++) {
    vfb_frame f = make_frame(50, 60, 1e-3, 1 - value_bed);
    for (int j = 0; j < 60; j++)
      for (int i = 0; i < 50; i++)
        if ((j + 0.5) * 1e-3 > surface) f.gas[i + 50 * j] = 1.0;
    if (ndisc) paint_disc(&f, 0.025, 0.02 + 1e-3 * k, 4e-3);
    for (int c = 0; c < 50 * 60; c++) fld.data[0][c] = 1 - f.gas[c];
    fld.time = 0.02 * k;
    assert_int_equal(vfb_series_write(&ser, &fld, "degenerate"), VFB_SUCCESS);
    vfb_frame_free(&f);
  }
  vfb_series_close(&ser);
  free(fld.data[0]);
  vfb_frame_source *src;
  assert_int_equal(vfb_source_open_run(dir, &src), VFB_SUCCESS);
  vfb_bubble_opts o;
  vfb_bubble_opts_default(&o);
  o.lag = 2;
  o.lag_1t = 1;
  char summary[600];
  snprintf(summary, sizeof summary, "%s/summary.txt", dir);
  vfb_analysis_output out = {dir, summary, -1, false, NAN, name};
  assert_int_equal(vfb_analyze(src, &o, &out, s), VFB_SUCCESS);
  vfb_source_close(src);
}

static void assert_summary_nan(const char *name, const char *key) {
  char path[600], v[64];
  snprintf(path, sizeof path, "%s/%s/summary.txt", tmp_root, name);
  assert_int_equal(vfb_summary_read(path, key, v, sizeof v), 0);
  if (strcmp(v, "nan")) fail_msg("%s: %s = %s, expected nan", name, key, v);
}

static void test_degenerate_frames(void **state) {
  (void)state;
  vfb_bubble_summary s;
  char rows[16][256], path[600];
  /* Empty: a dense bed, no gas at all. */
  degenerate_run("empty", 0.55, 1.0, 0, 4, &s);
  assert_int_equal(s.frames, 4);
  assert_abs(s.count.mean, 0, 0);
  assert_true(isnan(s.d_b.mean) && isnan(s.u_b.mean) && isnan(s.lambda_h.mean) &&
              isnan(s.lambda_v.mean) && isnan(s.r.mean));
  assert_summary_nan("empty", "d_b_mm");
  assert_summary_nan("empty", "u_b_m_s");
  assert_summary_nan("empty", "correlation");
  snprintf(path, sizeof path, "%s/empty/bubbles.dat", tmp_root);
  assert_int_equal(dat_rows(path, rows, 16), 4);
  assert_string_equal(rows[0], "0 0 nan nan nan nan nan nan nan 0 nan nan nan nan\n");
  /* ... and summary.txt says why. */
  snprintf(path, sizeof path, "%s/empty/summary.txt", tmp_root);
  char note[512];
  assert_int_equal(vfb_summary_read(path, "analysis_note", note, sizeof note), 0);
  assert_non_null(strstr(note, "d_b_mm"));
  assert_non_null(strstr(note, "no bubble or band in any frame"));
  assert_int_equal(vfb_summary_read(path, "structure", note, sizeof note), 0);
  assert_string_equal(note, "none");
  snprintf(path, sizeof path, "%s/empty/bubbles.md", tmp_root);
  FILE *md = fopen(path, "r");
  assert_non_null(md);
  char line[2048];
  bool said = false;
  while (fgets(line, sizeof line, md))
    said |= strstr(line, "– (no bubble or band in any frame)") != NULL;
  fclose(md);
  assert_true(said);
  /* All gas: the whole frame is freeboard, nothing counted. */
  degenerate_run("allgas", 0.0, 1.0, 0, 3, &s);
  assert_abs(s.count.mean, 0, 0);
  assert_true(isnan(s.d_b.mean));
  assert_summary_nan("allgas", "lambda_h_mm");
  /* Freeboard only: bed up to 30 mm, empty above. */
  degenerate_run("freeboard", 0.55, 0.03, 0, 3, &s);
  assert_abs(s.count.mean, 0, 0);
  assert_summary_nan("freeboard", "d_b_mm");
  /* A single bubble rising 1 mm per frame below a freeboard: D and u
   * measured, no partner for lambda_H or lambda_V. */
  degenerate_run("single", 0.55, 0.045, 1, 5, &s);
  assert_abs(s.count.mean, 1, 0);
  assert_rel(s.d_b.mean, 8e-3, 0.03);
  assert_rel(s.u_b.mean, 0.05, 1e-6);
  assert_true(isnan(s.lambda_h.mean) && isnan(s.lambda_v.mean));
  assert_true(isnan(s.sd_d_b.mean)); /* one bubble: no spread */
  assert_summary_nan("single", "lambda_v_mm");
  /* One frame only: nothing to correlate or track. */
  degenerate_run("oneframe", 0.55, 0.045, 1, 1, &s);
  assert_int_equal(s.frames, 1);
  assert_true(isnan(s.u_b.mean) && isnan(s.r.mean) && isnan(s.r_1t.mean));
}

static void test_bad_inputs(void **state) {
  (void)state;
  vfb_frame f = {0};
  vfb_frame_source *src;
  /* A VTK file with a bad header. */
  const char *dir = tmp_path("badvtk");
  char p[600];
  snprintf(p, sizeof p, "%s/fields", dir);
  assert_int_equal(vfb_mkdir_p(p), VFB_SUCCESS);
  snprintf(p, sizeof p, "%s/fields/index.txt", dir);
  FILE *fp = fopen(p, "w");
  fprintf(fp, "# file time_s\n00000.vtk 0\n");
  fclose(fp);
  snprintf(p, sizeof p, "%s/fields/00000.vtk", dir);
  fp = fopen(p, "w");
  fprintf(fp, "# not vtk at all\nhello\n");
  fclose(fp);
  assert_int_equal(vfb_source_open_run(dir, &src), VFB_SUCCESS);
  vfb_bubble_opts o;
  vfb_bubble_opts_default(&o);
  char summary[600];
  snprintf(summary, sizeof summary, "%s/summary.txt", dir);
  vfb_analysis_output out = {dir, summary, -1, false, NAN, "bad"};
  assert_int_equal(vfb_analyze(src, &o, &out, NULL), VFB_EINVAL);
  vfb_source_close(src);
  assert_non_null(strstr(vfb_last_error(), "00000.vtk:1:"));
  assert_int_not_equal(access(summary, F_OK), 0); /* nothing written */
  /* A run folder with nothing in it. */
  assert_int_equal(vfb_source_open_run(tmp_path("nothing-here"), &src), VFB_EINVAL);
  /* An unreadable PNG: garbage, and a truncated real one. */
  dir = tmp_path("badpng");
  assert_int_equal(vfb_mkdir_p(dir), VFB_SUCCESS);
  snprintf(p, sizeof p, "%s/a.png", dir);
  fp = fopen(p, "w");
  fprintf(fp, "this is no PNG\n");
  fclose(fp);
  assert_int_equal(vfb_source_open_png(dir, 50, 1e-4, true, &src), VFB_SUCCESS);
  assert_int_equal(vfb_source_read(src, 0, &f), VFB_EINVAL);
  assert_non_null(strstr(vfb_last_error(), "a.png"));
  vfb_source_close(src);
  double img[20 * 10];
  for (int c = 0; c < 200; c++) img[c] = 0.5;
  write_png(p, 20, 10, 8, img);
  assert_int_equal(truncate(p, 40), 0);
  assert_int_equal(vfb_source_open_png(dir, 50, 1e-4, true, &src), VFB_SUCCESS);
  assert_int_equal(vfb_source_read(src, 0, &f), VFB_EINVAL);
  assert_non_null(strstr(vfb_last_error(), "unreadable PNG"));
  vfb_source_close(src);
  /* Frames of different sizes. */
  dir = tmp_path("sizes");
  assert_int_equal(vfb_mkdir_p(dir), VFB_SUCCESS);
  snprintf(p, sizeof p, "%s/f0.png", dir);
  write_png(p, 20, 10, 8, img);
  snprintf(p, sizeof p, "%s/f1.png", dir);
  write_png(p, 10, 20, 8, img);
  assert_int_equal(vfb_source_open_png(dir, 50, 1e-4, true, &src), VFB_SUCCESS);
  snprintf(summary, sizeof summary, "%s/out/summary.txt", dir);
  char od[600];
  snprintf(od, sizeof od, "%s/out", dir);
  vfb_analysis_output out2 = {od, summary, -1, false, NAN, "sizes"};
  assert_int_equal(vfb_analyze(src, &o, &out2, NULL), VFB_EINVAL);
  vfb_source_close(src);
  assert_non_null(strstr(vfb_last_error(), "frames of one size"));
  assert_int_not_equal(access(od, F_OK), 0);
  /* An empty folder. */
  dir = tmp_path("nopng");
  assert_int_equal(vfb_mkdir_p(dir), VFB_SUCCESS);
  assert_int_equal(vfb_source_open_png(dir, 50, 1e-4, true, &src), VFB_EINVAL);
  vfb_frame_free(&f);
}

static void test_segments(void **state) {
  (void)state;
  /* 10 frames, segments of 5: D_b = 1 mm in the first five, 3 mm after; the
   * segment averages are 1 and 3 mm: mean 2, sd sqrt(2) mm. nan frames are
   * left out of the averages. */
  vfb_frame_stats st[10];
  for (int k = 0; k < 10; k++) {
    st[k] = (vfb_frame_stats){.time = 0.02 * k,
                              .count = 1,
                              .d_b = k < 5 ? 1e-3 : 3e-3,
                              .sd_d_b = NAN,
                              .u_b = NAN,
                              .lambda_h = NAN,
                              .lambda_v = NAN,
                              .r = NAN,
                              .r_1t = NAN};
  }
  st[2].d_b = NAN;
  vfb_bubble_summary s;
  vfb_bubble_summarize(st, 10, 5, &s);
  assert_int_equal(s.segments, 2);
  assert_rel(s.d_b.mean, 2e-3, 1e-12);
  assert_rel(s.d_b.sd, sqrt(2) * 1e-3, 1e-12);
  assert_true(isnan(s.u_b.mean) && isnan(s.u_b.sd));
  /* Fewer frames than a segment: one segment, no sd. */
  vfb_bubble_summarize(st, 10, 1000, &s);
  assert_int_equal(s.segments, 1);
  assert_true(isnan(s.d_b.sd));
  /* Pearson: a map against itself 1, against its negative -1, constant nan. */
  double a[4] = {0, 1, 1, 0}, b[4] = {1, 0, 0, 1}, c[4] = {1, 1, 1, 1};
  assert_rel(vfb_map_correlation(a, a, 4), 1, 1e-12);
  assert_rel(vfb_map_correlation(a, b, 4), -1, 1e-12);
  assert_true(isnan(vfb_map_correlation(a, c, 4)));
}

/* ---- The same bed on every grid (the frozen definitions) ---- */

static const double grid_dx[3] = {0.004, 0.002, 0.001};

/* Analyse a grid-study bed of `pattern` at cell size dx with the defaults. */
static void grid_run(vfb_pattern pattern, double dx, vfb_bubble_summary *s) {
  vfb_synthetic_bed b;
  vfb_synthetic_grid(&b, dx, pattern);
  char name[64];
  snprintf(name, sizeof name, "grid-%s-%g", vfb_pattern_name(pattern), dx);
  const char *dir = tmp_path(name);
  assert_int_equal(vfb_synthetic_run(&b, 60, dir), VFB_SUCCESS);
  vfb_frame_source *src;
  assert_int_equal(vfb_source_open_run(dir, &src), VFB_SUCCESS);
  vfb_bubble_opts o;
  vfb_bubble_opts_default(&o);
  o.lag = 20;
  o.lag_1t = 10;
  assert_int_equal(vfb_analyze(src, &o, NULL, s), VFB_SUCCESS);
  vfb_source_close(src);
}

static double spread(const double v[3]) {
  double lo = fmin(v[0], fmin(v[1], v[2])), hi = fmax(v[0], fmax(v[1], v[2]));
  return hi / lo - 1;
}

/* The lattice (D 6 mm, lambda_H 16.7 mm, lambda_V 20 mm) area-averaged onto
 * 4, 2 and 1 mm cells: every bubble found on each grid, D_b, lambda_H,
 * lambda_V and u_b within 5 % of each other. */
static void test_grid_sampling_agreement(void **state) {
  (void)state;
  double d[3], lh[3], lv[3], ub[3], n[3];
  for (int g = 0; g < 3; g++) {
    vfb_bubble_summary s;
    grid_run(VFB_PATTERN_LATTICE, grid_dx[g], &s);
    d[g] = s.d_b.mean;
    lh[g] = s.lambda_h.mean;
    lv[g] = s.lambda_v.mean;
    ub[g] = s.u_b.mean;
    n[g] = s.count.mean;
    print_message("lattice at %g mm: %.2f bubbles/frame, D_b %.3f mm, lambda_H %.2f mm, "
                  "lambda_V %.2f mm, u_b %.4f m/s\n",
                  1e3 * grid_dx[g], n[g], 1e3 * d[g], 1e3 * lh[g], 1e3 * lv[g], ub[g]);
  }
  print_message("spread over 4, 2, 1 mm: D_b %.2f %%, lambda_H %.2f %%, lambda_V %.2f %%, u_b "
                "%.2f %%, count %.2f %%\n",
                100 * spread(d), 100 * spread(lh), 100 * spread(lv), 100 * spread(ub),
                100 * spread(n));
  for (int g = 0; g < 3; g++) assert_true(n[g] > 10);
  assert_true(spread(n) < 0.05);
  assert_true(spread(d) < 0.05);
  assert_true(spread(lh) < 0.05);
  assert_true(spread(lv) < 0.05);
  assert_true(spread(ub) < 0.05);
  /* The void-equivalent D of a void of eps_s 0.05 in an emulsion of 0.58:
   * 6 mm * sqrt(0.53 / 0.58). */
  assert_rel(d[0], 6e-3 * sqrt(0.53 / 0.58), 0.02);
  assert_rel(lh[2], 0.1 / 6, 0.02);
  assert_rel(lv[2], 0.02, 0.02);
  /* The former definitions in cells (eps_g > 0.8, 7.07 cells) find nothing
   * at 4 mm. */
  vfb_synthetic_bed b;
  vfb_synthetic_grid(&b, 0.004, VFB_PATTERN_LATTICE);
  vfb_frame f = {b.nx, b.nz, b.dx, b.dx, 0, 0, 0, malloc((size_t)b.nx * b.nz * sizeof(double))};
  assert_non_null(f.gas);
  vfb_synthetic_eps_s(&b, 0.3, f.gas);
  for (int c = 0; c < b.nx * b.nz; c++) f.gas[c] = 1 - f.gas[c];
  vfb_bubble_opts o;
  vfb_bubble_opts_default(&o);
  vfb_bubble_work w = {0};
  vfb_bubble_list l = {0};
  assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
  assert_true(l.n > 10);
  o.threshold = 0.8;
  o.min_diameter = 0;
  o.min_area = M_PI * 1.5 * 1.5;
  assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
  assert_int_equal(l.n, 0);
  vfb_bubble_list_free(&l);
  vfb_bubble_work_free(&w);
  vfb_frame_free(&f);
}

/* lattice -> lattice, columns -> columns, layers -> layers, random ->
 * irregular, on each of the three grids. */
static void test_structure_classification(void **state) {
  (void)state;
  const vfb_pattern pat[4] = {VFB_PATTERN_LATTICE, VFB_PATTERN_COLUMNS, VFB_PATTERN_LAYERS,
                              VFB_PATTERN_RANDOM};
  const char *expect[4] = {"lattice", "columns", "layers", "irregular"};
  for (int p = 0; p < 4; p++)
    for (int g = 0; g < 3; g++) {
      vfb_bubble_summary s;
      grid_run(pat[p], grid_dx[g], &s);
      const char *got = vfb_structure_classify(&s);
      print_message("%-8s at %g mm: r2c %+.3f r1c %+.3f index %+.3f compact %.3f -> %s\n",
                    vfb_pattern_name(pat[p]), 1e3 * grid_dx[g], s.r_c.mean, s.r_1t_c.mean,
                    s.lattice_index.mean, s.compact_fraction.mean, got);
      if (strcmp(got, expect[p]))
        fail_msg("%s bed at %g mm classified %s, expected %s", vfb_pattern_name(pat[p]), grid_dx[g],
                 got, expect[p]);
    }
}

/* A frame of the grid-study bed at time t (gas = 1 - eps_s). */
static vfb_frame grid_frame(const vfb_synthetic_bed *b, double t) {
  vfb_frame f = {b->nx, b->nz, b->dx, b->dx,
                 0,     0,     t,     malloc((size_t)b->nx * b->nz * sizeof(double))};
  assert_non_null(f.gas);
  vfb_synthetic_eps_s(b, t, f.gas);
  for (int c = 0; c < b->nx * b->nz; c++) f.gas[c] = 1 - f.gas[c];
  return f;
}

/* Discs are round and lenses (4 : 1) elongated past the compact bound on
 * every grid. */
static void test_compactness_disc_and_lens(void **state) {
  (void)state;
  for (int g = 0; g < 3; g++) {
    double e_max[2] = {0, 0}, e_min[2] = {INFINITY, INFINITY};
    for (int p = 0; p < 2; p++) {
      vfb_synthetic_bed b;
      vfb_synthetic_grid(&b, grid_dx[g], p ? VFB_PATTERN_LAYERS : VFB_PATTERN_LATTICE);
      vfb_bubble_opts o;
      vfb_bubble_opts_default(&o);
      vfb_bubble_work w = {0};
      vfb_bubble_list l = {0};
      for (int k = 0; k < 10; k++) {
        vfb_frame f = grid_frame(&b, 0.3 + 0.02 * k);
        assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
        assert_true(l.n > 0);
        for (int i = 0; i < l.n; i++) {
          e_max[p] = fmax(e_max[p], l.b[i].elongation);
          e_min[p] = fmin(e_min[p], l.b[i].elongation);
        }
        vfb_frame_free(&f);
      }
      vfb_bubble_list_free(&l);
      vfb_bubble_work_free(&w);
    }
    print_message("%g mm: disc elongation %.3f..%.3f, lens %.3f..%.3f (true 1 and 4)\n",
                  1e3 * grid_dx[g], e_min[0], e_max[0], e_min[1], e_max[1]);
    assert_true(e_max[0] < 1.5);
    assert_true(e_min[1] > VFB_COMPACT_ELONGATION); /* 4 mm: a 5 mm lens 1-2 cells tall */
    assert_true(e_max[1] < 5);
    if (grid_dx[g] <= 0.001) assert_true(e_min[1] > 3.5);
  }
  /* A single cell is round: its own moment dx^2/12 each way. */
  vfb_frame f = make_frame(20, 20, 1e-3, 0.4);
  for (int j = 10; j < 12; j++) f.gas[10 + 20 * j] = 1; /* but 1 x 2 cells: elongation 2 */
  f.gas[5 + 20 * 5] = 1;
  vfb_bubble_opts o;
  vfb_bubble_opts_default(&o);
  o.min_diameter = 0;
  vfb_bubble_work w = {0};
  vfb_bubble_list l = {0};
  assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
  assert_int_equal(l.n, 2);
  assert_abs(l.b[0].elongation, 1, 1e-9);
  assert_abs(l.b[1].elongation, 2, 1e-9);
  vfb_bubble_list_free(&l);
  vfb_bubble_work_free(&w);
  vfb_frame_free(&f);
}

/* The sd across x of a flat surface is 0; of a sinusoid of amplitude A, the
 * column averages' A sinc(pi dx / L) / sqrt(2). */
static void test_surface_roughness(void **state) {
  (void)state;
  for (int g = 0; g < 3; g++)
    for (int p = 0; p < 2; p++) {
      vfb_synthetic_bed b;
      vfb_synthetic_grid(&b, grid_dx[g], VFB_PATTERN_LATTICE);
      b.surface_amplitude = p ? 5e-3 : 0;
      vfb_frame f = grid_frame(&b, 0.3);
      vfb_bubble_opts o;
      vfb_bubble_opts_default(&o);
      vfb_bubble_work w = {0};
      vfb_bubble_list l = {0};
      assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
      double L = b.nx * b.dx, q = M_PI * b.dx / L;
      double expect = b.surface_amplitude * sin(q) / q / sqrt(2);
      print_message("%g mm, A = %g mm: roughness %.4f mm, analytic %.4f mm\n", 1e3 * b.dx,
                    1e3 * b.surface_amplitude, 1e3 * l.surface_sd, 1e3 * expect);
      if (p)
        assert_rel(l.surface_sd, expect, 0.02);
      else
        assert_abs(l.surface_sd, 0, 1e-6);
      vfb_bubble_list_free(&l);
      vfb_bubble_work_free(&w);
      vfb_frame_free(&f);
    }
  /* No surface (the bed fills the frame) or the cut off: nan. */
  vfb_frame f = make_frame(20, 20, 1e-3, 0.4);
  vfb_bubble_opts o;
  vfb_bubble_opts_default(&o);
  vfb_bubble_work w = {0};
  vfb_bubble_list l = {0};
  assert_int_equal(vfb_bubbles_detect(&f, &o, &w, &l), VFB_SUCCESS);
  assert_true(isnan(l.surface_sd));
  vfb_bubble_list_free(&l);
  vfb_bubble_work_free(&w);
  vfb_frame_free(&f);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_lattice_run_folder),
      cmocka_unit_test(test_lattice_png_8bit_light),
      cmocka_unit_test(test_lattice_png_16bit_dark),
      cmocka_unit_test(test_random_placement),
      cmocka_unit_test(test_periodic_straddle),
      cmocka_unit_test(test_connectivity_and_min_area),
      cmocka_unit_test(test_freeboard_and_region),
      cmocka_unit_test(test_tracking_split_and_merge),
      cmocka_unit_test(test_degenerate_frames),
      cmocka_unit_test(test_bad_inputs),
      cmocka_unit_test(test_segments),
      cmocka_unit_test(test_grid_sampling_agreement),
      cmocka_unit_test(test_structure_classification),
      cmocka_unit_test(test_compactness_disc_and_lens),
      cmocka_unit_test(test_surface_roughness),
  };
  return cmocka_run_group_tests(tests, setup_all, teardown_all);
}
