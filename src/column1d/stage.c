/**
 * # `vfb run` for the column1d stage
 *
 * Writes into the run folder:
 *
 *     series.dat   t U g dp_gas dp_over_weight sigma_plate surface bottom eps_mean max_eps
 *                  mass_rel_drift (one row per sample)
 *     column.dat   eps_s(z, t) and sigma(z, t): blocks of rows "t z eps_s sigma w_s"
 *                  separated by blank lines (gnuplot pm3d / splot)
 *     final.dat    the last profile (z eps_s sigma)
 *     checkpoint.txt  the state every run.checkpoint_interval (--restart DIR)
 *     umf.dat      ramps of U down (flow.mode = ramp, u < u_start): U dp dp/W eps_mean
 *     column1d.gp/png   space-time map of eps_s over the last two cycles, plate pressure
 *                  drop and bed surface against t (column1d.figures)
 *
 * Summary keys: solids_mass_rel_drift, max_eps_s, eps_s_cap, dp_over_weight
 * (time mean over the last 1 - column1d.average_from of the run),
 * sigma_plate_over_weight, surface_mean, cvode_* statistics; ramp runs add
 * u_mf_measured, eps_s_mf, u_mf_wen_yu, u_mf_ergun [m/s].
 */
#include "column1d/column1d.h"

#include "core/checkpoint.h"
#include "core/constants.h"
#include "core/output.h"
#include "core/stage.h"
#include "stages/registry.h"
#include "core/status.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

typedef struct {
  const vfb_scene *sc;
  const vfb_column *col;
  vfb_run *run;
  FILE *series, *column;
  double mass0, max_drift, max_eps;
  double t_avg0;
  double sum_dp, sum_sigma, sum_surface;
  long n_avg;
  vfb_progress prog;
  int have_mass0;
  double t_skip;               /* restart: samples up to here are already written */
  double t_last;               /* the last sample's time */
  double ck_interval, next_ck; /* checkpoints */
  char ck_path[4096];
  /* ramp samples */
  int ramp;
  long nr, cap;
  double *ru, *rdp, *reps, *rspeed;
} run_ctx;

/* Append one sample of a ramp (for the U_mf analysis). */
static int ramp_push(run_ctx *r, double u, double dp, double eps_mean, double speed) {
  if (r->nr == r->cap) {
    r->cap = r->cap ? 2 * r->cap : 1024;
    double *a = realloc(r->ru, sizeof(double) * (size_t)r->cap);
    if (a) r->ru = a;
    double *b = realloc(r->rdp, sizeof(double) * (size_t)r->cap);
    if (b) r->rdp = b;
    double *e = realloc(r->reps, sizeof(double) * (size_t)r->cap);
    if (e) r->reps = e;
    double *v = realloc(r->rspeed, sizeof(double) * (size_t)r->cap);
    if (v) r->rspeed = v;
    if (!a || !b || !e || !v) return 1;
  }
  r->ru[r->nr] = u;
  r->rdp[r->nr] = dp;
  r->reps[r->nr] = eps_mean;
  r->rspeed[r->nr] = speed;
  r->nr++;
  return 0;
}

/**
 * ## Checkpoints
 * Every run.checkpoint_interval of simulated time (at a sample) the state and
 * the running sums go to checkpoint.txt (written to a temporary file and
 * renamed, so a crash leaves the previous one): in the text envelope of
 * core/checkpoint.h (format version, the scene identity, size, checksum),
 * `key = value` lines, then `y` and the 2N - 1 unknowns, one a line, to 17
 * digits. A restart refuses a checkpoint of another scene, a changed or
 * damaged file and a value out of range before anything is written. `vfb run SCENE
 * --restart DIR` starts CVODE afresh from it (order 1 again, so the
 * continuation agrees with an uninterrupted run to the tolerances, not bit
 * for bit) and keeps the rows of series.dat and column.dat up to its time.
 */
#define CK_VERSION 2

