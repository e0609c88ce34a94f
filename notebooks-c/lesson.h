/**
 * # What the lessons share: loading a scene and running it
 *
 * Every lesson starts from a scene file of models/ (VFB_ROOT is the source
 * tree, set by the Makefile) with a few overrides, written as `vfb run
 * --set` takes them ("section.key=value"). A lesson cannot go on without its
 * scene, so these helpers print the library's message and end the program
 * (exit status 2) when a scene does not load; `lesson_run` runs a scene into
 * a folder as `vfb run` does and returns the stage's status.
 */
#ifndef VFB_LESSON_H
#define VFB_LESSON_H

#include "core/run.h"
#include "core/scene.h"
#include "core/stage.h"
#include "core/status.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The scene at `path` with the overrides sets[0..nset), reported as --set:1,
 * --set:2, ...; on an error the message goes to stderr and the lesson ends. */
static inline vfb_scene *lesson_scene(const char *path, const char *const *sets, int nset) {
  vfb_scene *sc = NULL;
  if (vfb_scene_load(path, sets, nset, &sc) != VFB_SUCCESS) {
    fprintf(stderr, "%s\n", vfb_last_error());
    exit(2);
  }
  return sc;
}

/* The same with the overrides in one string, separated by ';'
 * ("friction.model=proposed;grid.dx=0.004"; at most 32 of them). */
static inline vfb_scene *lesson_scene_sets(const char *path, const char *sets) {
  char buf[1024];
  const char *list[32];
  int n = 0;
  snprintf(buf, sizeof buf, "%s", sets ? sets : "");
  for (char *tok = strtok(buf, ";"); tok && n < 32; tok = strtok(NULL, ";")) list[n++] = tok;
  return lesson_scene(path, list, n);
}

/* Run the scene at `path` with the overrides into the folder `dir`, quietly,
 * by the stage its run.stage names, as `vfb run` does: the run's files, its
 * summary.txt and, on a failure, the message in the run's log. Returns the
 * stage's status (or the one of closing the run). */
static inline int lesson_run(const char *path, const char *const *sets, int nset, const char *dir) {
  vfb_scene *sc = lesson_scene(path, sets, nset);
  vfb_run *run = NULL;
  if (vfb_run_open(dir, sc, &run)) {
    fprintf(stderr, "%s\n", vfb_last_error());
    vfb_scene_free(sc);
    return 1;
  }
  vfb_run_set_quiet(run, 1);
  vfb_run_options options = {NULL, 1};
  const vfb_stage *stage = vfb_stage_find(vfb_scene_str(sc, "run.stage"));
  int st = stage ? stage->run(sc, run, &options) : 1;
  if (st) vfb_run_fail(run, vfb_last_error());
  int closed = vfb_run_close(run);
  vfb_scene_free(sc);
  return st ? st : closed;
}

#endif
