/**
 * # vfb: the command-line program
 *
 * Subcommands in the style of git: `vfb COMMAND [options]`, each with
 * `--help`. A wrong command or option prints usage and exits 2; bad input
 * (a scene, a value) prints one line `FILE:LINE: what; allowed` and exits 2;
 * a failed run exits 1.
 */
#include "core/cli.h"
#include "core/fpe.h"
#include "core/output.h"
#include "core/run.h"
#include "core/scene.h"
#include "core/stage.h"
#include "core/status.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <ftw.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#define EXIT_USAGE VFB_EXIT_USAGE
#define MAX_SETS   VFB_CLI_MAX_SETS

/* ------------------------------------------------------------------ */
/* Run folders                                                         */

/* -1 not a folder, 0 absent, 1 an empty folder, 2 a folder with entries. */
static int dir_state(const char *dir) {
  struct stat sb;
  if (stat(dir, &sb) != 0) return errno == ENOENT ? 0 : -1;
  if (!S_ISDIR(sb.st_mode)) return -1;
  DIR *d = opendir(dir);
  if (!d) return -1;
  int st = 1;
  const struct dirent *e;
  while ((e = readdir(d)))
    if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) {
      st = 2;
      break;
    }
  closedir(d);
  return st;
}

/* The same folder (after symbolic links, ./ and a trailing /)? */
static bool same_dir(const char *a, const char *b) {
  char ra[PATH_MAX], rb[PATH_MAX];
  if (realpath(a, ra) && realpath(b, rb)) return !strcmp(ra, rb);
  return !strcmp(a, b);
}

/* A folder that vfb run or sweep wrote (scene.resolved, summary.txt,
 * log.txt or sweep.dat). */
static bool is_run_folder(const char *dir) {
  static const char *const marks[] = {"scene.resolved", "summary.txt", "log.txt", "sweep.dat"};
  for (int k = 0; k < 4; k++) {
    char p[PATH_MAX + 32];
    snprintf(p, sizeof p, "%s/%s", dir, marks[k]);
    if (access(p, F_OK) == 0) return true;
  }
  return false;
}

static int remove_entry(const char *path, const struct stat *sb, int flag, struct FTW *ftw) {
  (void)sb;
  (void)flag;
  if (ftw->level == 0) return 0; /* the folder itself stays */
  if (remove(path) != 0) {
    vfb_error_set("cannot remove '%s': %s", path, strerror(errno));
    return -1;
  }
  return 0;
}

/* Empty a run folder (--force): its old outputs go before the new run writes. */
static int clear_run_folder(const char *dir) {
  if (nftw(dir, remove_entry, 16, FTW_DEPTH | FTW_PHYS) != 0) {
    if (!vfb_last_error()[0]) vfb_error_set("cannot clear '%s': %s", dir, strerror(errno));
    return VFB_EIO;
  }
  return VFB_SUCCESS;
}

/* Bytes free for an unprivileged user where dir is (or would be created). */
static double disk_free(const char *dir) {
  char p[PATH_MAX];
  snprintf(p, sizeof p, "%s", dir);
  for (;;) {
    struct statvfs sv;
    if (statvfs(p[0] ? p : ".", &sv) == 0) return (double)sv.f_bavail * (double)sv.f_frsize;
    char *slash = strrchr(p, '/');
    if (!slash) {
      if (!p[0]) return INFINITY;
      p[0] = 0;
    } else if (slash == p) {
      p[1] = 0;
      if (statvfs(p, &sv) == 0) return (double)sv.f_bavail * (double)sv.f_frsize;
      return INFINITY;
    } else {
      *slash = 0;
    }
  }
}

/* The folder a command writes into: refused (exit 2, nothing written) when it
 * is a file, or holds an earlier run and --force is not given; with --force
 * the old run is cleared (call only after every other check has passed). */