static int checkpoint_write(const run_ctx *r, double t, const double *y) {
  char tmp[4200];
  snprintf(tmp, sizeof tmp, "%s.tmp", r->ck_path);
  char *body = NULL;
  size_t body_n = 0;
  FILE *f = open_memstream(&body, &body_n);
  if (!f) VFB_ERROR(VFB_ENOMEM, "%s: out of memory writing the checkpoint", r->ck_path);
  int n = vfb_column_size(r->col);
  fprintf(f,
          "# vfb column1d checkpoint\nt = %.17g\nn = %d\nmass0 = %.17g\nmax_drift = %.17g\n"
          "max_eps = %.17g\nsum_dp = %.17g\nsum_sigma = %.17g\nsum_surface = %.17g\n"
          "n_avg = %ld\ny\n",
          t, n, r->mass0, r->max_drift, r->max_eps, r->sum_dp, r->sum_sigma, r->sum_surface,
          r->n_avg);
  for (int k = 0; k < n; k++) fprintf(f, "%.17g\n", y[k]);
  char *id = fclose(f) == 0 ? vfb_scene_identity(r->sc) : NULL;
  if (!id) {
    free(body);
    VFB_ERROR(VFB_ENOMEM, "%s: out of memory writing the checkpoint", r->ck_path);
  }
  /* through a temporary renamed when complete: a failed write keeps the last one */
  int bad = 0,
      st = vfb_checkpoint_write(r->ck_path, "column1d", CK_VERSION, id, body, body_n, &bad);
  free(body);
  free(id);
  if (st) vfb_run_write_error(r->run, tmp, bad); /* the run fails when it closes */
  return st;
}

/* Read DIR/checkpoint.txt and check it against the scene: its envelope
 * (version, identity, size, checksum, core/checkpoint.h), the unknowns of
 * this column, every value finite and eps_s in [0, 1]. */
static int checkpoint_read(const vfb_scene *sc, const char *dir, run_ctx *r, double *t0,
                           double *y) {
  char path[4200], line[256];
  snprintf(path, sizeof path, "%s/checkpoint.txt", dir);
  struct stat sb;
  if (stat(path, &sb) != 0)
    VFB_ERROR(VFB_EINVAL,
              "--restart %s: no checkpoint.txt there; allowed: a column1d run "
              "folder with a checkpoint",
              dir);
  int n = -1, want = vfb_column_size(r->col), got = 0, in_y = 0, lineno = 0;
  char *id = vfb_scene_identity(sc);
  if (!id) VFB_ERROR(VFB_ENOMEM, "column1d: out of memory");
  vfb_checkpoint ck;
  int st =
      vfb_checkpoint_read(path, "column1d", CK_VERSION, id, 40 * (size_t)want + (1u << 20), &ck);
  free(id);
  if (st) return st;
  FILE *f = fmemopen((void *)ck.body, ck.body_n, "r");
  if (!f) {
    vfb_checkpoint_free(&ck);
    VFB_ERROR(VFB_ENOMEM, "column1d: out of memory");
  }
  *t0 = NAN;
  double mass0 = 1, drift = 0, max_eps = 0;
  while (fgets(line, sizeof line, f)) {
    lineno++;
    if (line[0] == '#') continue;
    if (in_y) {
      if (got < want && sscanf(line, "%lf", &y[got]) == 1) got++;
      continue;
    }
    double v;
    char key[64];
    if (!strncmp(line, "y", 1) && (line[1] == '\n' || line[1] == 0)) {
      in_y = 1;
    } else if (sscanf(line, "%63s = %lf", key, &v) == 2) {
      if (!strcmp(key, "t"))
        *t0 = v;
      else if (!strcmp(key, "n"))
        n = (int)v;
      else if (!strcmp(key, "mass0"))
        mass0 = r->mass0 = v, r->have_mass0 = 1;
      else if (!strcmp(key, "max_drift"))
        drift = r->max_drift = v;
      else if (!strcmp(key, "max_eps"))
        max_eps = r->max_eps = v;
      /* the time means are summed again from the rows kept (keep_rows) */
    } else {
      fclose(f);
      vfb_checkpoint_free(&ck);
      VFB_ERROR(VFB_EINVAL,
                "%s: line %d of the state: cannot read '%.40s'; allowed: key = value, then y", path,
                lineno, line);
    }
  }
  fclose(f);
  vfb_checkpoint_free(&ck);
  if (n != want || got != want)
    VFB_ERROR(VFB_EINVAL,
              "%s: %d unknowns (%d read) at t = %g, the scene has %d; allowed: a checkpoint of "
              "the same column (column1d.cells)",
              path, n, got, *t0, want);
  if (!isfinite(*t0) || *t0 < 0 || *t0 > 1e9)
    VFB_ERROR(VFB_EINVAL,
              "%s: the checkpoint's time %g s is not a time of a run; allowed: a finite time >= 0",
              path, *t0);
  if (!isfinite(mass0) || !(mass0 > 0) || !isfinite(drift) || drift < 0 || !isfinite(max_eps) ||
      max_eps < 0 || max_eps > 1)
    VFB_ERROR(VFB_EINVAL,
              "%s: the checkpoint's sums (mass0 = %g, max_drift = %g, max_eps = %g) are not of a "
              "run; allowed: a checkpoint of a healthy run",
              path, mass0, drift, max_eps);
  for (int k = 0; k < want; k++) {
    /* eps_i = y[2i] in [0, 1] (the integrator's round-off below 0 allowed), w_j only finite */
    bool eps = k % 2 == 0;
    if (!isfinite(y[k]) || (eps && (y[k] < -1e-3 || y[k] > 1)))
      VFB_ERROR(VFB_EINVAL,
                "%s: the checkpoint's %s = %g %s %d is %s; allowed: a checkpoint of a healthy run",
                path, eps ? "eps_s" : "w_s", y[k], eps ? "of cell" : "at face",
                eps ? k / 2 : (k + 1) / 2, isfinite(y[k]) ? "out of range" : "not finite");
  }
  return VFB_SUCCESS;
}

