/**
 * # Stages and subcommands: how later stages plug in
 *
 * `vfb run SCENE` looks up the scene's `[run] stage` in `vfb_stages` and calls
 * its `run`, with the run folder already open (scene.resolved and log.txt
 * written). The stage logs through vfb_run_log, sets its summary keys with
 * vfb_run_summary_*, and returns a status; on failure it also calls
 * vfb_run_fail(run, reason) so that summary.txt says `status = failed`.
 *
 * A stage may add subcommands (`vfb tradeoff`, `vfb analyze`): each stage
 * folder defines `vfb_<stage>_commands`, a {NULL}-terminated array.
 */
#ifndef VFB_STAGE_H
#define VFB_STAGE_H

#include "core/run.h"
#include "core/scene.h"

#include <stdio.h>

typedef struct {
  const char *restart; /* --restart DIR, or NULL */
  int quiet;           /* no progress line, log only to log.txt */
} vfb_run_options;

typedef struct {
  const char *name; /* value of [run] stage */
  int (*run)(const vfb_scene *sc, vfb_run *run, const vfb_run_options *opt);
  /* Extra lines for `vfb check` (may be NULL). */
  void (*check)(const vfb_scene *sc, FILE *out);
  /* --restart DIR: check DIR's checkpoint against the scene (grid, identity,
   * size, checksum, fields, its time below run.t_end) before anything is
   * written; VFB_EINVAL with what differs. NULL: the stage has no checkpoints. */
  int (*restart_check)(const vfb_scene *sc, const char *dir);
  /* The bytes a run of the scene writes, estimated (NULL or 0: small). */
  double (*output_bytes)(const vfb_scene *sc);
} vfb_stage;

typedef struct {
  const char *name;                   /* "analyze" */
  const char *summary;                /* one line for `vfb --help` */
  int (*main)(int argc, char **argv); /* argv[0] is the command name; returns exit status */
} vfb_command;

extern const vfb_stage vfb_stage_closures, vfb_stage_column1d, vfb_stage_tfm2d, vfb_stage_dem;
extern const vfb_command vfb_column1d_commands[], vfb_tfm2d_commands[], vfb_analysis_commands[],
    vfb_dem_commands[];

/* The stage a scene names (NULL if none). */
const vfb_stage *vfb_stage_find(const char *name);

/* Path of the running vfb program (for sweeps that spawn runs). */
extern const char *vfb_program_path;

#endif