static int check_out_folder(const char *dir, int force, const char *what) {
  int ds = dir_state(dir);
  if (ds < 0) {
    fprintf(stderr, "vfb: %s '%s' is not a folder that can be written; allowed: a folder\n", what,
            dir);
    return EXIT_USAGE;
  }
  if (ds == 2 && !force) {
    fprintf(stderr,
            "vfb: %s '%s' is not empty (an earlier run?); allowed: another folder, or --force to "
            "clear it and run again\n",
            what, dir);
    return EXIT_USAGE;
  }
  if (ds == 2 && !is_run_folder(dir)) {
    fprintf(
        stderr,
        "vfb: %s '%s' is not empty and not a vfb run folder (no scene.resolved, "
        "summary.txt, log.txt or sweep.dat); allowed: an empty or new folder (--force clears only "
        "run folders)\n",
        what, dir);
    return EXIT_USAGE;
  }
  return 0;
}

/* ------------------------------------------------------------------ */
/* vfb check                                                           */

static const char usage_check[] =
    "usage: vfb check SCENE [--set section.key=value]... [--all]\n"
    "  Parse and validate SCENE; print the resolved parameters of the sections that the\n"
    "  scene's [run] stage reads (defaults included, with units), the derived numbers\n"
    "  (U_mf, Gamma, Ar, tau_p, ...) and which physics the scene switches on.\n"
    "  --all prints every section, those of the other stages too.\n"
    "  Exit 0 if valid, 2 with FILE:LINE: message if not.\n";

static int cmd_check(int argc, char **argv) {
  vfb_cli_opts o;
  int st = vfb_cli_parse(argc, argv, "sa", &o, usage_check);
  if (st) return st;
  if (o.help) {
    fputs(usage_check, stdout);
    return 0;
  }
  if ((st = vfb_cli_need_scene(&o, usage_check))) return st;
  vfb_scene *sc;
  if ((st = vfb_cli_load_scene(&o, &sc))) return st;
  printf("scene %s (%s): valid\n\n", vfb_scene_name(sc), vfb_scene_path(sc));
  const vfb_stage_entry *stage = vfb_stage_entry_find(vfb_scene_str(sc, "run.stage"));
  vfb_scene_print_sections(sc, stdout, o.all || !stage ? NULL : stage->sections);
  if (stage && stage->check) stage->check(sc, stdout);
  vfb_scene_free(sc);
  return 0;
}

/* ------------------------------------------------------------------ */
/* vfb run                                                             */

static const char usage_run_fmt[] =
    "usage: vfb run SCENE [--set section.key=value]... [--out DIR] [--restart DIR] [--force]\n"
    "               [--quiet]\n"
    "  Run a scene with the solver its [run] stage names (%s).\n"
    "  Writes DIR (default runs/<scene name>/): scene.resolved, log.txt, tables, figures\n"
    "  and summary.txt (status, wall_s and the stage's headline numbers).\n"
    "  A DIR that is not empty is refused unless --force, which clears the old run first.\n"
    "  --restart DIR resumes from the last checkpoint in DIR (stages with checkpoints),\n"
    "  into DIR itself unless --out names another folder.\n"
    "  Every check (the scene, the stage's, the checkpoint, the disk space) passes before\n"
    "  anything is written. SIGINT/SIGTERM stop with status = interrupted (exit 130/143).\n";

/* The usage of vfb run, with the stages of the registry. */
static const char *usage_run_text(void) {
  static char text[sizeof usage_run_fmt + 256];
  char names[256] = "";
  for (int i = 0; vfb_stage_registry[i]; i++) {
    const vfb_stage *s = vfb_stage_registry[i]->stage;
    size_t len = strlen(names);
    if (s) snprintf(names + len, sizeof names - len, "%s%s", len ? ", " : "", s->name);
  }
  snprintf(text, sizeof text, usage_run_fmt, names);
  return text;
}

