/**
 * # The tfm2d stage: `vfb run SCENE` for the two-fluid solver
 *
 * Writes into the run folder: timeseries.dat (time, plate pressure drop,
 * bed height, solids volume, max eps_s, dt, CG iterations), fields/ (VTK
 * snapshots at output.interval: eps_s, p_s, theta, u_s_x, u_s_z, u_g_x,
 * u_g_z, p_g) with fields/index.txt, checkpoint.bin at
 * run.checkpoint_interval (and at the end), summary.txt. `--restart DIR`
 * resumes from DIR/checkpoint.bin bit for bit.
 */
#include "core/checkpoint.h"
#include "core/output.h"
#include "core/stage.h"
#include "core/status.h"
#include "core/vtk_xml.h"
#include "tfm2d/tfm2d_internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* What the stage keeps across a restart besides the solver state. */
typedef struct {
  double next_field, next_series, next_ckpt;
  double dp_sum, dp_w; /* time integral of plate dp and its weight (from average_from) */
  double max_eps;      /* over the run */
  double max_drift;    /* max |V - V0| / V0 */
  double dp_sum_all, dp_w_all;
} run_extra;

static const char *FIELD_NAMES[] = {"eps_s", "p_s",   "theta", "u_s_x",
                                    "u_s_z", "u_g_x", "u_g_z", "p_g"};

/* one snapshot; its wall time is added to *write_s */
static int write_fields(vfb_tfm2d *S, vfb_series *ser, double *buf, double *write_s) {
  double w0 = vfb_wall_time();
  vfb_field2d f;
  memset(&f, 0, sizeof f);
  f.nx = S->P.nx;
  f.nz = S->P.nz;
  f.dx = f.dz = S->P.h;
  f.time = S->t;
  f.nfields = 8;
  for (int k = 0; k < 8; k++) {
    snprintf(f.names[k], sizeof f.names[k], "%s", FIELD_NAMES[k]);
    f.data[k] = buf + (size_t)k * S->P.nx * S->P.nz;
    vfb_tfm2d_cell_field(S, FIELD_NAMES[k], f.data[k]);
  }
  int st = vfb_series_write(ser, &f, "vfb tfm2d");
  *write_s += vfb_wall_time() - w0;
  return st;
}

static void series_row(FILE *ts, vfb_tfm2d *S) {
  double W = vfb_tfm2d_weight(S);
  fprintf(ts, "%.9g %.9g %.9g %.9g %.9g %.15g %.9g %.6g %ld %.9g %.9g\n", S->t,
          vfb_tfm2d_plate_dp(S), vfb_tfm2d_plate_dp(S) / W, vfb_tfm2d_plate_stress(S) / W,
          vfb_tfm2d_bed_height(S), vfb_tfm2d_solids_volume(S), vfb_tfm2d_max_eps(S, NULL, NULL),
          S->dt, S->mg_iterations, vfb_flow_u(&S->P.flow, S->t), vfb_gravity(&S->P.vib, S->t));
}

/* each back-off of the solver into the run's log (and on the terminal) */
static void log_note(void *run, const char *text) { vfb_run_log(run, "tfm2d: %s", text); }

/* The stage's bytes of a checkpoint: finite, the clocks not behind the run. */
static int extra_check(const char *path, const run_extra *X) {
  const double *v = (const double *)(const void *)X;
  for (size_t k = 0; k < sizeof *X / sizeof(double); k++)
    if (!isfinite(v[k]))
      VFB_ERROR(VFB_EINVAL,
                "%s: the checkpoint's run sums are not finite; allowed: a checkpoint "
                "of a healthy run",
                path);
  return VFB_SUCCESS;
}

/* --restart DIR: the checkpoint of DIR fits the scene (before anything is written). */
static int tfm2d_restart_check(const vfb_scene *sc, const char *dir) {
  char path[4200];
  snprintf(path, sizeof path, "%s/checkpoint.bin", dir);
  double h = vfb_scene_num(sc, "grid.dx");
  int nx = (int)lround(vfb_scene_num(sc, "domain.width") / h);
  int nz = (int)lround(vfb_scene_num(sc, "domain.height") / h);
  char *id = vfb_scene_identity(sc);
  if (!id) VFB_ERROR(VFB_ENOMEM, "out of memory");
  double t = 0;
  int st = vfb_tfm2d_checkpoint_verify(path, nx, nz, vfb_scene_is(sc, "kinetic.theta", "pde"), id,
                                       sizeof(run_extra), &t);
  free(id);
  if (st) return st;
  return vfb_checkpoint_check_t_end(sc, path, t);
}

