/**
 * # Shared fixture of the tfm2d tests
 *
 * A narrow Table S4 bed (32 mm wide, 4 mm cells: 8 x 40) built from a scene
 * in memory; `sets` holds overrides "section.key=value" separated by ';'.
 * Included by tests/test_tfm2d*.c (one copy of the fixture, not three).
 */
#ifndef VFB_TFM2D_FIXTURE_H
#define VFB_TFM2D_FIXTURE_H

#include "vfb_test.h"

#include "core/scene.h"
#include "core/status.h"
#include "tfm2d/tfm2d.h"

#include <stdlib.h>
#include <string.h>

static vfb_tfm2d *make(const char *sets, vfb_tfm2d_params *Pout) {
  char text[4096];
  snprintf(text, sizeof text,
           "include = models/base/glass-238um.scene\n"
           "[run]\nstage = tfm2d\n"
           "[domain]\nwidth = 0.032\n"
           "[grid]\ndx = 0.004\n"
           "[flow]\nu_mf_model = value\nu_mf_value = 0.0423\n"
           "[friction]\nmodel = proposed\nzeta_min = 10\n");
  vfb_scene *sc = NULL;
  if (vfb_scene_load_string("test", text, &sc)) fail_msg("scene: %s", vfb_last_error());
  char buf[1024];
  snprintf(buf, sizeof buf, "%s", sets ? sets : "");
  int k = 1;
  for (char *tok = strtok(buf, ";"); tok; tok = strtok(NULL, ";"))
    if (vfb_scene_set(sc, tok, k++)) fail_msg("set %s: %s", tok, vfb_last_error());
  vfb_tfm2d_params P;
  if (vfb_tfm2d_params_from_scene(sc, &P)) fail_msg("params: %s", vfb_last_error());
  vfb_scene_free(sc);
  if (Pout) *Pout = P;
  vfb_tfm2d *S = vfb_tfm2d_create(&P);
  assert_non_null(S);
  return S;
}

#endif