static int cmd_run(int argc, char **argv) {
  const char *usage_run = usage_run_text();
  vfb_cli_opts o;
  int st = vfb_cli_parse(argc, argv, "sorqf", &o, usage_run);
  if (st) return st;
  if (o.help) {
    fputs(usage_run, stdout);
    return 0;
  }
  if ((st = vfb_cli_need_scene(&o, usage_run))) return st;
  vfb_scene *sc;
  if ((st = vfb_cli_load_scene(&o, &sc))) return st;
  const vfb_stage *stage = vfb_stage_find(vfb_scene_str(sc, "run.stage"));
  if (!stage) {
    fprintf(stderr, "vfb: stage '%s' is not available\n", vfb_scene_str(sc, "run.stage"));
    vfb_scene_free(sc);
    return EXIT_USAGE;
  }
  if (o.restart) {
    /* the checkpoint is checked before any folder is touched */
    if (dir_state(o.restart) < 1) {
      fprintf(stderr,
              "vfb: --restart '%s': no such run folder; allowed: the folder of an earlier run "
              "with a checkpoint\n",
              o.restart);
      vfb_scene_free(sc);
      return EXIT_USAGE;
    }
    if (!stage->restart_check) {
      char with[256] = "";
      for (int i = 0, n = 0; vfb_stage_registry[i]; i++) {
        const vfb_stage *s = vfb_stage_registry[i]->stage;
        if (!s || !s->restart_check) continue;
        size_t len = strlen(with);
        snprintf(with + len, sizeof with - len, "%s%s", n++ ? ", " : "", s->name);
      }
      fprintf(stderr,
              "vfb: --restart: the %s stage has no checkpoints; allowed: --restart with a stage "
              "that has them (%s)\n",
              stage->name, with);
      vfb_scene_free(sc);
      return EXIT_USAGE;
    }
    if ((st = stage->restart_check(sc, o.restart))) {
      fprintf(stderr, "%s\n", vfb_last_error());
      vfb_scene_free(sc);
      return st == VFB_EINVAL ? EXIT_USAGE : 1;
    }
  }
  char dir[PATH_MAX];
  if (o.out)
    snprintf(dir, sizeof dir, "%s", o.out);
  else if (o.restart)
    snprintf(dir, sizeof dir, "%s", o.restart);
  else
    snprintf(dir, sizeof dir, "runs/%s", vfb_scene_name(sc));
  bool resume_here = o.restart && same_dir(dir, o.restart);
  /* the same spelling as --restart: stages compare the paths of their files */
  if (resume_here) snprintf(dir, sizeof dir, "%s", o.restart);
  if (!resume_here && (st = check_out_folder(dir, o.force, "output folder"))) {
    vfb_scene_free(sc);
    return st;
  }
  double need = stage->output_bytes ? stage->output_bytes(sc) : 0, avail = disk_free(dir);
  if (need > avail) {
    fprintf(stderr,
            "vfb: the run would write about %.3g GB into '%s', where %.3g GB are free; "
            "allowed: fewer snapshots (a longer output.interval, output.fields = false), a "
            "shorter run.t_end or another --out\n",
            need / 1e9, dir, avail / 1e9);
    vfb_scene_free(sc);
    return EXIT_USAGE;
  }
  if (!resume_here && o.force && dir_state(dir) == 2 && clear_run_folder(dir)) {
    vfb_error_print();
    vfb_scene_free(sc);
    return 1;
  }
  vfb_run *run;
  if ((resume_here ? vfb_run_open_resume(dir, sc, &run) : vfb_run_open(dir, sc, &run)) !=
      VFB_SUCCESS) {
    vfb_error_print();
    vfb_scene_free(sc);
    return 1;
  }
  vfb_run_set_quiet(run, o.quiet);
  vfb_interrupt_install(); /* every stage stops at SIGINT/SIGTERM with a record */
  vfb_run_log(run, "vfb run %s: stage %s, output in %s", vfb_scene_path(sc), stage->name, dir);
  vfb_run_options ro = {o.restart, o.quiet};
  st = stage->run(sc, run, &ro);
  if (st != VFB_EINTR && vfb_interrupted()) {
    /* a stage that stopped for the signal without its own record */
    vfb_run_interrupted(run, "interrupted by a signal");
    st = VFB_EINTR;
  }
  vfb_run_summary_str(run, "stage", stage->name);
  if (st && st != VFB_EINTR)
    vfb_run_fail(run, vfb_last_error()[0] ? vfb_last_error() : "the solver failed");
  if (!st && vfb_run_write_failed(run)) { /* a write that failed fails the run */
    vfb_run_fail(run, vfb_run_write_failed(run));
    st = VFB_EIO;
  }
  vfb_run_log(run, "%s in %.3g s wall; summary in %s/summary.txt",
              st == VFB_EINTR ? "interrupted"
              : st            ? "failed"
                              : "finished",
              vfb_run_elapsed(run), dir);
  int cst = vfb_run_close(run);
  vfb_scene_free(sc);
  if (cst) vfb_error_print();
  if (st == VFB_EINTR) return 128 + vfb_interrupt_signal(); /* as a shell reports the signal */
  return st ? (st == VFB_EINVAL ? EXIT_USAGE : 1) : (cst ? 1 : 0);
}