/* What a run writes: the snapshots, the time series and the checkpoint. */
static double tfm2d_output_bytes(const vfb_scene *sc) {
  double h = vfb_scene_num(sc, "grid.dx");
  double cells =
      round(vfb_scene_num(sc, "domain.width") / h) * round(vfb_scene_num(sc, "domain.height") / h);
  double t_end = vfb_scene_num(sc, "run.t_end");
  double bytes = 12.0 * 8 * cells + 150.0 * (t_end / vfb_scene_num(sc, "tfm2d.series_interval"));
  if (vfb_scene_bool(sc, "output.fields")) /* 8 fields of %.9g numbers (about 14 bytes each) */
    bytes += (floor(t_end / vfb_scene_num(sc, "output.interval")) + 1) * (8 * 14 * cells + 400);
  return bytes;
}

/* One run of the stage: the solver, the scene's output settings, the files
 * open and the sums kept across a restart (run_extra). */
typedef struct {
  vfb_tfm2d_params P;
  vfb_tfm2d *S;
  char *identity;
  double t_end, out_dt, ser_dt, ck_dt, avg_from;
  bool fields;
  char path[4200], fdir[4200], ckpath[4200]; /* timeseries.dat, fields/, checkpoint.bin */
  run_extra X;
  FILE *ts;
  vfb_series ser;
  bool ser_open;
  double *buf;          /* the cell fields of a snapshot */
  double t_start;       /* 0, or where a restart resumed */
  double wall, write_s; /* solver wall time of this process, and its part writing snapshots */
  long steps0;          /* steps before this process */
} tfm2d_job;

/* The solver from the scene and the scene's output settings. */
static int job_setup(const vfb_scene *sc, vfb_run *run, tfm2d_job *J) {
  int st = vfb_tfm2d_params_from_scene(sc, &J->P);
  if (st) {
    vfb_run_fail(run, vfb_last_error());
    return st;
  }
  J->identity = vfb_scene_identity(sc);
  J->S = J->identity ? vfb_tfm2d_create(&J->P) : NULL;
  if (!J->S) {
    vfb_run_fail(run, "out of memory");
    return VFB_ENOMEM;
  }
  vfb_tfm2d_set_identity(J->S, J->identity);
  vfb_tfm2d_set_note(J->S, log_note, run);
  J->t_end = vfb_scene_num(sc, "run.t_end");
  J->out_dt = vfb_scene_num(sc, "output.interval");
  J->ser_dt = vfb_scene_num(sc, "tfm2d.series_interval");
  J->ck_dt = vfb_scene_num(sc, "run.checkpoint_interval");
  J->avg_from = vfb_scene_is_auto(sc, "tfm2d.average_from")
                    ? fmin(1.0, 0.5 * J->t_end)
                    : vfb_scene_num(sc, "tfm2d.average_from");
  J->fields = vfb_scene_bool(sc, "output.fields");
  vfb_run_path(run, "timeseries.dat", J->path, sizeof J->path);
  vfb_run_path(run, "fields", J->fdir, sizeof J->fdir);
  vfb_run_path(run, "checkpoint.bin", J->ckpath, sizeof J->ckpath);
  J->X = (run_extra){0, 0, J->ck_dt, 0, 0, 0, 0, 0, 0};
  return VFB_SUCCESS;
}

/* Fresh: the time series' header. Restart: the checkpoint read and checked,
 * the time series and the snapshot index cut back to its time. Then the
 * snapshot series. */