/* Keep the rows of DIR/name with t <= t0: copy them after the header of the
 * freshly opened `out` (the old file is renamed first when it is the same). */
static int keep_rows(const char *src_dir, vfb_run *run, const char *name, FILE *out, double t0,
                     run_ctx *r) {
  char src[4200], dst[4200], old[4300], line[1024];
  snprintf(src, sizeof src, "%s/%s", src_dir, name);
  vfb_run_path(run, name, dst, sizeof dst);
  snprintf(old, sizeof old, "%s.pre-restart", dst);
  FILE *in = fopen(!strcmp(src, dst) ? old : src, "r");
  if (!in) return VFB_SUCCESS; /* nothing to keep */
  while (fgets(line, sizeof line, in)) {
    double t, v[12];
    if (line[0] == '#') continue;
    if (line[0] == '\n') {
      fputs(line, out);
      continue;
    }
    if (sscanf(line, "%lf", &t) != 1 || t > t0 + 1e-12) continue;
    fputs(line, out);
    /* series.dat: t U g dp_gas dp/W sigma_plate surface bottom eps_mean ... bed_speed */
    if (r && sscanf(line, "%lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf", &t, &v[0], &v[1],
                    &v[2], &v[3], &v[4], &v[5], &v[6], &v[7], &v[8], &v[9], &v[10], &v[11]) == 13) {
      if (t >= r->t_avg0 && t > 0) {
        r->sum_dp += v[2];
        r->sum_sigma += v[4];
        r->sum_surface += v[5];
        r->n_avg++;
      }
      if (r->ramp && ramp_push(r, v[0], v[2], v[7], v[11])) break;
    }
  }
  fclose(in);
  if (!strcmp(src, dst)) remove(old);
  return VFB_SUCCESS;
}