/* ------------------------------------------------------------------ */
/* vfb sweep                                                           */

static const char usage_sweep[] =
    "usage: vfb sweep SCENE --vary section.key=v1,v2,... [--vary ...] [--set k=v]...\n"
    "                 [--jobs N] [--out DIR] [--force]\n"
    "  Run every combination of the varied values (N at a time, default: the number of\n"
    "  cores) as `vfb run`, each into DIR/run-NNN/, and tabulate each run's summary keys\n"
    "  against the varied values in DIR/sweep.dat, with DIR/sweep.gp and sweep.png.\n"
    "  With N > 1 each run gets OMP_NUM_THREADS=1 unless the environment sets it.\n"
    "  DIR defaults to runs/<scene name>-sweep/. Every combination is validated (the stage\n"
    "  checks included) before the first run; a DIR that is not empty needs --force.\n";

typedef struct {
  char key[128];
  char *vals[256];
  int n;
} vary_axis;

static int split_vary(const char *spec, vary_axis *ax) {
  const char *eq = strchr(spec, '=');
  if (!eq || eq == spec || !strchr(spec, '.') || strchr(spec, '.') > eq) return -1;
  snprintf(ax->key, sizeof ax->key, "%.*s", (int)(eq - spec), spec);
  ax->n = 0;
  const char *p = eq + 1;
  while (*p) {
    const char *comma = strchr(p, ',');
    size_t len = comma ? (size_t)(comma - p) : strlen(p);
    if (len == 0 || ax->n >= 256) return -1;
    ax->vals[ax->n] = strndup(p, len);
    ax->n++;
    if (!comma) break;
    p = comma + 1;
    if (!*p) return -1;
  }
  return ax->n > 0 ? 0 : -1;
}

/* A sweep: its command line, the varied axes, every combination's --set
 * overrides (combination c, axis a: combo_sets[c * nvary + a]), the folder. */
typedef struct {
  vfb_cli_opts o;
  vary_axis ax[VFB_CLI_MAX_VARY];
  long ncombo;
  char **combo_sets;
  size_t nslots;
  vfb_scene *base; /* the first combination's scene */
  char dir[PATH_MAX];
  int jobs;
} sweep_plan;

