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
 *
 * ## The registry
 * Each folder above the core (closures, column1d, tfm2d, analysis, dem)
 * fills one `vfb_stage_entry`: its solver, its subcommands, the sections its
 * runs read and its `vfb check` printer. `vfb_stage_registry` lists them
 * (src/stages/registry.c, the one place that names every stage, with the
 * parameter tables in the order of scene.resolved); the core only iterates
 * it: `vfb run` and `vfb check` find the scene's stage there, `vfb --help`
 * lists the commands of every entry.
 */
#ifndef VFB_STAGE_H
#define VFB_STAGE_H

#include "core/run.h"
#include "core/scene.h"

#include <stdbool.h>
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

typedef struct {
  const char *name;            /* the folder: "tfm2d" */
  const vfb_stage *stage;      /* its `vfb run` solver, or NULL (commands only) */
  const vfb_command *commands; /* its subcommands ({NULL}-terminated), or NULL */
  /* The sections a run of the stage reads ({NULL}-terminated): what `vfb
   * check` lists (all sections with --all). */
  const char *const *sections;
  /* `vfb check`: the derived numbers, the physics switched on and the stage's
   * own lines (may be NULL). */
  void (*check)(const vfb_scene *sc, FILE *out);
  /* The bed lies in the [domain] box (bed.height <= domain.height is checked). */
  bool bed_in_domain;
} vfb_stage_entry;

/* Every entry, NULL-terminated (src/stages/registry.c). */
extern const vfb_stage_entry *const vfb_stage_registry[];

/* The entry whose stage `[run] stage` names (NULL if none). */
const vfb_stage_entry *vfb_stage_entry_find(const char *name);
/* The stage a scene names (NULL if none). */
const vfb_stage *vfb_stage_find(const char *name);
/* Does a run of the entry's stage read `section`? */
bool vfb_stage_reads(const vfb_stage_entry *e, const char *section);

/* Path of the running vfb program (for sweeps that spawn runs). */
extern const char *vfb_program_path;

#endif