static int job_open_outputs(const vfb_scene *sc, vfb_run *run, const vfb_run_options *opt,
                            tfm2d_job *J) {
  vfb_tfm2d *S = J->S;
  int st;
  if (opt && opt->restart) {
    char rp[4200];
    snprintf(rp, sizeof rp, "%s/checkpoint.bin", opt->restart);
    if ((st = vfb_tfm2d_checkpoint_read(S, rp, &J->X, sizeof J->X)) ||
        (st = extra_check(rp, &J->X))) {
      vfb_run_fail(run, vfb_last_error());
      return st;
    }
    char idx[4300];
    snprintf(idx, sizeof idx, "%s/index.txt", J->fdir);
    if (access(idx, F_OK) == 0) {
      FILE *fi = vfb_table_truncate(idx, S->t, 1, NULL);
      if (fi) fclose(fi);
    }
    J->ts = vfb_table_truncate(J->path, S->t, 0, NULL);
    vfb_run_log(run, "tfm2d: restarted from %s at t = %.6f s (step %ld)", rp, S->t, S->steps);
  } else {
    J->ts = vfb_table_open(
        J->path,
        "tfm2d time series: plate dp = gas pressure at the plate minus the gas column; "
        "stress = dp + solids normal stress on the plate; W = bed weight per area",
        "t_s dp_plate_Pa dp_over_weight plate_stress_over_weight bed_height_m "
        "solids_volume_m2 max_eps_s dt_s cg_iterations U_m_s g_m_s2");
  }
  if (!J->ts) {
    vfb_run_fail(run, vfb_last_error()[0] ? vfb_last_error() : "cannot write timeseries.dat");
    return VFB_EIO;
  }
  if (J->fields) {
    vfb_out_format fmt;
    vfb_out_format_from_scene(sc, &fmt);
    if ((st = vfb_series_open_format(&J->ser, J->fdir, opt && opt->restart, &fmt))) {
      vfb_run_fail(run, vfb_last_error());
      return st;
    }
    J->ser_open = true;
  }
  return VFB_SUCCESS;
}

/* Steps to run.t_end: the run sums, the time series, the snapshots and the
 * checkpoints at their intervals, the progress line; a signal writes a
 * checkpoint and stops. */
static int job_loop(const vfb_scene *sc, vfb_run *run, const vfb_run_options *opt, tfm2d_job *J) {
  vfb_tfm2d *S = J->S;
  const vfb_tfm2d_params *P = &J->P;
  run_extra *X = &J->X;
  vfb_run_log(
      run,
      "tfm2d: %d x %d cells of %.3g mm, friction %s, U_mf = %.4g m/s (%s), U = %.4g m/s, "
      "A = %.3g mm, f = %.3g Hz (Gamma %.3f), eps_s_cap = %.5f, dt_max = %.3g s, %s limiter",
      P->nx, P->nz, P->h * 1e3, vfb_friction_name(P->friction), P->flow.u_mf, P->flow.u_mf_how,
      P->flow.u, P->vib.amplitude * 1e3, P->vib.frequency, vfb_vibration_gamma(&P->vib),
      P->eps_s_cap, P->dt_max, vfb_scene_str(sc, "tfm2d.limiter"));
  J->buf = malloc(sizeof(double) * 8 * (size_t)P->nx * (size_t)P->nz);
  vfb_progress prog;
  bool show = !(opt && opt->quiet) && vfb_scene_bool(sc, "run.progress") && isatty(2);
  J->t_start = S->t;
  vfb_progress_start(&prog, S->t, J->t_end, show);
  vfb_interrupt_install(); /* SIGINT/SIGTERM: checkpoint, summary, stop after this step */
  double wall0 = vfb_wall_time();
  J->steps0 = S->steps;
  if (S->t == 0) {
    series_row(J->ts, S);
    if (J->fields) write_fields(S, &J->ser, J->buf, &J->write_s);
    X->next_field = J->out_dt;
    X->next_series = J->ser_dt;
  }
  int st = VFB_SUCCESS;
  while (S->t < J->t_end - 1e-12) {
    double stop = fmin(J->t_end, fmin(X->next_field, fmin(X->next_series, X->next_ckpt)));
    if (!J->fields) stop = fmin(J->t_end, fmin(X->next_series, X->next_ckpt));
    double t0 = S->t;
    st = vfb_tfm2d_step(S, stop);
    if (st) break;
    double dp = vfb_tfm2d_plate_dp(S), dtt = S->t - t0;
    X->dp_sum_all += dp * dtt;
    X->dp_w_all += dtt;
    if (S->t > J->avg_from) {
      X->dp_sum += dp * dtt;
      X->dp_w += dtt;
    }
    double me, vol;
    vfb_tfm2d_volume_max(S, &vol, &me);
    if (me > X->max_eps) X->max_eps = me;
    double drift = fabs(vol - S->solids_volume0) / S->solids_volume0;
    if (drift > X->max_drift) X->max_drift = drift;
    if (S->t >= X->next_series - 1e-12) {
      series_row(J->ts, S);
      if (fflush(J->ts) != 0 || ferror(J->ts)) {
        vfb_error_set("cannot write '%s': %s", J->path, strerror(errno ? errno : EIO));
        st = VFB_EIO;
        break;
      }
      X->next_series += J->ser_dt;
    }
    if (J->fields && S->t >= X->next_field - 1e-12) {
      if ((st = write_fields(S, &J->ser, J->buf, &J->write_s))) break;
      X->next_field += J->out_dt;
    }
    if (S->t >= X->next_ckpt - 1e-12) {
      X->next_ckpt += J->ck_dt;
      if ((st = vfb_tfm2d_checkpoint_write(S, J->ckpath, X, sizeof *X))) break;
    }
    char extra[96];
    snprintf(extra, sizeof extra, "dt %.2g s, max eps_s %.4f", S->dt, me);
    vfb_progress_update(&prog, S->t, extra);
    if (vfb_interrupted()) { /* SIGINT/SIGTERM: keep the state and say how to go on */
      if ((st = vfb_tfm2d_checkpoint_write(S, J->ckpath, X, sizeof *X))) break;
      char why[600];
      snprintf(why, sizeof why,
               "interrupted by a signal at t = %.6f s (checkpoint written); resume with "
               "vfb run SCENE --restart %s",
               S->t, vfb_run_dir(run));
      vfb_run_interrupted(run, why);
      st = VFB_EINTR;
      break;
    }
  }
  vfb_progress_end(&prog);
  J->wall = vfb_wall_time() - wall0;
  return st;
}