static int sample_cb(void *user, double t, const double *y, const vfb_column_diag *d) {
  run_ctx *r = user;
  const vfb_column *c = r->col;
  r->t_last = t;
  if (!r->have_mass0) {
    r->mass0 = d->mass;
    r->have_mass0 = 1;
  }
  if (t <= r->t_skip + 1e-12 && r->t_skip > 0) return 0; /* the checkpoint's own sample */
  double drift = fabs(d->mass - r->mass0) / r->mass0;
  if (drift > r->max_drift) r->max_drift = drift;
  if (d->max_eps > r->max_eps) r->max_eps = d->max_eps;
  if (r->series)
    fprintf(r->series, "%.6f %.6g %.6g %.6g %.6g %.6g %.6g %.6g %.6g %.6g %.3e %ld %.3g\n", t, d->u,
            d->g, d->dp_gas, d->dp_gas / c->weight, d->sigma_plate, d->surface, d->bottom,
            d->eps_mean, d->max_eps, drift, d->steps, d->bed_speed);
  if (r->column) {
    for (int i = 0; i < c->n_cells; i++) {
      double wc = 0.5 * ((i > 0 ? y[2 * i - 1] : 0.0) + (i + 1 < c->n_cells ? y[2 * i + 1] : 0.0));
      fprintf(r->column, "%.6f %.6g %.6g %.6g %.5g\n", t, (i + 0.5) * c->dz, y[2 * i],
              vfb_column_sigma(c, y, i), wc);
    }
    fputc('\n', r->column);
  }
  if (t >= r->t_avg0 && t > 0) {
    r->sum_dp += d->dp_gas;
    r->sum_sigma += d->sigma_plate;
    r->sum_surface += d->surface;
    r->n_avg++;
  }
  if (r->ramp && ramp_push(r, d->u, d->dp_gas, d->eps_mean, d->bed_speed)) return 1;
  if (r->ck_interval > 0 && t >= r->next_ck - 1e-12) {
    if (checkpoint_write(r, t, y))
      vfb_run_log(r->run, "column1d: cannot write the checkpoint %s", r->ck_path);
    while (r->next_ck <= t + 1e-12) r->next_ck += r->ck_interval;
  }
  char extra[96];
  snprintf(extra, sizeof extra, "dp/W %.3f  max eps_s %.4f", d->dp_gas / c->weight, d->max_eps);
  vfb_progress_update(&r->prog, t, extra);
  return 0;
}

static void put_stats(vfb_run *run, const vfb_column_stats *s) {
  vfb_run_summary_num(run, "cvode_steps", (double)s->steps);
  vfb_run_summary_num(run, "cvode_rhs_evals", (double)s->rhs_evals);
  vfb_run_summary_num(run, "cvode_rhs_evals_jac", (double)s->rhs_evals_jac);
  vfb_run_summary_num(run, "cvode_jac_evals", (double)s->jac_evals);
  vfb_run_summary_num(run, "cvode_nonlin_iters", (double)s->nonlin_iters);
  vfb_run_summary_num(run, "cvode_nonlin_fails", (double)s->nonlin_fails);
  vfb_run_summary_num(run, "cvode_err_test_fails", (double)s->err_fails);
  vfb_run_summary_num(run, "integration_wall_s", s->wall_s);
  vfb_run_log(run,
              "CVODE: %ld steps, %ld RHS evaluations (+%ld for %ld band Jacobians), %ld Newton "
              "iterations, %ld convergence failures, %ld error-test failures, %.3g s wall",
              s->steps, s->rhs_evals, s->rhs_evals_jac, s->jac_evals, s->nonlin_iters,
              s->nonlin_fails, s->err_fails, s->wall_s);
}

