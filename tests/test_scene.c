/**
 * # Tests of the scene parser
 *
 * Every class of bad input gives VFB_EINVAL and one message that starts with
 * the right FILE:LINE and says what is allowed; good input resolves includes,
 * overrides and defaults. (tests/cli.sh checks the same through the program:
 * exit status 2, nothing written.)
 */
#include "vfb_test.h"

#include "core/scene.h"
#include "core/stage.h"
#include "core/status.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static char dir[256];

static void write_file(const char *name, const char *text) {
  char path[512];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE *f = fopen(path, "w");
  assert_non_null(f);
  fputs(text, f);
  fclose(f);
}

static int load(const char *name, vfb_scene **sc) {
  char path[512];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  return vfb_scene_load(path, NULL, 0, sc);
}

/* The message starts with "<dir>/<file>:<line>: " and contains `what`. */
static void expect_error(const char *file, int line, const char *what) {
  char head[600];
  if (line > 0)
    snprintf(head, sizeof head, "%s/%s:%d: ", dir, file, line);
  else
    snprintf(head, sizeof head, "%s/%s: ", dir, file);
  const char *msg = vfb_last_error();
  if (strncmp(msg, head, strlen(head)) != 0)
    fail_msg("message '%s' does not start with '%s'", msg, head);
  if (!strstr(msg, what)) fail_msg("message '%s' does not say '%s'", msg, what);
  if (!strstr(msg, "allowed")) fail_msg("message '%s' does not say what is allowed", msg);
  if (strchr(msg, '\n')) fail_msg("message '%s' is more than one line", msg);
}

static void bad(const char *text, int line, const char *what) {
  vfb_scene *sc = NULL;
  write_file("bad.scene", text);
  assert_int_equal(load("bad.scene", &sc), VFB_EINVAL);
  assert_null(sc);
  expect_error("bad.scene", line, what);
}

static void test_defaults_and_getters(void **state) {
  (void)state;
  vfb_scene *sc = vfb_scene_defaults();
  assert_non_null(sc);
  assert_rel(vfb_scene_num(sc, "material.d_p"), 238e-6, 0);
  assert_rel(vfb_scene_num(sc, "friction.eps_s_max"), 0.63, 0);
  assert_true(vfb_scene_is(sc, "friction.model", "proposed"));
  assert_false(vfb_scene_given(sc, "material.d_p"));
  vfb_scene_free(sc);
}

static void test_good_scene_with_include(void **state) {
  (void)state;
  write_file("base.scene", "# base\n[material]\nd_p = 300e-6   # inline comment\nrho_p = 2600\n");
  write_file("child.scene", "include = base.scene\n\n[material]\nrho_p = 2400 ; other comment\n"
                            "[friction]\nmodel = schaeffer\n");
  vfb_scene *sc = NULL;
  assert_int_equal(load("child.scene", &sc), VFB_SUCCESS);
  assert_rel(vfb_scene_num(sc, "material.d_p"), 300e-6, 0); /* from the base */
  assert_rel(vfb_scene_num(sc, "material.rho_p"), 2400, 0); /* overridden by the child */
  assert_true(vfb_scene_is(sc, "friction.model", "schaeffer"));
  char o[600], want[600];
  snprintf(want, sizeof want, "%s/base.scene:3", dir);
  assert_string_equal(vfb_scene_origin(sc, "material.d_p", o, sizeof o), want);
  assert_string_equal(vfb_scene_name(sc), "child");
  assert_int_equal(vfb_scene_set(sc, "friction.delta=0.02", 1), VFB_SUCCESS);
  assert_rel(vfb_scene_num(sc, "friction.delta"), 0.02, 0);
  assert_string_equal(vfb_scene_origin(sc, "friction.delta", o, sizeof o), "--set:1");
  /* the resolved scene parses again to the same values */
  char path[512];
  snprintf(path, sizeof path, "%s/resolved.scene", dir);
  FILE *f = fopen(path, "w");
  vfb_scene_write(sc, f, NULL);
  fclose(f);
  vfb_scene *again = NULL;
  assert_int_equal(load("resolved.scene", &again), VFB_SUCCESS);
  assert_rel(vfb_scene_num(again, "friction.delta"), 0.02, 0);
  assert_rel(vfb_scene_num(again, "material.d_p"), 300e-6, 0);
  vfb_scene_free(again);
  vfb_scene_free(sc);
}