/* summary.txt: the counts, where the time went, conservation, the pressure
 * drop over the bed weight, the flow. */
static void job_summary(vfb_run *run, const tfm2d_job *J) {
  const vfb_tfm2d *S = J->S;
  const vfb_tfm2d_params *P = &J->P;
  const run_extra *X = &J->X;
  double wall = J->wall;
  long steps = S->steps - J->steps0;
  double cells = (double)P->nx * P->nz;
  vfb_run_summary_num(run, "steps", (double)S->steps);
  vfb_run_summary_num(run, "rejected_steps", (double)S->rejected);
  vfb_run_summary_num(run, "cells", cells);
  vfb_run_summary_num(run, "solver_wall_s", wall);
  if (J->fields) { /* the part of solver_wall_s spent writing snapshots */
    vfb_run_summary_num(run, "fields_write_s", J->write_s);
    vfb_run_summary_num(run, "fields_snapshots", J->ser.count);
  }
  vfb_run_summary_num(run, "cell_updates_per_s", wall > 0 ? cells * steps / wall : 0);
  vfb_run_summary_num(run, "cg_iterations_per_step",
                      S->steps ? (double)S->mg_iterations_all / S->steps : 0);
  /* the Newton count is this process's (not checkpointed): per step of this process */
  vfb_run_summary_num(run, "newton_iterations_per_step",
                      steps ? (double)S->newton_iterations_all / steps : 0);
  vfb_run_summary_num(run, "extra_outer_iterations", (double)S->outer_extra);
  /* where the time went (this process only: a restarted run counts from the restart) */
  for (int k = 0; k < VFB_TFM2D_NPHASES; k++) {
    char key[64];
    snprintf(key, sizeof key, "time_%s_s", vfb_tfm2d_phase_names[k]);
    vfb_run_summary_num(run, key, S->phase_s[k]);
    snprintf(key, sizeof key, "cg_%s", vfb_tfm2d_phase_names[k]);
    vfb_run_summary_num(run, key, (double)S->cg_by_phase[k]);
  }
  vfb_run_summary_num(run, "t_reached_s", S->t);
  vfb_run_summary_num(run, "t_start_s", J->t_start); /* wall_s covers t_start_s .. t_reached_s */
  vfb_run_summary_num(run, "solids_mass_rel_drift", X->max_drift);
  vfb_run_summary_num(run, "max_eps_s", X->max_eps);
  vfb_run_summary_num(run, "eps_s_cap", P->eps_s_cap);
  vfb_run_summary_num(run, "weight_per_area_Pa", vfb_tfm2d_weight(S));
  double W = vfb_tfm2d_weight(S);
  vfb_run_summary_num(run, "dp_over_weight",
                      X->dp_w > 0       ? X->dp_sum / X->dp_w / W
                      : X->dp_w_all > 0 ? X->dp_sum_all / X->dp_w_all / W
                                        : NAN);
  vfb_run_summary_num(run, "average_from_s", X->dp_w > 0 ? J->avg_from : 0);
  vfb_run_summary_num(run, "u_mf_m_s", P->flow.u_mf);
  vfb_run_summary_str(run, "u_mf_how", P->flow.u_mf_how);
  vfb_run_summary_num(run, "U_m_s", P->flow.u);
  vfb_run_summary_num(run, "bed_height_m", vfb_tfm2d_bed_height(S));
  vfb_run_summary_num(run, "plate_stress_over_weight", vfb_tfm2d_plate_stress(S) / W);
  vfb_run_summary_num(run, "max_u_s_m_s", vfb_tfm2d_max_us(S));
  vfb_run_summary_str(run, "friction", vfb_friction_name(P->friction));
}