/* The --vary axes: each section.key=v1,v2,... once; at most 10000 runs. */
static int sweep_parse_axes(sweep_plan *p) {
  p->ncombo = 1;
  for (int a = 0; a < p->o.nvary; a++) {
    if (split_vary(p->o.varies[a], &p->ax[a])) {
      fprintf(stderr, "vfb: --vary '%s': allowed: section.key=v1,v2,...\n%s", p->o.varies[a],
              usage_sweep);
      return EXIT_USAGE;
    }
    for (int b = 0; b < a; b++)
      if (!strcmp(p->ax[b].key, p->ax[a].key)) {
        fprintf(stderr, "vfb: --vary %s is given twice; allowed: each key in one --vary\n",
                p->ax[a].key);
        return EXIT_USAGE;
      }
    p->ncombo *= p->ax[a].n;
    if (p->ncombo > 10000) {
      fprintf(stderr, "vfb: sweep of more than 10000 runs refused; allowed: fewer combinations\n");
      return EXIT_USAGE;
    }
  }
  if (p->ncombo < 1 || p->o.nvary < 1 || p->o.nvary > VFB_CLI_MAX_VARY) return EXIT_USAGE;
  return 0;
}

/* Every combination's overrides, each validated as a scene (the stage checks
 * included) before anything is written; the first one's scene is kept. */
static int sweep_validate_combinations(sweep_plan *p) {
  const vfb_cli_opts *o = &p->o;
  p->nslots = (size_t)p->ncombo * (size_t)o->nvary;
  p->combo_sets = calloc(p->nslots, sizeof *p->combo_sets);
  if (!p->combo_sets) return 1;
  for (long c = 0; c < p->ncombo; c++) {
    long rem = c;
    const char *sets[MAX_SETS + VFB_CLI_MAX_VARY];
    int ns = 0;
    for (int i = 0; i < o->nset; i++) sets[ns++] = o->sets[i];
    for (int a = o->nvary - 1; a >= 0; a--) {
      int idx = (int)(rem % p->ax[a].n);
      rem /= p->ax[a].n;
      char buf[512];
      snprintf(buf, sizeof buf, "%s=%s", p->ax[a].key, p->ax[a].vals[idx]);
      p->combo_sets[c * o->nvary + a] = strdup(buf); /* NOLINT: freed by sweep_free */
    }
    for (int a = 0; a < o->nvary; a++) sets[ns++] = p->combo_sets[c * o->nvary + a];
    vfb_scene *sc;
    int st = vfb_scene_load(o->scene, sets, ns, &sc);
    if (st) {
      fprintf(stderr, "vfb sweep: combination %ld (", c);
      for (int a = 0; a < o->nvary; a++)
        fprintf(stderr, "%s%s", a ? ", " : "", p->combo_sets[c * o->nvary + a]);
      fprintf(stderr, "): %s\n", vfb_last_error());
      return st == VFB_EINVAL ? EXIT_USAGE : 1;
    }
    if (c == 0)
      p->base = sc;
    else
      vfb_scene_free(sc);
  }
  return 0;
}

/* The sweep folder: refused when it holds something else, cleared with
 * --force, created. */
static int sweep_prepare_folder(sweep_plan *p) {
  if (p->o.out)
    snprintf(p->dir, sizeof p->dir, "%s", p->o.out);
  else
    snprintf(p->dir, sizeof p->dir, "runs/%s-sweep", vfb_scene_name(p->base));
  int rc = check_out_folder(p->dir, p->o.force, "sweep folder");
  if (rc) return rc;
  if ((p->o.force && dir_state(p->dir) == 2 && clear_run_folder(p->dir)) || vfb_mkdir_p(p->dir)) {
    vfb_error_print();
    return 1;
  }
  return 0;
}

/* In the child: `vfb run` of combination c into DIR/run-NNN/, its stderr
 * into DIR/run-NNN.stderr. Does not return. */
