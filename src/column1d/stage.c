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
 *     cvode.txt    CVODE's statistics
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

#include "core/constants.h"
#include "core/output.h"
#include "core/stage.h"
#include "core/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  const vfb_column *col;
  vfb_run *run;
  FILE *series, *column;
  double mass0, max_drift, max_eps;
  double t_avg0;
  double sum_dp, sum_sigma, sum_surface;
  long n_avg;
  vfb_progress prog;
  /* ramp samples */
  int ramp;
  long nr, cap;
  double *ru, *rdp, *reps, *rspeed;
} run_ctx;

static int sample_cb(void *user, double t, const double *y, const vfb_column_diag *d) {
  run_ctx *r = user;
  const vfb_column *c = r->col;
  if (t == 0) r->mass0 = d->mass;
  double drift = fabs(d->mass - r->mass0) / r->mass0;
  if (drift > r->max_drift) r->max_drift = drift;
  if (d->max_eps > r->max_eps) r->max_eps = d->max_eps;
  if (r->series)
    fprintf(r->series, "%.6f %.6g %.6g %.6g %.6g %.6g %.6g %.6g %.6g %.6g %.3e %ld\n", t, d->u, d->g,
            d->dp_gas, d->dp_gas / c->weight, d->sigma_plate, d->surface, d->bottom, d->eps_mean,
            d->max_eps, drift, d->steps);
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
  if (r->ramp) {
    if (r->nr == r->cap) {
      r->cap = r->cap ? 2 * r->cap : 1024;
      r->ru = realloc(r->ru, sizeof(double) * (size_t)r->cap);
      r->rdp = realloc(r->rdp, sizeof(double) * (size_t)r->cap);
      r->reps = realloc(r->reps, sizeof(double) * (size_t)r->cap);
      r->rspeed = realloc(r->rspeed, sizeof(double) * (size_t)r->cap);
      if (!r->ru || !r->rdp || !r->reps || !r->rspeed) return 1;
    }
    r->ru[r->nr] = d->u;
    r->rdp[r->nr] = d->dp_gas;
    r->reps[r->nr] = d->eps_mean;
    r->rspeed[r->nr] = d->bed_speed;
    r->nr++;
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
      fprintf(f, "%.6g %.6g %.6g %.6g %.3g\n", u.u[k], u.dp[k], u.dp[k] / c->weight,
              u.eps_mean[k], u.speed[k]);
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
    f = fopen(vfb_run_path(run, "umf.gp", path, sizeof path), "w");
    if (f) {
      fprintf(f,
              "# Delta p against U while U is lowered (vfb column1d); edit and run: gnuplot "
              "umf.gp\n"
              "set terminal pngcairo size 800,560 font ',11'\nset output 'umf.png'\n"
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
  VFB_TRY(vfb_flow_from_scene(sc, &flow));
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
  r.col = &col;
  r.run = run;
  double t_end = vfb_scene_num(sc, "run.t_end");
  r.t_avg0 = vfb_scene_num(sc, "column1d.average_from") * t_end;
  r.ramp = flow.mode == VFB_FLOW_RAMP && flow.u < flow.u_start;
  r.series = vfb_table_open(vfb_run_path(run, "series.dat", path, sizeof path),
                            "column1d time series; dp_gas: plate gas pressure drop without gas "
                            "hydrostatics [Pa]; W = bed weight per area",
                            "t U g dp_gas dp_over_weight sigma_plate surface bottom eps_mean "
                            "max_eps mass_rel_drift cvode_steps");
  r.column = vfb_table_open(vfb_run_path(run, "column.dat", path, sizeof path),
                            "eps_s(z,t): one block per sample time [s, m, -, Pa, m/s]",
                            "t z eps_s sigma w_s");
  if (!r.series || !r.column) {
    if (r.series) fclose(r.series);
    if (r.column) fclose(r.column);
    VFB_ERROR(VFB_EIO, "column1d: cannot write into %s", vfb_run_dir(run));
  }
  vfb_progress_start(&r.prog, 0.0, t_end,
                     !opt->quiet && vfb_scene_bool(sc, "run.progress"));
  double *y_end = malloc(sizeof(double) * (size_t)vfb_column_size(&col));
  vfb_column_integration in = {t_end, vfb_scene_num(sc, "column1d.sample_interval"), sample_cb,
                               &r, NULL};
  vfb_column_stats stats;
  int st = y_end ? vfb_column_integrate(&col, &in, y_end, &stats) : VFB_ENOMEM;
  vfb_progress_end(&r.prog);
  fclose(r.series);
  fclose(r.column);
  if (y_end) put_stats(run, &stats);
  vfb_run_summary_num(run, "solids_mass_rel_drift", r.max_drift);
  vfb_run_summary_num(run, "max_eps_s", r.max_eps);
  vfb_run_summary_num(run, "eps_s_cap", col.eps_s_cap);
  vfb_run_summary_num(run, "weight_per_area", col.weight);
  vfb_run_summary_num(run, "u_mf", flow.u_mf);
  vfb_run_summary_str(run, "friction", vfb_friction_name(col.fric_model));
  double period = col.vib.amplitude > 0 ? 1.0 / col.vib.frequency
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
  free(y_end);
  if (st == VFB_SUCCESS && r.ramp) st = umf_report(sc, run, &col, &r);
  if (vfb_scene_bool(sc, "column1d.figures") && vfb_gnuplot_available() &&
      vfb_column1d_figures(&col, vfb_run_dir(run), t_end, period))
    vfb_run_log(run, "column1d.gp: gnuplot failed (the data are in column.dat, series.dat)");
  free(r.ru);
  free(r.rdp);
  free(r.reps);
  free(r.rspeed);
  if (st) {
    vfb_run_log(run, "%s", vfb_last_error());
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

const vfb_stage vfb_stage_column1d = {"column1d", column1d_run, column1d_check};