/* The U_mf of a decreasing ramp: umf.dat, the summary keys, a figure. */
static int umf_report(const vfb_scene *sc, vfb_run *run, const vfb_column *c, run_ctx *r) {
  vfb_umf_result u;
  memset(&u, 0, sizeof u);
  u.npoints = (int)r->nr;
  u.u = r->ru;
  u.dp = r->rdp;
  u.eps_mean = r->reps;
  u.speed = r->rspeed;
  int st = vfb_umf_analyze(&u, c->weight);
  char path[4096];
  FILE *f = vfb_table_open(vfb_run_path(run, "umf.dat", path, sizeof path),
                           "plate pressure drop against U while U is lowered [m/s, Pa, -, -]",
                           "U dp dp_over_weight eps_mean bed_speed");
  if (f) {
    for (int k = 0; k < u.npoints; k++)
      fprintf(f, "%.6g %.6g %.6g %.6g %.3g\n", u.u[k], u.dp[k], u.dp[k] / c->weight, u.eps_mean[k],
              u.speed[k]);
    fclose(f);
  }
  if (st) return st;
  vfb_umf_params up;
  vfb_umf_from_scene(sc, &up);
  double wy = vfb_umf_wen_yu(&up), erg = vfb_umf_ergun(&up, u.eps_s_mf);
  vfb_run_summary_num(run, "u_mf_measured", u.u_mf);
  vfb_run_summary_num(run, "eps_s_mf", u.eps_s_mf);
  vfb_run_summary_num(run, "u_mf_wen_yu", wy);
  vfb_run_summary_num(run, "u_mf_ergun", erg);
  vfb_run_summary_num(run, "umf_fluidized_dp_over_weight", u.weight / c->weight);
  vfb_run_log(run,
              "U_mf measured = %.5g m/s at eps_s,mf = %.5f; Ergun there = %.5g m/s (%+.2f %%), "
              "Wen-Yu = %.5g m/s",
              u.u_mf, u.eps_s_mf, erg, 100.0 * (u.u_mf / erg - 1.0), wy);
  if (vfb_scene_bool(sc, "column1d.figures") && vfb_gnuplot_available()) {
    f = vfb_gp_open(vfb_run_dir(run), "umf", 800, 560, "font ',11'",
                    "Delta p against U while U is lowered (vfb column1d)");
    if (f) {
      fprintf(f,
              "set xlabel 'U [m/s]'\nset ylabel '{/Symbol D}p / W'\nset key bottom right\n"
              "set grid\nset yrange [0:1.3]\nset xrange [0:*]\n"
              "umf = %.6g; c0 = %.6g; c1 = %.6g; w = %.6g\n"
              "$points << EOD\n%.6g 1.1 Ergun\n%.6g 1.1 Wen-Yu\nEOD\n"
              "set arrow from umf, graph 0 to umf, graph 1 nohead dt 2 lc rgb 'black'\n"
              "set label sprintf('U_{mf} = %%.4f m/s', umf) at umf, 0.3 offset 1,0\n"
              "plot 'umf.dat' u 1:3 w l lw 2 t '{/Symbol D}p(U), %s', "
              "(x > 0.3*umf && x < 1.2*umf) ? (c0 + c1*x)/w : 1/0 w l dt 3 lw 2 "
              "lc rgb 'gray40' t 'fixed-bed line', "
              "1 w l dt 2 lc rgb 'gray60' t 'W', "
              "$points u 1:2:3 w labels point pt 7 offset 0,1 t 'Ergun at "
              "{/Symbol e}_{s,mf} = %.4f, Wen-Yu'\n",
              u.u_mf, u.intercept, u.slope, c->weight, erg, wy, vfb_friction_name(c->fric_model),
              u.eps_s_mf);
      fclose(f);
      if (vfb_gnuplot(vfb_run_dir(run), "umf.gp"))
        vfb_run_log(run, "umf.gp: gnuplot failed (the data are in umf.dat)");
    }
  }
  return VFB_SUCCESS;
}

