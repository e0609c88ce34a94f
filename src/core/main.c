/**
 * # vfb: the command-line program
 *
 * Subcommands in the style of git: `vfb COMMAND [options]`, each with
 * `--help`. A wrong command or option prints usage and exits 2; bad input
 * (a scene, a value) prints one line `FILE:LINE: what; allowed` and exits 2;
 * a failed run exits 1.
 */
#include "core/cli.h"
#include "core/constants.h"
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

static const char usage_run[] =
    "usage: vfb run SCENE [--set section.key=value]... [--out DIR] [--restart DIR] [--force]\n"
    "               [--quiet]\n"
    "  Run a scene with the solver its [run] stage names (closures, column1d, tfm2d, dem).\n"
    "  Writes DIR (default runs/<scene name>/): scene.resolved, log.txt, tables, figures\n"
    "  and summary.txt (status, wall_s and the stage's headline numbers).\n"
    "  A DIR that is not empty is refused unless --force, which clears the old run first.\n"
    "  --restart DIR resumes from the last checkpoint in DIR (stages with checkpoints),\n"
    "  into DIR itself unless --out names another folder.\n"
    "  Every check (the scene, the stage's, the checkpoint, the disk space) passes before\n"
    "  anything is written. SIGINT/SIGTERM stop with status = interrupted (exit 130/143).\n";

