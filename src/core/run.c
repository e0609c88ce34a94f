#include "core/run.h"

#include "core/status.h"
#include "core/summary.h"

#include <signal.h>

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#define VFB_SUMMARY_MAX 128

struct vfb_run {
  char dir[PATH_MAX];
  FILE *log;
  int quiet;
  double t0;
  int failed; /* 1 failed, 2 interrupted */
  char reason[1024];
  char write_err[PATH_MAX + 128]; /* the first failed write: "path: errno text" */
  int n;
  char keys[VFB_SUMMARY_MAX][64];
  char vals[VFB_SUMMARY_MAX][128];
};

double vfb_wall_time(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double vfb_physical_memory(void) {
  long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGESIZE);
  return pages > 0 && size > 0 ? (double)pages * (double)size : 1e12;
}

int vfb_mkdir_p(const char *dir) {
  char tmp[PATH_MAX];
  snprintf(tmp, sizeof tmp, "%s", dir);
  for (char *p = tmp + 1; *p; p++) {
    if (*p != '/') continue;
    *p = 0;
    if (mkdir(tmp, 0777) != 0 && errno != EEXIST)
      VFB_ERROR(VFB_EIO, "cannot create folder '%s': %s", tmp, strerror(errno));
    *p = '/';
  }
  if (mkdir(tmp, 0777) != 0 && errno != EEXIST)
    VFB_ERROR(VFB_EIO, "cannot create folder '%s': %s", tmp, strerror(errno));
  return VFB_SUCCESS;
}

static int run_open(const char *dir, const vfb_scene *sc, const char *log_mode, vfb_run **out);

int vfb_run_open(const char *dir, const vfb_scene *sc, vfb_run **out) {
  return run_open(dir, sc, "w", out);
}

int vfb_run_open_resume(const char *dir, const vfb_scene *sc, vfb_run **out) {
  return run_open(dir, sc, "a", out);
}

static int run_open(const char *dir, const vfb_scene *sc, const char *log_mode, vfb_run **out) {
  *out = NULL;
  VFB_TRY(vfb_mkdir_p(dir));
  vfb_run *run = calloc(1, sizeof *run);
  if (!run) VFB_ERROR(VFB_ENOMEM, "out of memory");
  snprintf(run->dir, sizeof run->dir, "%s", dir);
  run->t0 = vfb_wall_time();
  char path[PATH_MAX + 64];
  if (sc) {
    vfb_run_path(run, "scene.resolved", path, sizeof path);
    FILE *f = fopen(path, "w");
    if (!f) {
      free(run);
      VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(errno));
    }
    vfb_scene_write(sc, f, NULL);
    int bad = ferror(f) ? (errno ? errno : EIO) : 0;
    if (fclose(f) != 0 && !bad) bad = errno;
    if (bad) {
      free(run);
      VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(bad ? bad : EIO));
    }
  }
  vfb_run_path(run, "log.txt", path, sizeof path);
  run->log = fopen(path, log_mode);
  if (!run->log) {
    free(run);
    VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(errno));
  }
  *out = run;
  return VFB_SUCCESS;
}

const char *vfb_run_path(const vfb_run *run, const char *name, char *buf, size_t n) {
  snprintf(buf, n, "%s/%s", run->dir, name);
  return buf;
}

const char *vfb_run_dir(const vfb_run *run) { return run->dir; }
void vfb_run_set_quiet(vfb_run *run, int quiet) { run->quiet = quiet; }
double vfb_run_elapsed(const vfb_run *run) { return vfb_wall_time() - run->t0; }

void vfb_run_log(vfb_run *run, const char *fmt, ...) {
  char line[4096];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(line, sizeof line, fmt, ap);
  va_end(ap);
  if (run->log && (fprintf(run->log, "%s\n", line) < 0 || fflush(run->log) != 0)) {
    char path[PATH_MAX + 64];
    vfb_run_write_error(run, vfb_run_path(run, "log.txt", path, sizeof path), errno);
  }
  if (!run->quiet) fprintf(stderr, "%s\n", line);
}

static void summary_put(vfb_run *run, const char *key, const char *value) {
  for (int i = 0; i < run->n; i++)
    if (!strcmp(run->keys[i], key)) {
      snprintf(run->vals[i], sizeof run->vals[i], "%s", value);
      return;
    }
  if (run->n >= VFB_SUMMARY_MAX) return;
  snprintf(run->keys[run->n], sizeof run->keys[0], "%s", key);
  snprintf(run->vals[run->n], sizeof run->vals[0], "%s", value);
  run->n++;
}

