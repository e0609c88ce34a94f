/**
 * # The run folder
 *
 * `vfb run SCENE` writes everything into one folder (`--out`, default
 * `runs/<scene name>/`):
 *
 *     scene.resolved   every parameter, defaults included (parses as a scene)
 *     log.txt          what the solver said (the same lines as stderr)
 *     summary.txt      headline numbers, `key = value` one a line, SI units;
 *                      always `status` (ok | failed | interrupted), `reason`
 *                      when failed or interrupted,
 *                      and `wall_s`
 *     *.dat            gnuplot-readable tables (`#` header naming columns)
 *     *.gp, *.png      figures and the gnuplot scripts that made them
 *     fields/          VTK snapshots and fields/index.txt (stages with fields)
 *
 * The folder is created only after the scene, the stage's checks, a
 * restart's checkpoint and the output folder have passed (src/core/main.c),
 * so bad input writes nothing. The summary is written when the run closes
 * (by src/core/summary.h: a temporary renamed when complete), and also when
 * it fails: a failed run keeps what it had written. A write that failed
 * fails the run.
 */
#ifndef VFB_RUN_H
#define VFB_RUN_H

#include "core/scene.h"
#include "core/summary.h"

#include <stdio.h>

typedef struct vfb_run vfb_run;

/* Create (or reuse) `dir` and write scene.resolved; open log.txt. */
int vfb_run_open(const char *dir, const vfb_scene *sc, vfb_run **out);
/* The same for a run that resumes in its own folder: log.txt is appended to. */
int vfb_run_open_resume(const char *dir, const vfb_scene *sc, vfb_run **out);
/* Path of a file inside the run folder ("fields/x.vtk"); returns buf. */
const char *vfb_run_path(const vfb_run *run, const char *name, char *buf, size_t n);
const char *vfb_run_dir(const vfb_run *run);
/* Write a line to log.txt and to stderr (unless quiet). */
void vfb_run_log(vfb_run *run, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void vfb_run_set_quiet(vfb_run *run, int quiet);
/* Summary entries (kept in insertion order; setting a key again replaces it). */
void vfb_run_summary_num(vfb_run *run, const char *key, double value);
void vfb_run_summary_str(vfb_run *run, const char *key, const char *value);
/* Mark the run as failed with a reason (logged too). */
void vfb_run_fail(vfb_run *run, const char *reason);
/* Mark the run as interrupted (a signal; it can be resumed), with a reason. */
void vfb_run_interrupted(vfb_run *run, const char *reason);
/* Record a failed write of `path` (errno `err`): the first one makes the run
 * `status = failed` with the path and the reason when it closes. */
void vfb_run_write_error(vfb_run *run, const char *path, int err);
/* The first failed write as "cannot write 'PATH': reason", or NULL. */
const char *vfb_run_write_failed(const vfb_run *run);
/* fclose(f) with ferror: a failed write is recorded (when run is not NULL)
 * and VFB_EIO returned with the path and errno as the last error. */
int vfb_run_check_close(vfb_run *run, FILE *f, const char *path);
/* Write summary.txt (status, reason, wall_s and the entries; through a
 * temporary renamed when complete) and free. VFB_EIO when it or any
 * recorded write failed (the run's summary then says `status = failed`). */
int vfb_run_close(vfb_run *run);
/* Seconds since vfb_run_open. */
double vfb_run_elapsed(const vfb_run *run);

/* SIGINT and SIGTERM set a flag instead of killing the process (a second
 * one kills it): long runs test vfb_interrupted() after each step, write a
 * checkpoint and their summary, and stop with status `interrupted` (the
 * stage returns VFB_EINTR; `vfb run` exits with 130). A stage that checks
 * the flag installs the handler; `vfb run` installs it for every stage, and
 * each stage's loops test the flag (column1d's, the U_mf column's, dem's,
 * tfm2d's). */
void vfb_interrupt_install(void);
int vfb_interrupted(void);
/* The signal that set the flag (SIGINT when none): `vfb run` exits 128 + it. */
int vfb_interrupt_signal(void);

/* Wall clock [s] (monotonic). */
double vfb_wall_time(void);
/* The machine's physical memory [bytes]. */
double vfb_physical_memory(void);
/* mkdir -p. */
int vfb_mkdir_p(const char *dir);

/* summary.txt itself (its writer, vfb_summary_read) is src/core/summary.h. */

#endif