static int cmd_run(int argc, char **argv) {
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

static int cmd_sweep(int argc, char **argv) {
  vfb_cli_opts o;
  int st = vfb_cli_parse(argc, argv, "sovjf", &o, usage_sweep);
  if (st) return st;
  if (o.help) {
    fputs(usage_sweep, stdout);
    return 0;
  }
  if ((st = vfb_cli_need_scene(&o, usage_sweep))) return st;
  if (o.nvary == 0) {
    fprintf(stderr, "vfb: sweep needs at least one --vary\n%s", usage_sweep);
    return EXIT_USAGE;
  }
  vary_axis ax[32];
  memset(ax, 0, sizeof ax);
  long ncombo = 1;
  int rc = 0;
  char **combo_sets = NULL;
  size_t nslots = 0;
  vfb_scene *base = NULL;
  for (int a = 0; a < o.nvary; a++) {
    if (split_vary(o.varies[a], &ax[a])) {
      fprintf(stderr, "vfb: --vary '%s': allowed: section.key=v1,v2,...\n%s", o.varies[a],
              usage_sweep);
      rc = EXIT_USAGE;
      goto done;
    }
    for (int b = 0; b < a; b++)
      if (!strcmp(ax[b].key, ax[a].key)) {
        fprintf(stderr, "vfb: --vary %s is given twice; allowed: each key in one --vary\n",
                ax[a].key);
        rc = EXIT_USAGE;
        goto done;
      }
    ncombo *= ax[a].n;
    if (ncombo > 10000) {
      fprintf(stderr, "vfb: sweep of more than 10000 runs refused; allowed: fewer combinations\n");
      rc = EXIT_USAGE;
      goto done;
    }
  }
  /* Validate every combination before anything is written. */
  if (ncombo < 1 || o.nvary < 1 || o.nvary > 32) {
    rc = EXIT_USAGE;
    goto done;
  }
  nslots = (size_t)ncombo * (size_t)o.nvary;
  combo_sets = calloc(nslots, sizeof *combo_sets);
  if (!combo_sets) {
    rc = 1;
    goto done;
  }
  for (long c = 0; c < ncombo; c++) {
    long rem = c;
    const char *sets[MAX_SETS + 32];
    int ns = 0;
    for (int i = 0; i < o.nset; i++) sets[ns++] = o.sets[i];
    for (int a = o.nvary - 1; a >= 0; a--) {
      int idx = (int)(rem % ax[a].n);
      rem /= ax[a].n;
      char buf[512];
      snprintf(buf, sizeof buf, "%s=%s", ax[a].key, ax[a].vals[idx]);
      combo_sets[c * o.nvary + a] = strdup(buf); /* NOLINT: freed at done: */
    }
    for (int a = 0; a < o.nvary; a++) sets[ns++] = combo_sets[c * o.nvary + a];
    vfb_scene *sc;
    st = vfb_scene_load(o.scene, sets, ns, &sc);
    if (st) {
      fprintf(stderr, "vfb sweep: combination %ld (", c);
      for (int a = 0; a < o.nvary; a++)
        fprintf(stderr, "%s%s", a ? ", " : "", combo_sets[c * o.nvary + a]);
      fprintf(stderr, "): %s\n", vfb_last_error());
      rc = st == VFB_EINVAL ? EXIT_USAGE : 1;
      goto done;
    }
    if (c == 0)
      base = sc;
    else
      vfb_scene_free(sc);
  }
  char dir[PATH_MAX];
  if (o.out)
    snprintf(dir, sizeof dir, "%s", o.out);
  else
    snprintf(dir, sizeof dir, "runs/%s-sweep", vfb_scene_name(base));
  if ((rc = check_out_folder(dir, o.force, "sweep folder"))) goto done;
  if (o.force && dir_state(dir) == 2 && clear_run_folder(dir)) {
    vfb_error_print();
    rc = 1;
    goto done;
  }
  if (vfb_mkdir_p(dir)) {
    vfb_error_print();
    rc = 1;
    goto done;
  }
  int jobs = o.jobs ? o.jobs : (int)sysconf(_SC_NPROCESSORS_ONLN);
  if (jobs < 1) jobs = 1;
  fprintf(stderr, "vfb sweep: %ld runs, %d at a time, into %s\n", ncombo, jobs, dir);
  double t0 = vfb_wall_time();
  long next = 0, running = 0, done = 0, failed = 0;
  while (done < ncombo) {
    while (running < jobs && next < ncombo) {
      pid_t pid = fork();
      if (pid < 0) {
        perror("vfb: fork");
        rc = 1;
        goto done;
      }
      if (pid == 0) {
        char out[PATH_MAX + 32], logp[PATH_MAX + 64];
        snprintf(out, sizeof out, "%s/run-%03ld", dir, next);
        char *args[2 * (MAX_SETS + 32) + 8];
        int na = 0;
        args[na++] = (char *)vfb_program_path;
        args[na++] = (char *)"run";
        args[na++] = (char *)o.scene;
        for (int i = 0; i < o.nset; i++) {
          args[na++] = (char *)"--set";
          args[na++] = (char *)o.sets[i];
        }
        for (int a = 0; a < o.nvary; a++) {
          args[na++] = (char *)"--set";
          args[na++] = combo_sets[next * o.nvary + a];
        }
        args[na++] = (char *)"--out";
        args[na++] = out;
        args[na++] = (char *)"--quiet";
        args[na] = NULL;
        snprintf(logp, sizeof logp, "%s/run-%03ld.stderr", dir, next);
        /* N single-threaded runs on N cores; passive OpenMP waiting (spinning
           threads cost up to 7x on a loaded 2-core machine) unless the user says */
        if (jobs > 1) setenv("OMP_NUM_THREADS", "1", 0);
        setenv("OMP_WAIT_POLICY", "PASSIVE", 0);
        if (!freopen(logp, "w", stderr)) _exit(1);
        if (!freopen("/dev/null", "w", stdout)) _exit(1);
        execv(vfb_program_path, args);
        _exit(127);
      }
      next++;
      running++;
    }
    int status;
    pid_t w = wait(&status);
    if (w < 0) break;
    running--;
    done++;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) failed++;
    fprintf(stderr, "\r  %ld/%ld runs done (%ld failed), %.1f s", done, ncombo, failed,
            vfb_wall_time() - t0);
  }
  fprintf(stderr, "\n");
  /* Collect the numeric summary keys, in the order of the first run that has them. */
  char keys[128][64];
  int nkeys = 0;
  for (long c = 0; c < ncombo; c++) {
    char path[PATH_MAX + 64], line[1024];
    snprintf(path, sizeof path, "%s/run-%03ld/summary.txt", dir, c);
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
      if (!have && nkeys < 128) snprintf(keys[nkeys++], sizeof keys[0], "%s", k);
    }
    fclose(f);
  }
  char path[PATH_MAX + 64];
  snprintf(path, sizeof path, "%s/sweep.dat", dir);
  FILE *f = fopen(path, "w");
  if (!f) {
    perror("vfb: sweep.dat");
    rc = 1;
    goto done;
  }
  fprintf(f, "# vfb sweep of %s: one row per run (run-NNN/), ok = 1 when status = ok\n", o.scene);
  fprintf(f, "# run");
  for (int a = 0; a < o.nvary; a++) fprintf(f, " %s", ax[a].key);
  fprintf(f, " ok");
  for (int i = 0; i < nkeys; i++) fprintf(f, " %s", keys[i]);
  fprintf(f, "\n");
  for (long c = 0; c < ncombo; c++) {
    char sp[PATH_MAX + 64], v[512];
    snprintf(sp, sizeof sp, "%s/run-%03ld/summary.txt", dir, c);
    fprintf(f, "%ld", c);
    for (int a = 0; a < o.nvary; a++)
      fprintf(f, " %s", strchr(combo_sets[c * o.nvary + a], '=') + 1);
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
  /* Figure: each numeric summary key against the first varied value. */
  int npanel = 0, first = 2 + o.nvary + 1; /* first summary column (1-based) */
  for (int i = 0; i < nkeys && npanel < 9; i++)
    if (strcmp(keys[i], "wall_s")) npanel++;
  int cols = npanel > 4 ? 3 : npanel > 1 ? 2 : 1, rows = (npanel + cols - 1) / cols;
  f = vfb_gp_open(dir, "sweep", 420 * cols + 40, 320 * rows + 40, "enhanced font 'Sans,10'",
                  "summary keys of each run against %s (vfb sweep)", ax[0].key);
  if (f) {
    fprintf(f, "set datafile missing 'nan'\n");
    fprintf(f, "set multiplot layout %d,%d title 'vfb sweep: %s'\n", rows > 0 ? rows : 1, cols,
            o.scene);
    for (int i = 0, p = 0; i < nkeys && p < npanel; i++) {
      if (!strcmp(keys[i], "wall_s")) continue;
      fprintf(f, "set xlabel '%s' noenhanced\nset ylabel '%s' noenhanced\n", ax[0].key, keys[i]);
      fprintf(f, "plot 'sweep.dat' u 2:%d w lp pt 7 notitle\n", first + i);
      p++;
    }
    fprintf(f, "unset multiplot\n");
    fclose(f);
    if (npanel > 0 && vfb_gnuplot(dir, "sweep.gp")) vfb_error_print();
  }
  printf("%ld runs (%ld failed) in %.1f s: %s/sweep.dat\n", ncombo, failed, vfb_wall_time() - t0,
         dir);
  rc = failed ? 1 : 0;
done:
  vfb_scene_free(base);
  if (combo_sets)
    for (size_t k = 0; k < nslots; k++) free(combo_sets[k]);
  free(combo_sets);
  for (int a = 0; a < o.nvary; a++)
    for (int i = 0; i < ax[a].n; i++) free(ax[a].vals[i]);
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