static void test_long_lines(void **state) {
  (void)state;
  /* a long comment after a value is fine (inih's own buffer holds 200 characters) */
  char text[2048] = "[closures]\ngamma_dot = 12.5   # ";
  for (int i = 0; i < 400; i++) strcat(text, i % 10 ? "x" : " ");
  strcat(text, "\ntheta = 2e-4 ; short\n");
  write_file("long.scene", text);
  vfb_scene *sc = NULL;
  assert_int_equal(load("long.scene", &sc), VFB_SUCCESS);
  assert_rel(vfb_scene_num(sc, "closures.gamma_dot"), 12.5, 0);
  assert_rel(vfb_scene_num(sc, "closures.theta"), 2e-4, 0);
  vfb_scene_free(sc);
  /* a value too long for a line is refused with its line number */
  char longval[1024] = "[run]\n\nname = ";
  for (int i = 0; i < 300; i++) strcat(longval, "n");
  strcat(longval, "\n");
  bad(longval, 3, "line longer than");
}

static void test_unknown_section_and_key(void **state) {
  (void)state;
  bad("[material]\nd_p = 1e-4\n[materials]\nrho_p = 1\n", 3, "unknown section [materials]");
  bad("[material]\n\nd_pp = 1e-4\n", 3, "unknown key 'd_pp' in [material]");
  bad("d_p = 1\n", 1, "outside any section");
}

static void test_malformed_numbers(void **state) {
  (void)state;
  bad("[material]\nd_p = 2.38e-4x\n", 2, "is not a finite number");
  bad("[material]\nd_p =\n", 2, "is not a finite number");
  bad("[material]\nd_p = nan\n", 2, "is not a finite number");
  bad("[material]\nd_p = 1e999\n", 2, "is not a finite number");
  bad("[closures]\npoints = 4.5\n", 2, "is not an integer");
  bad("[friction]\nmodel = coulomb\n", 2, "is not a known choice");
  bad("[output]\nfields = maybe\n", 2, "is not a boolean");
  bad("[material\nd_p = 1\n", 1, "cannot parse this line");
}

static void test_out_of_range(void **state) {
  (void)state;
  bad("[material]\nd_p = -1e-4\n", 2, "out of range");
  bad("[material]\nd_p = 0\n", 2, "out of range");
  bad("[friction]\neps_s_max = 1\n", 2, "out of range");
  bad("[friction]\neps_s_max = 1.2\n", 2, "out of range");
  bad("[material]\nrestitution = 0\n", 2, "out of range");
  bad("[material]\nrestitution = 1.01\n", 2, "out of range");
  bad("[friction]\ndelta = 0\n", 2, "out of range");
  bad("[friction]\ndelta = -0.01\n", 2, "out of range");
  bad("[material]\npoisson_ratio = 0.5\n", 2, "out of range");
  /* a cross-key constraint names the offending line */
  bad("[friction]\neps_s_max = 0.6\neps_s_minf = 0.595\n", 3, "eps_s_minf");
  /* restitution 1 is allowed */
  write_file("ok.scene", "[material]\nrestitution = 1\n");
  vfb_scene *sc = NULL;
  assert_int_equal(load("ok.scene", &sc), VFB_SUCCESS);
  vfb_scene_free(sc);
}

static void test_duplicates_and_includes(void **state) {
  (void)state;
  bad("[material]\nd_p = 1e-4\nrho_p = 2\n\nd_p = 2e-4\n", 5, "given twice");
  bad("[material]\nd_p = 1e-4\n[material]\nd_p = 2e-4\n", 4, "given twice");
  bad("include = missing.scene\n", 1, "cannot open included file");
  bad("[material]\ninclude = base.scene\n", 2, "include inside [material]");
  /* a cycle: a includes b includes a; reported at the include line in b */
  write_file("a.scene", "include = b.scene\n");
  write_file("b.scene", "# b\ninclude = a.scene\n");
  vfb_scene *sc = NULL;
  assert_int_equal(load("a.scene", &sc), VFB_EINVAL);
  expect_error("b.scene", 2, "include cycle");
  /* a self-include */
  write_file("self.scene", "\n\ninclude = self.scene\n");
  assert_int_equal(load("self.scene", &sc), VFB_EINVAL);
  expect_error("self.scene", 3, "include cycle");
  /* an error inside an included file names that file and line */
  write_file("badbase.scene", "[gas]\nrho_g = -1\n");
  write_file("top.scene", "include = badbase.scene\n");
  assert_int_equal(load("top.scene", &sc), VFB_EINVAL);
  expect_error("badbase.scene", 2, "out of range");
}

static void test_missing_file(void **state) {
  (void)state;
  vfb_scene *sc = NULL;
  assert_int_equal(load("does-not-exist.scene", &sc), VFB_EINVAL);
  expect_error("does-not-exist.scene", 0, "cannot open scene");
  if (getuid() != 0) { /* root reads everything */
    write_file("locked.scene", "[material]\n");
    char path[512];
    snprintf(path, sizeof path, "%s/locked.scene", dir);
    chmod(path, 0);
    assert_int_equal(load("locked.scene", &sc), VFB_EINVAL);
    expect_error("locked.scene", 0, "cannot open scene");
  }
}