/* The last checkpoint, how the run ended in the log, the files closed. */
static int job_finish(vfb_run *run, tfm2d_job *J, int st) {
  vfb_tfm2d *S = J->S;
  if (!st) {
    st = vfb_tfm2d_checkpoint_write(S, J->ckpath, &J->X, sizeof J->X);
    if (st) vfb_run_log(run, "tfm2d: %s", vfb_last_error());
  }
  if (st == VFB_EINTR) {
    /* the reason and the checkpoint are in place */
  } else if (st) {
    vfb_run_log(run, "tfm2d: %s", vfb_last_error());
    vfb_run_fail(run, vfb_last_error());
    if (st != VFB_EIO && st != VFB_ENOMEM) st = VFB_ESOLVER;
  } else {
    double cells = (double)J->P.nx * J->P.nz;
    long steps = S->steps - J->steps0;
    vfb_run_log(run,
                "tfm2d: done, t = %.4f s, %ld steps (%ld rejected), %.3g cell-updates/s, max eps_s "
                "%.5f (cap %.5f)",
                S->t, S->steps, S->rejected, J->wall > 0 ? cells * steps / J->wall : 0,
                J->X.max_eps, J->P.eps_s_cap);
  }
  if (J->ser_open) vfb_series_close(&J->ser);
  J->ser_open = false;
  if (vfb_run_check_close(run, J->ts, J->path) && !st) st = VFB_EIO;
  J->ts = NULL;
  return st;
}

static void job_free(tfm2d_job *J) {
  if (J->ser_open) vfb_series_close(&J->ser);
  if (J->ts) fclose(J->ts);
  free(J->buf);
  vfb_tfm2d_free(J->S);
  free(J->identity);
}

static int tfm2d_run(const vfb_scene *sc, vfb_run *run, const vfb_run_options *opt) {
  tfm2d_job J;
  memset(&J, 0, sizeof J);
  int st = job_setup(sc, run, &J);
  if (!st) st = job_open_outputs(sc, run, opt, &J);
  if (st) {
    job_free(&J);
    return st;
  }
  st = job_loop(sc, run, opt, &J);
  job_summary(run, &J);
  st = job_finish(run, &J, st);
  job_free(&J);
  return st;
}

static void tfm2d_check(const vfb_scene *sc, FILE *out) {
  vfb_tfm2d_params P;
  if (vfb_tfm2d_params_from_scene(sc, &P)) {
    fprintf(out, "tfm2d: %s\n", vfb_last_error());
    return;
  }
  fprintf(
      out,
      "tfm2d: grid %d x %d = %ld cells of %.3g mm; dt_max %.3g s; U_mf %.4g m/s (%s); U %.4g m/s; "
      "eps_s_cap %.5f; Gamma %.3f\n",
      P.nx, P.nz, (long)P.nx * P.nz, P.h * 1e3, P.dt_max, P.flow.u_mf, P.flow.u_mf_how, P.flow.u,
      P.eps_s_cap, vfb_vibration_gamma(&P.vib));
}

const vfb_stage vfb_stage_tfm2d = {"tfm2d", tfm2d_run, tfm2d_check, tfm2d_restart_check,
                                   tfm2d_output_bytes};