static void sweep_exec_run(const sweep_plan *p, long c) {
  const vfb_cli_opts *o = &p->o;
  char out[PATH_MAX + 32], logp[PATH_MAX + 64];
  snprintf(out, sizeof out, "%s/run-%03ld", p->dir, c);
  char *args[2 * (MAX_SETS + VFB_CLI_MAX_VARY) + 8];
  int na = 0;
  args[na++] = (char *)vfb_program_path;
  args[na++] = (char *)"run";
  args[na++] = (char *)o->scene;
  for (int i = 0; i < o->nset; i++) {
    args[na++] = (char *)"--set";
    args[na++] = (char *)o->sets[i];
  }
  for (int a = 0; a < o->nvary; a++) {
    args[na++] = (char *)"--set";
    args[na++] = p->combo_sets[c * o->nvary + a];
  }
  args[na++] = (char *)"--out";
  args[na++] = out;
  args[na++] = (char *)"--quiet";
  args[na] = NULL;
  snprintf(logp, sizeof logp, "%s/run-%03ld.stderr", p->dir, c);
  /* N single-threaded runs on N cores; passive OpenMP waiting (spinning
     threads cost up to 7x on a loaded 2-core machine) unless the user says */
  if (p->jobs > 1) setenv("OMP_NUM_THREADS", "1", 0);
  setenv("OMP_WAIT_POLICY", "PASSIVE", 0);
  if (!freopen(logp, "w", stderr)) _exit(1);
  if (!freopen("/dev/null", "w", stdout)) _exit(1);
  execv(vfb_program_path, args);
  _exit(127);
}

/* Run every combination, `jobs` at a time, with a progress line; *failed
 * counts the runs that did not exit 0. 1 when a run cannot be started. */
static int sweep_run_all(const sweep_plan *p, double t0, long *failed) {
  long next = 0, running = 0, done = 0;
  *failed = 0;
  while (done < p->ncombo) {
    while (running < p->jobs && next < p->ncombo) {
      pid_t pid = fork();
      if (pid < 0) {
        perror("vfb: fork");
        return 1;
      }
      if (pid == 0) sweep_exec_run(p, next);
      next++;
      running++;
    }
    int status;
    pid_t w = wait(&status);
    if (w < 0) break;
    running--;
    done++;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) ++*failed;
    fprintf(stderr, "\r  %ld/%ld runs done (%ld failed), %.1f s", done, p->ncombo, *failed,
            vfb_wall_time() - t0);
  }
  fprintf(stderr, "\n");
  return 0;
}

#define SWEEP_MAX_KEYS 128

/* The numeric summary keys of the runs, in the order of the first run that
 * has them. */
static int sweep_collect_keys(const sweep_plan *p, char keys[SWEEP_MAX_KEYS][64]) {
  int nkeys = 0;
  for (long c = 0; c < p->ncombo; c++) {
    char path[PATH_MAX + 64], line[1024];
    snprintf(path, sizeof path, "%s/run-%03ld/summary.txt", p->dir, c);
    FILE *f = fopen(path, "r");
    if (!f) continue;
    while (fgets(line, sizeof line, f)) {
      char k[64], v[512];
      if (sscanf(line, "%63s = %511[^\n]", k, v) != 2) continue;
      char *end;
      strtod(v, &end);
      if (end == v && strcmp(v, "nan")) continue;
      int have = 0;
      for (int i = 0; i < nkeys; i++) have |= !strcmp(keys[i], k);
      if (!have && nkeys < SWEEP_MAX_KEYS) snprintf(keys[nkeys++], sizeof keys[0], "%s", k);
    }
    fclose(f);
  }
  return nkeys;
}