void vfb_run_summary_num(vfb_run *run, const char *key, double value) {
  char buf[64];
  if (isfinite(value))
    snprintf(buf, sizeof buf, "%.10g", value);
  else
    snprintf(buf, sizeof buf, "nan");
  summary_put(run, key, buf);
}

void vfb_run_summary_str(vfb_run *run, const char *key, const char *value) {
  summary_put(run, key, value);
}

void vfb_run_write_error(vfb_run *run, const char *path, int err) {
  if (run->write_err[0]) return;
  snprintf(run->write_err, sizeof run->write_err, "cannot write '%s': %s", path,
           strerror(err ? err : EIO));
}

const char *vfb_run_write_failed(const vfb_run *run) {
  return run->write_err[0] ? run->write_err : NULL;
}

int vfb_run_check_close(vfb_run *run, FILE *f, const char *path) {
  if (!f) return VFB_SUCCESS;
  int err = ferror(f) ? (errno ? errno : EIO) : 0;
  if (fclose(f) != 0 && !err) err = errno ? errno : EIO;
  if (!err) return VFB_SUCCESS;
  if (run) vfb_run_write_error(run, path, err);
  VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(err));
}

void vfb_run_fail(vfb_run *run, const char *reason) {
  if (run->failed && !strcmp(run->reason, reason)) return; /* said already */
  if (!run->failed) {
    snprintf(run->reason, sizeof run->reason, "%s", reason);
    run->failed = 1;
  }
  vfb_run_log(run, "run failed: %s", reason);
}

void vfb_run_interrupted(vfb_run *run, const char *reason) {
  if (run->failed != 2) { /* a failure that the signal caused is the interruption */
    snprintf(run->reason, sizeof run->reason, "%s", reason);
    run->failed = 2;
  }
  vfb_run_log(run, "run interrupted: %s", reason);
}

static volatile sig_atomic_t interrupt_flag = 0;

static void on_interrupt(int sig) {
  if (interrupt_flag) { /* the second signal: the default action */
    signal(sig, SIG_DFL);
    raise(sig);
    return;
  }
  interrupt_flag = sig;
}

int vfb_interrupt_signal(void) { return interrupt_flag ? (int)interrupt_flag : SIGINT; }

void vfb_interrupt_install(void) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
}

int vfb_interrupted(void) { return interrupt_flag != 0; }

int vfb_run_close(vfb_run *run) {
  if (!run) return VFB_SUCCESS;
  char path[PATH_MAX + 64];
  vfb_run_path(run, "summary.txt", path, sizeof path);
  if (run->log && fflush(run->log) != 0) {
    char lp[PATH_MAX + 64];
    vfb_run_write_error(run, vfb_run_path(run, "log.txt", lp, sizeof lp), errno);
  }
  /* a failed write fails the run: the summary says which file and why */
  if (run->write_err[0] && !run->failed) {
    snprintf(run->reason, sizeof run->reason, "%.1000s", run->write_err);
    run->failed = 1;
  }
  /* status, the reason of a failure, wall_s, then the stage's entries */
  const char *keys[VFB_SUMMARY_MAX + 3], *vals[VFB_SUMMARY_MAX + 3];
  char wall[32];
  int n = 0;
  keys[n] = "status";
  vals[n++] = run->failed == 2 ? "interrupted" : run->failed ? "failed" : "ok";
  if (run->failed) {
    for (char *p = run->reason; *p; p++)
      if (*p == '\n') *p = ' ';
    keys[n] = "reason";
    vals[n++] = run->reason;
  }
  snprintf(wall, sizeof wall, "%.6g", vfb_run_elapsed(run));
  keys[n] = "wall_s";
  vals[n++] = wall;
  for (int i = 0; i < run->n; i++) {
    keys[n] = run->keys[i];
    vals[n++] = run->vals[i];
  }
  int st = vfb_summary_write(path, keys, vals, n);
  if (!st && run->write_err[0]) {
    vfb_error_set("%s", run->write_err);
    st = VFB_EIO;
  }
  if (run->log) fclose(run->log);
  free(run);
  return st;
}