static int column1d_run(const vfb_scene *sc, vfb_run *run, const vfb_run_options *opt) {
  vfb_flow flow;
  VFB_TRY(vfb_column1d_flow_from_scene(sc, &flow));
  vfb_column col;
  VFB_TRY(vfb_column_from_scene(sc, &flow, &col));
  vfb_run_log(run,
              "column1d: N = %d cells of %.3g mm, friction %s, eps_s_cap = %.5f, W = %.5g Pa, "
              "U_mf = %.5g m/s (%s), Gamma = %.3g, rtol = %g",
              col.n_cells, 1e3 * col.dz, vfb_friction_name(col.fric_model), col.eps_s_cap,
              col.weight, flow.u_mf, flow.u_mf_how, vfb_vibration_gamma(&col.vib), col.rtol);
  if (flow.u_mf_how[0] == 'm') {
    vfb_run_summary_num(run, "u_mf_auto", flow.u_mf);
    vfb_run_summary_num(run, "eps_s_mf_auto", flow.eps_s_mf);
  }
  char path[4096];
  run_ctx r;
  memset(&r, 0, sizeof r);
  r.sc = sc;
  r.col = &col;
  r.run = run;
  double t_end = vfb_scene_num(sc, "run.t_end");
  r.t_avg0 = vfb_scene_num(sc, "column1d.average_from") * t_end;
  r.ramp = flow.mode == VFB_FLOW_RAMP && flow.u < flow.u_start;
  int n_y = vfb_column_size(&col);
  double *y0 = NULL, t0 = 0.0;
  r.ck_interval = vfb_scene_num(sc, "run.checkpoint_interval");
  vfb_run_path(run, "checkpoint.txt", r.ck_path, sizeof r.ck_path);
  if (opt->restart) {
    y0 = malloc(sizeof(double) * (size_t)n_y);
    if (!y0) VFB_ERROR(VFB_ENOMEM, "column1d: out of memory");
    int cst = checkpoint_read(sc, opt->restart, &r, &t0, y0);
    if (!cst && !(t0 < t_end))
      cst = vfb_scene_fail(sc, "run.t_end",
                           "the checkpoint is at t = %g s, the run ends at %g s; allowed: t_end > "
                           "the checkpoint's time",
                           t0, t_end);
    if (cst) {
      free(y0);
      return cst;
    }
    /* the old tables of the same folder are read back after the new ones open */
    const char *names[2] = {"series.dat", "column.dat"};
    for (int k = 0; k < 2; k++) {
      char src[4200], old[4300];
      snprintf(src, sizeof src, "%s/%s", opt->restart, names[k]);
      vfb_run_path(run, names[k], path, sizeof path);
      snprintf(old, sizeof old, "%s.pre-restart", path);
      if (!strcmp(src, path)) rename(src, old);
    }
    r.t_skip = t0;
    vfb_run_log(run, "column1d: restart from %s/checkpoint.txt at t = %.6g s", opt->restart, t0);
  }
  r.next_ck = t0 + r.ck_interval;
  r.series = vfb_table_open(vfb_run_path(run, "series.dat", path, sizeof path),
                            "column1d time series; dp_gas: plate gas pressure drop without gas "
                            "hydrostatics [Pa]; W = bed weight per area",
                            "t U g dp_gas dp_over_weight sigma_plate surface bottom eps_mean "
                            "max_eps mass_rel_drift cvode_steps bed_speed");
  r.column = vfb_table_open(vfb_run_path(run, "column.dat", path, sizeof path),
                            "eps_s(z,t): one block per sample time [s, m, -, Pa, m/s]",
                            "t z eps_s sigma w_s");
  if (!r.series || !r.column) {
    if (r.series) fclose(r.series);
    if (r.column) fclose(r.column);
    free(y0);
    VFB_ERROR(VFB_EIO, "column1d: cannot write into %s", vfb_run_dir(run));
  }
  if (opt->restart) {
    keep_rows(opt->restart, run, "series.dat", r.series, t0, &r);
    keep_rows(opt->restart, run, "column.dat", r.column, t0, NULL);
  }
  vfb_progress_start(&r.prog, t0, t_end, !opt->quiet && vfb_scene_bool(sc, "run.progress"));
  double *y_end = malloc(sizeof(double) * (size_t)n_y);
  vfb_column_integration in = {
      t_end, vfb_scene_num(sc, "column1d.sample_interval"), sample_cb, &r, y0, t0};
  vfb_column_stats stats;
  int st = y_end ? vfb_column_integrate(&col, &in, y_end, &stats) : VFB_ENOMEM;
  vfb_progress_end(&r.prog);
  /* a failed write of the tables fails the run (vfb_run_close) */
  vfb_run_check_close(run, r.series, vfb_run_path(run, "series.dat", path, sizeof path));
  vfb_run_check_close(run, r.column, vfb_run_path(run, "column.dat", path, sizeof path));
  if (y_end) put_stats(run, &stats);
  vfb_run_summary_num(run, "solids_mass_rel_drift", r.max_drift);
  vfb_run_summary_num(run, "max_eps_s", r.max_eps);
  vfb_run_summary_num(run, "eps_s_cap", col.eps_s_cap);
  vfb_run_summary_num(run, "weight_per_area", col.weight);
  vfb_run_summary_num(run, "u_mf", flow.u_mf);
  vfb_run_summary_str(run, "friction", vfb_friction_name(col.fric_model));
  double period = col.vib.amplitude > 0                             ? 1.0 / col.vib.frequency
                  : flow.mode == VFB_FLOW_PULSED && flow.f_flow > 0 ? 1.0 / flow.f_flow
                                                                    : 0.0;
  vfb_run_summary_num(run, "period_s", period);
  vfb_run_summary_num(run, "t_end", t_end);
  vfb_run_summary_num(run, "column_height", col.length);
  if (r.n_avg > 0) {
    vfb_run_summary_num(run, "dp_over_weight", r.sum_dp / r.n_avg / col.weight);
    vfb_run_summary_num(run, "sigma_plate_over_weight", r.sum_sigma / r.n_avg / col.weight);
    vfb_run_summary_num(run, "surface_mean", r.sum_surface / r.n_avg);
  }
  if (st == VFB_SUCCESS) {
    FILE *f = vfb_table_open(vfb_run_path(run, "final.dat", path, sizeof path),
                             "final profile [m, -, Pa]", "z eps_s sigma");
    if (f) {
      for (int i = 0; i < col.n_cells; i++)
        fprintf(f, "%.6g %.8g %.8g\n", (i + 0.5) * col.dz, y_end[2 * i],
                vfb_column_sigma(&col, y_end, i));
      fclose(f);
    }
  }
  if (st == VFB_SUCCESS && r.ramp) st = umf_report(sc, run, &col, &r);
  if (vfb_scene_bool(sc, "column1d.figures") && vfb_gnuplot_available() &&
      vfb_column1d_figures(&col, vfb_run_dir(run), t_end, period))
    vfb_run_log(run, "column1d.gp: gnuplot failed (the data are in column.dat, series.dat)");
  if (st == VFB_EINTR && y_end) { /* SIGINT/SIGTERM: the state of the last sample */
    char why[4400];
    if (checkpoint_write(&r, r.t_last, y_end) == 0)
      snprintf(why, sizeof why,
               "interrupted by a signal at t = %.9g s (checkpoint written); resume with vfb run "
               "SCENE --restart %s",
               r.t_last, vfb_run_dir(run));
    else
      snprintf(why, sizeof why, "interrupted by a signal at t = %.9g s (no checkpoint: %s)",
               r.t_last, vfb_last_error());
    vfb_run_interrupted(run, why);
  }
  free(y_end);
  free(y0);
  free(r.ru);
  free(r.rdp);
  free(r.reps);
  free(r.rspeed);
  if (st) {
    if (st != VFB_EINTR) vfb_run_log(run, "%s", vfb_last_error());
    return st;
  }
  return VFB_SUCCESS;
}