/* DIR/sweep.dat: one row per run, the varied values, ok and the keys. */
static int sweep_write_table(const sweep_plan *p, char keys[SWEEP_MAX_KEYS][64], int nkeys) {
  const vfb_cli_opts *o = &p->o;
  char path[PATH_MAX + 64];
  snprintf(path, sizeof path, "%s/sweep.dat", p->dir);
  FILE *f = fopen(path, "w");
  if (!f) {
    perror("vfb: sweep.dat");
    return 1;
  }
  fprintf(f, "# vfb sweep of %s: one row per run (run-NNN/), ok = 1 when status = ok\n", o->scene);
  fprintf(f, "# run");
  for (int a = 0; a < o->nvary; a++) fprintf(f, " %s", p->ax[a].key);
  fprintf(f, " ok");
  for (int i = 0; i < nkeys; i++) fprintf(f, " %s", keys[i]);
  fprintf(f, "\n");
  for (long c = 0; c < p->ncombo; c++) {
    char sp[PATH_MAX + 64], v[512];
    snprintf(sp, sizeof sp, "%s/run-%03ld/summary.txt", p->dir, c);
    fprintf(f, "%ld", c);
    for (int a = 0; a < o->nvary; a++)
      fprintf(f, " %s", strchr(p->combo_sets[c * o->nvary + a], '=') + 1);
    int ok = vfb_summary_read(sp, "status", v, sizeof v) == 0 && !strcmp(v, "ok");
    fprintf(f, " %d", ok);
    for (int i = 0; i < nkeys; i++) {
      if (vfb_summary_read(sp, keys[i], v, sizeof v) == 0)
        fprintf(f, " %s", v);
      else
        fprintf(f, " nan");
    }
    fprintf(f, "\n");
  }
  fclose(f);
  return 0;
}

/* DIR/sweep.gp and sweep.png: each numeric summary key (wall_s left out, 9
 * at most) against the first varied value. */
static void sweep_write_figure(const sweep_plan *p, char keys[SWEEP_MAX_KEYS][64], int nkeys) {
  int npanel = 0, first = 2 + p->o.nvary + 1; /* first summary column (1-based) */
  for (int i = 0; i < nkeys && npanel < 9; i++)
    if (strcmp(keys[i], "wall_s")) npanel++;
  int cols = npanel > 4 ? 3 : npanel > 1 ? 2 : 1, rows = (npanel + cols - 1) / cols;
  FILE *f =
      vfb_gp_open(p->dir, "sweep", 420 * cols + 40, 320 * rows + 40, "enhanced font 'Sans,10'",
                  "summary keys of each run against %s (vfb sweep)", p->ax[0].key);
  if (!f) return;
  fprintf(f, "set datafile missing 'nan'\n");
  fprintf(f, "set multiplot layout %d,%d title 'vfb sweep: %s'\n", rows > 0 ? rows : 1, cols,
          p->o.scene);
  for (int i = 0, k = 0; i < nkeys && k < npanel; i++) {
    if (!strcmp(keys[i], "wall_s")) continue;
    fprintf(f, "set xlabel '%s' noenhanced\nset ylabel '%s' noenhanced\n", p->ax[0].key, keys[i]);
    fprintf(f, "plot 'sweep.dat' u 2:%d w lp pt 7 notitle\n", first + i);
    k++;
  }
  fprintf(f, "unset multiplot\n");
  fclose(f);
  if (npanel > 0 && vfb_gnuplot(p->dir, "sweep.gp")) vfb_error_print();
}

static void sweep_free(sweep_plan *p) {
  vfb_scene_free(p->base);
  if (p->combo_sets)
    for (size_t k = 0; k < p->nslots; k++) free(p->combo_sets[k]);
  free(p->combo_sets);
  for (int a = 0; a < p->o.nvary; a++)
    for (int i = 0; i < p->ax[a].n; i++) free(p->ax[a].vals[i]);
}

/* vfb sweep: parse, validate every combination, prepare the folder, run,
 * tabulate the summaries, draw them. */
