/**
 * # The figure-script preamble (vfb_gp_open, src/core/output.c)
 *
 * Every figure of vfb is DIR/NAME.gp beside DIR/NAME.png. vfb_gp_open writes
 * the first lines of the script: the caller's comment, how to rerun it, the
 * pngcairo terminal with the size and `set output 'NAME.png'`. Here the lines
 * are read back one by one; gnuplot (when installed) must then draw a PNG of
 * exactly the asked size; a folder that does not exist or a size of zero
 * gives NULL and a message naming the script.
 */
#include "vfb_test.h"

#include "core/output.h"
#include "core/status.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char tmp_dir[] = "/tmp/vfb-test-gp.XXXXXX";

static int setup(void **state) {
  (void)state;
  return mkdtemp(tmp_dir) ? 0 : -1;
}

static int teardown(void **state) {
  (void)state;
  const char *names[] = {"fig.gp", "fig.png", "plain.gp", "enh.gp", "drawn.gp", "drawn.png"};
  char p[4200];
  for (size_t k = 0; k < sizeof names / sizeof names[0]; k++) {
    snprintf(p, sizeof p, "%s/%s", tmp_dir, names[k]);
    unlink(p);
  }
  return rmdir(tmp_dir);
}

/* Read DIR/NAME into lines[] (newline stripped); the count of lines. */
static int read_lines(const char *name, char lines[][256], int max) {
  char p[4200];
  snprintf(p, sizeof p, "%s/%s", tmp_dir, name);
  FILE *f = fopen(p, "r");
  assert_non_null(f);
  int n = 0;
  while (n < max && fgets(lines[n], 256, f)) {
    lines[n][strcspn(lines[n], "\n")] = 0;
    n++;
  }
  fclose(f);
  return n;
}

/* Comment lines (formatted, one "# " each), the rerun line, the terminal with
 * the size and the options as given, the output name; then the caller's plot. */
static void test_preamble_lines(void **state) {
  (void)state;
  FILE *f =
      vfb_gp_open(tmp_dir, "fig", 640, 480, "font ',11'", "a figure of %d curves\nby a test", 3);
  assert_non_null(f);
  fprintf(f, "plot x\n");
  assert_int_equal(fclose(f), 0);
  char l[16][256];
  int n = read_lines("fig.gp", l, 16);
  assert_int_equal(n, 6);
  assert_string_equal(l[0], "# a figure of 3 curves");
  assert_string_equal(l[1], "# by a test");
  assert_string_equal(l[2], "# edit and rerun in this folder: gnuplot fig.gp (draws fig.png)");
  assert_string_equal(l[3], "set terminal pngcairo size 640,480 font ',11'");
  assert_string_equal(l[4], "set output 'fig.png'");
  assert_string_equal(l[5], "plot x");
}

/* No options: gnuplot's default font, no trailing blank; `enhanced` passes. */
static void test_terminal_options(void **state) {
  (void)state;
  FILE *f = vfb_gp_open(tmp_dir, "plain", 700, 420, NULL, "default font");
  assert_non_null(f);
  fclose(f);
  f = vfb_gp_open(tmp_dir, "enh", 900, 650, "enhanced font 'Sans,12'", "enhanced text");
  assert_non_null(f);
  fclose(f);
  char l[8][256];
  assert_int_equal(read_lines("plain.gp", l, 8), 4);
  assert_string_equal(l[2], "set terminal pngcairo size 700,420");
  assert_string_equal(l[3], "set output 'plain.png'");
  assert_int_equal(read_lines("enh.gp", l, 8), 4);
  assert_string_equal(l[2], "set terminal pngcairo size 900,650 enhanced font 'Sans,12'");
  assert_string_equal(l[3], "set output 'enh.png'");
}

/* gnuplot runs the script in DIR and draws DIR/NAME.png of the asked size
 * (the PNG header: width and height, big-endian, at bytes 16 and 20). */
static void test_gnuplot_draws_size(void **state) {
  (void)state;
  if (!vfb_gnuplot_available()) skip();
  FILE *f = vfb_gp_open(tmp_dir, "drawn", 321, 123, "font ',9'", "drawn by the test");
  assert_non_null(f);
  fprintf(f, "unset key\nplot x\n");
  fclose(f);
  assert_int_equal(vfb_gnuplot(tmp_dir, "drawn.gp"), VFB_SUCCESS);
  char p[4200];
  snprintf(p, sizeof p, "%s/drawn.png", tmp_dir);
  FILE *png = fopen(p, "rb");
  assert_non_null(png);
  unsigned char h[24];
  assert_int_equal(fread(h, 1, sizeof h, png), sizeof h);
  fclose(png);
  assert_memory_equal(h + 12, "IHDR", 4);
  unsigned w = (unsigned)h[16] << 24 | (unsigned)h[17] << 16 | (unsigned)h[18] << 8 | h[19];
  unsigned ht = (unsigned)h[20] << 24 | (unsigned)h[21] << 16 | (unsigned)h[22] << 8 | h[23];
  assert_int_equal(w, 321);
  assert_int_equal(ht, 123);
}

/* A folder that does not exist: NULL, and the message names the script. */
static void test_missing_folder(void **state) {
  (void)state;
  char dir[4200];
  snprintf(dir, sizeof dir, "%s/no-such-folder", tmp_dir);
  vfb_error_set("%s", "");
  FILE *f = vfb_gp_open(dir, "fig", 640, 480, NULL, "never written");
  assert_null(f);
  const char *msg = vfb_last_error();
  assert_non_null(strstr(msg, "cannot write"));
  assert_non_null(strstr(msg, "no-such-folder/fig.gp"));
  assert_int_equal(access(dir, F_OK), -1); /* nothing created */
}

/* A size of zero pixels is refused before anything is written. */
static void test_bad_size(void **state) {
  (void)state;
  vfb_error_set("%s", "");
  assert_null(vfb_gp_open(tmp_dir, "zero", 0, 480, NULL, "zero width"));
  assert_non_null(strstr(vfb_last_error(), "allowed"));
  char p[4200];
  snprintf(p, sizeof p, "%s/zero.gp", tmp_dir);
  assert_int_equal(access(p, F_OK), -1);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_preamble_lines),     cmocka_unit_test(test_terminal_options),
      cmocka_unit_test(test_gnuplot_draws_size), cmocka_unit_test(test_missing_folder),
      cmocka_unit_test(test_bad_size),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}