static void column1d_check(const vfb_scene *sc, FILE *out) {
  vfb_friction_model m;
  vfb_friction_params p;
  vfb_friction_from_scene(sc, &m, &p);
  double w = vfb_bed_weight_per_area(sc);
  long n = vfb_scene_int(sc, "column1d.cells");
  fprintf(out, "  column1d: %ld cells of %.4g mm, %ld unknowns, band half-widths 2\n", n,
          1e3 * vfb_scene_num(sc, "domain.height") / (double)n, 2 * n - 1);
  fprintf(out, "  column1d: eps_s_cap (%s, p_f = %g W) = %.5f\n", vfb_friction_name(m),
          vfb_scene_num(sc, "column1d.cap_factor"),
          vfb_friction_eps_s_cap(m, &p, w, vfb_scene_num(sc, "column1d.cap_factor")));
}

/* --restart DIR: DIR's checkpoint is of this scene (checkpoint_read) at a
 * time before run.t_end (before anything is written). */
static int column1d_restart_check(const vfb_scene *sc, const char *dir) {
  vfb_column col;
  memset(&col, 0, sizeof col);
  col.n_cells = (int)vfb_scene_int(sc, "column1d.cells");
  run_ctx r;
  memset(&r, 0, sizeof r);
  r.col = &col;
  double t0 = 0, *y = malloc(sizeof(double) * (size_t)vfb_column_size(&col));
  if (!y) VFB_ERROR(VFB_ENOMEM, "column1d: out of memory");
  int st = checkpoint_read(sc, dir, &r, &t0, y);
  free(y);
  if (!st && !(t0 < vfb_scene_num(sc, "run.t_end")))
    st = vfb_scene_fail(sc, "run.t_end",
                        "the checkpoint is at t = %g s, the run ends at %g s; allowed: t_end > "
                        "the checkpoint's time",
                        t0, vfb_scene_num(sc, "run.t_end"));
  return st;
}

const vfb_stage vfb_stage_column1d = {"column1d", column1d_run, column1d_check,
                                      column1d_restart_check, NULL};

/* `vfb check` of a column1d scene: the closures' numbers, then the column's. */
static void column1d_check_scene(const vfb_scene *sc, FILE *out) {
  vfb_closures_print_derived(sc, out);
  vfb_closures_print_switches(sc, out);
  column1d_check(sc, out);
}

/* domain: its height is the column's */
static const char *const column1d_sections[] = {"run",       "material", "gas",      "drag",
                                                "kinetic",   "friction", "bed",      "domain",
                                                "vibration", "flow",     "column1d", NULL};

const vfb_stage_entry vfb_stage_entry_column1d = {
    "column1d",        &vfb_stage_column1d,  vfb_column1d_commands,
    column1d_sections, column1d_check_scene, false};