static int cmd_sweep(int argc, char **argv) {
  static sweep_plan p; /* the --set and --vary slots (70 kB): not on the stack */
  memset(&p, 0, sizeof p);
  int rc = vfb_cli_parse(argc, argv, "sovjf", &p.o, usage_sweep);
  if (rc) return rc;
  if (p.o.help) {
    fputs(usage_sweep, stdout);
    return 0;
  }
  if ((rc = vfb_cli_need_scene(&p.o, usage_sweep))) return rc;
  if (p.o.nvary == 0) {
    fprintf(stderr, "vfb: sweep needs at least one --vary\n%s", usage_sweep);
    return EXIT_USAGE;
  }
  if ((rc = sweep_parse_axes(&p)) || (rc = sweep_validate_combinations(&p)) ||
      (rc = sweep_prepare_folder(&p))) {
    sweep_free(&p);
    return rc;
  }
  p.jobs = p.o.jobs ? p.o.jobs : (int)sysconf(_SC_NPROCESSORS_ONLN);
  if (p.jobs < 1) p.jobs = 1;
  fprintf(stderr, "vfb sweep: %ld runs, %d at a time, into %s\n", p.ncombo, p.jobs, p.dir);
  double t0 = vfb_wall_time();
  long failed = 0;
  char keys[SWEEP_MAX_KEYS][64];
  int nkeys = 0;
  if (!(rc = sweep_run_all(&p, t0, &failed))) {
    nkeys = sweep_collect_keys(&p, keys);
    rc = sweep_write_table(&p, keys, nkeys);
  }
  if (!rc) {
    sweep_write_figure(&p, keys, nkeys);
    printf("%ld runs (%ld failed) in %.1f s: %s/sweep.dat\n", p.ncombo, failed,
           vfb_wall_time() - t0, p.dir);
    rc = failed ? 1 : 0;
  }
  sweep_free(&p);
  return rc;
}

/* ------------------------------------------------------------------ */
/* Dispatch                                                            */

typedef struct {
  const char *name, *summary;
  int (*fn)(int, char **);
} core_cmd;

static const core_cmd core_cmds[] = {
    {"check", "validate a scene; print its parameters and derived numbers", cmd_check},
    {"run", "run a scene with the solver its [run] stage names", cmd_run},
    {"sweep", "run every combination of varied parameters; tabulate summaries", cmd_sweep},
    {NULL, NULL, NULL},
};

static void usage(FILE *f) {
  fprintf(f, "usage: vfb COMMAND [options]   (vfb COMMAND --help for each)\n\n"
             "vfb: a toolkit for vibrated gas-fluidized granular beds (Guo et al., PNAS 2021)\n\n"
             "commands:\n");
  for (int i = 0; core_cmds[i].name; i++)
    fprintf(f, "  %-10s %s\n", core_cmds[i].name, core_cmds[i].summary);
  for (int i = 0; vfb_stage_registry[i]; i++)
    for (const vfb_command *c = vfb_stage_registry[i]->commands; c && c->name; c++)
      fprintf(f, "  %-10s %s\n", c->name, c->summary);
}

int main(int argc, char **argv) {
#ifdef VFB_DEBUG
  vfb_fpe_enable();
#endif
  static char self[PATH_MAX];
  ssize_t len = readlink("/proc/self/exe", self, sizeof self - 1);
  if (len > 0) {
    self[len] = 0;
    vfb_program_path = self;
  } else {
    vfb_program_path = argv[0];
  }
  if (argc < 2) {
    usage(stderr);
    return EXIT_USAGE;
  }
  if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
    usage(stdout);
    return 0;
  }
  for (int i = 0; core_cmds[i].name; i++)
    if (!strcmp(argv[1], core_cmds[i].name)) return core_cmds[i].fn(argc - 1, argv + 1);
  for (int i = 0; vfb_stage_registry[i]; i++)
    for (const vfb_command *c = vfb_stage_registry[i]->commands; c && c->name; c++)
      if (!strcmp(argv[1], c->name)) return c->main(argc - 1, argv + 1);
  fprintf(stderr, "vfb: unknown command '%s'\n", argv[1]);
  usage(stderr);
  return EXIT_USAGE;
}