static void test_set_overrides(void **state) {
  (void)state;
  write_file("s.scene", "[material]\nd_p = 1e-4\n");
  char path[512];
  snprintf(path, sizeof path, "%s/s.scene", dir);
  vfb_scene *sc = NULL;
  const char *sets1[] = {"friction.delta=0.02", "material.d_p=-3"};
  assert_int_equal(vfb_scene_load(path, sets1, 2, &sc), VFB_EINVAL);
  assert_true(!strncmp(vfb_last_error(), "--set:2: ", 9));
  assert_non_null(strstr(vfb_last_error(), "out of range"));
  const char *sets2[] = {"friction.nope=1"};
  assert_int_equal(vfb_scene_load(path, sets2, 1, &sc), VFB_EINVAL);
  assert_true(!strncmp(vfb_last_error(), "--set:1: unknown key", 20));
  const char *sets3[] = {"nonsense"};
  assert_int_equal(vfb_scene_load(path, sets3, 1, &sc), VFB_EINVAL);
  assert_true(!strncmp(vfb_last_error(), "--set:1: ", 9));
  const char *sets4[] = {"bogus.key=1"};
  assert_int_equal(vfb_scene_load(path, sets4, 1, &sc), VFB_EINVAL);
  assert_non_null(strstr(vfb_last_error(), "unknown section [bogus]"));
  const char *sets5[] = {"material.d_p=2e-4"};
  assert_int_equal(vfb_scene_load(path, sets5, 1, &sc), VFB_SUCCESS);
  assert_rel(vfb_scene_num(sc, "material.d_p"), 2e-4, 0);
  vfb_scene_free(sc);
}

static int setup(void **state) {
  (void)state;
  snprintf(dir, sizeof dir, "/tmp/vfb-test-scene-XXXXXX");
  return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state) {
  (void)state;
  char cmd[300];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  return system(cmd) == 0 ? 0 : -1;
}

/* The registry: [run] stage offers exactly the registered stages, in order;
 * each entry's sections are declared by some table; each stage has a check. */
static void test_registry(void **state) {
  (void)state;
  char names[256] = "";
  for (int i = 0; vfb_stage_registry[i]; i++) {
    const vfb_stage_entry *e = vfb_stage_registry[i];
    for (int k = 0; e->sections && e->sections[k]; k++) {
      bool declared = false;
      for (int t = 0; vfb_param_tables[t]; t++)
        for (const vfb_param_def *d = vfb_param_tables[t]->defs; d->section; d++)
          declared |= !strcmp(d->section, e->sections[k]);
      assert_true(declared);
    }
    if (!e->stage) continue;
    assert_non_null(e->check);
    assert_ptr_equal(vfb_stage_find(e->stage->name), e->stage);
    size_t len = strlen(names);
    snprintf(names + len, sizeof names - len, "%s%s", len ? "|" : "", e->stage->name);
  }
  assert_string_equal(vfb_param_find("run", "stage")->choices, names);
  assert_null(vfb_stage_find("nonesuch"));
}

/* The identity of a checkpoint: the physics, without what a restart may change. */
static void test_identity_keys(void **state) {
  (void)state;
  vfb_scene *sc = vfb_scene_defaults();
  char *id = vfb_scene_identity(sc);
  assert_non_null(id);
  static const char *const physics[] = {
      "run.stage = ", "friction.delta = ", "dem.dt = ", "column1d.cells = ", "tfm2d.", "flow.u = "};
  static const char *const restart[] = {"run.t_end = ",
                                        "output.",
                                        "closures.",
                                        "tfm2d.series_interval = ",
                                        "column1d.figures = ",
                                        "dem.threads = ",
                                        "column1d.average_from"};
  for (size_t k = 0; k < sizeof physics / sizeof physics[0]; k++)
    assert_non_null(strstr(id, physics[k]));
  for (size_t k = 0; k < sizeof restart / sizeof restart[0]; k++)
    assert_null(strstr(id, restart[k]));
  free(id);
  vfb_scene_free(sc);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_defaults_and_getters),
      cmocka_unit_test(test_good_scene_with_include),
      cmocka_unit_test(test_long_lines),
      cmocka_unit_test(test_unknown_section_and_key),
      cmocka_unit_test(test_malformed_numbers),
      cmocka_unit_test(test_out_of_range),
      cmocka_unit_test(test_duplicates_and_includes),
      cmocka_unit_test(test_missing_file),
      cmocka_unit_test(test_set_overrides),
      cmocka_unit_test(test_registry),
      cmocka_unit_test(test_identity_keys),
  };
  return cmocka_run_group_tests_name("scene", tests, setup, teardown);
}
