/**
 * # U_mf by the decreasing-velocity procedure
 *
 * The paper found U_mf the way an experimenter does: fluidize the bed, lower
 * U slowly, and record the plate pressure drop Delta p(U). On the fluidized
 * branch the gas carries the whole bed, Delta p = W (the bed weight per area,
 * buoyancy removed); on the fixed-bed branch the packing is held by friction
 * and Delta p rises with U as Ergun's law (nearly linearly). U_mf is where the
 * two branches meet, as the paper read it off its Delta p(U) plot: we fit a
 * straight line Delta p = c0 + c1 U (gsl_fit_linear) to the settled
 * fixed-bed samples nearest the knee (0.3 W_fl < Delta p < 0.85 W_fl, no face
 * inside the bed faster than 1 mm/s: the bed has collapsed and creeps) and
 * intersect it with the fluidized level W_fl (the mean Delta p of the samples
 * above 1.2 U_mf). The bed's mean packing eps_s,mf comes from a line
 * eps_mean(U) through the same samples, at U_mf. A line near the knee rather
 * than a quadratic through the origin: the fixed bed still compacts a little
 * as U falls, which bends Delta p(U) more than Ergun's inertial term does.
 *
 * Because each frictional model packs the bed differently when the gas stops
 * carrying it (the proposed model near eps_s,max - delta + (W/A_pc)^(1/n_pc),
 * Schaeffer above eps_s,max, S&S where p_c = W), U_mf differs between models.
 *
 * `vfb_umf_auto` (flow.u_mf_model = auto) runs this procedure for a scene's
 * material and frictional model in a coarse column (column1d.umf_cells,
 * column1d.umf_ramp_time), from u_start_over_umf times the Wen-Yu U_mf down
 * to 0, with the strain-rate floor zeta_min raised to column1d.umf_zeta_min
 * (1 1/s: with the default 1e-3 the proposed model's column takes 25 times
 * longer, for a U_mf 0.2 % lower). Nothing is cached: each call measures
 * again (about a second). `vfb_column1d_flow_from_scene` is where a stage's
 * parameters get their flow: it measures U_mf when the scene says auto and
 * hands the number to the closures' flow (vfb_flow_from_scene_umf).
 */
#include "column1d/column1d.h"

#include "core/constants.h"
#include "core/status.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_multifit.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The fixed-bed branch: samples with dp between these fractions of the
 * fluidized level (below the knee, where the bed has settled). */
#define VFB_UMF_FIXED_MIN 0.05
#define VFB_UMF_FIXED_MAX 0.85
/* The line is fitted near the knee: dp above this fraction (if 5 samples are
 * there; else from VFB_UMF_FIXED_MIN) */
#define VFB_UMF_KNEE_MIN 0.3
/* ... and where no face inside the bed moves faster than this [m/s] (the bed has collapsed
 * and creeps: no loose regions left from the fluidized state) */
#define VFB_UMF_SETTLED 1e-3

/* Is sample k on the settled fixed-bed branch? */
static int on_fixed_branch(const vfb_umf_result *r, int k, double level) {
  return r->u[k] > 0 && r->dp[k] < VFB_UMF_FIXED_MAX * level &&
         r->dp[k] > VFB_UMF_FIXED_MIN * level && r->speed[k] < VFB_UMF_SETTLED;
}

typedef struct {
  vfb_umf_result *r;
  long cap;
} umf_ctx;

static int umf_sample(void *user, double t, const double *y, const vfb_column_diag *d) {
  (void)t;
  (void)y;
  umf_ctx *u = user;
  vfb_umf_result *r = u->r;
  if (r->npoints == u->cap) {
    u->cap = u->cap ? 2 * u->cap : 512;
    double *a = realloc(r->u, sizeof(double) * (size_t)u->cap);
    if (a) r->u = a;
    double *b = realloc(r->dp, sizeof(double) * (size_t)u->cap);
    if (b) r->dp = b;
    double *e = realloc(r->eps_mean, sizeof(double) * (size_t)u->cap);
    if (e) r->eps_mean = e;
    double *v = realloc(r->speed, sizeof(double) * (size_t)u->cap);
    if (v) r->speed = v;
    if (!a || !b || !e || !v) return 1;
  }
  r->u[r->npoints] = d->u;
  r->dp[r->npoints] = d->dp_gas;
  r->eps_mean[r->npoints] = d->eps_mean;
  r->speed[r->npoints] = d->bed_speed;
  r->npoints++;
  return 0;
}

void vfb_umf_result_free(vfb_umf_result *r) {
  free(r->u);
  free(r->dp);
  free(r->eps_mean);
  free(r->speed);
  r->u = r->dp = r->eps_mean = r->speed = NULL;
}

/* The settled fixed-bed samples nearest the knee: dp in [lo, hi] level. */
static int collect(const vfb_umf_result *r, double level, double lo, double *xu, double *ydp,
                   double *ye) {
  int m = 0;
  for (int k = 0; k < r->npoints; k++)
    if (on_fixed_branch(r, k, level) && r->dp[k] >= lo * level) {
      xu[m] = r->u[k];
      ydp[m] = r->dp[k];
      ye[m] = r->eps_mean[k];
      m++;
    }
  return m;
}

/* A straight line dp = c0 + c1 U through the fixed-bed samples, intersected
 * with `level`; eps_s,mf from a line eps_mean(U) through the same samples. */
static int fixed_branch(const vfb_umf_result *r, double level, double *xu, double *ydp, double *ye,
                        double *u_mf, double *eps_mf, double *slope, double *intercept) {
  int m = collect(r, level, VFB_UMF_KNEE_MIN, xu, ydp, ye);
  if (m < 5) m = collect(r, level, VFB_UMF_FIXED_MIN, xu, ydp, ye);
  if (m < 3)
    VFB_ERROR(VFB_EMAXITER,
              "umf: only %d settled samples on the fixed-bed branch; hint: a slower ramp "
              "(column1d.umf_ramp_time or run.t_end)",
              m);
  double c0, c1, cov00, cov01, cov11, sumsq;
  int gs = gsl_fit_linear(xu, 1, ydp, 1, (size_t)m, &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
  if (gs != GSL_SUCCESS)
    VFB_ERROR(VFB_EMAXITER, "umf: gsl_fit_linear failed: %s", gsl_strerror(gs));
  if (!(c1 > 0)) VFB_ERROR(VFB_EMAXITER, "umf: the fixed-bed branch does not rise with U");
  *u_mf = (level - c0) / c1;
  *slope = c1;
  *intercept = c0;
  gs = gsl_fit_linear(xu, 1, ye, 1, (size_t)m, &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
  if (gs != GSL_SUCCESS)
    VFB_ERROR(VFB_EMAXITER, "umf: gsl_fit_linear failed: %s", gsl_strerror(gs));
  *eps_mf = m > 1 ? c0 + c1 * *u_mf : ye[0];
  return VFB_SUCCESS;
}

int vfb_umf_analyze(vfb_umf_result *r, double w) {
  if (r->npoints < 10) VFB_ERROR(VFB_EMAXITER, "umf: too few samples (%d)", r->npoints);
  size_t bytes = sizeof(double) * (size_t)r->npoints;
  double *xu = malloc(bytes), *ydp = malloc(bytes), *ye = malloc(bytes);
  int st = VFB_SUCCESS;
  if (!xu || !ydp || !ye) {
    vfb_error_set("umf: out of memory");
    st = VFB_ENOMEM;
    goto done;
  }
  double u1, e1, slope, icpt;
  if ((st = fixed_branch(r, w, xu, ydp, ye, &u1, &e1, &slope, &icpt))) goto done;
  /* the fluidized branch: mean dp of the samples above 1.2 u1 */
  double sum = 0.0;
  int nf = 0;
  for (int k = 0; k < r->npoints; k++)
    if (r->u[k] > 1.2 * u1) {
      sum += r->dp[k];
      nf++;
    }
  r->weight = nf > 3 ? sum / nf : w;
  st = fixed_branch(r, r->weight, xu, ydp, ye, &r->u_mf, &r->eps_s_mf, &r->slope, &r->intercept);
done:
  free(xu);
  free(ydp);
  free(ye);
  return st;
}

int vfb_column_umf(const vfb_column *c0, double u_start, double ramp_time, vfb_umf_result *r) {
  memset(r, 0, sizeof *r);
  vfb_column c = *c0;
  c.flow.mode = VFB_FLOW_RAMP;
  c.flow.u_start = u_start;
  c.flow.u = 0.0;
  c.flow.t_end = ramp_time;
  umf_ctx ctx = {r, 0};
  vfb_column_integration in = {ramp_time, ramp_time / 500.0, umf_sample, &ctx, NULL, 0.0};
  VFB_TRY(vfb_column_integrate(&c, &in, NULL, &r->stats));
  return vfb_umf_analyze(r, c.weight);
}

int vfb_umf_auto(const vfb_scene *sc, double *u_mf, double *eps_s_mf) {
  vfb_umf_params up;
  vfb_umf_from_scene(sc, &up);
  double u_wy = vfb_umf_wen_yu(&up);
  vfb_flow flow;
  memset(&flow, 0, sizeof flow);
  flow.mode = VFB_FLOW_CONSTANT;
  flow.u_mf = u_wy;
  vfb_column c;
  VFB_TRY(vfb_column_from_scene(sc, &flow, &c));
  c.n_cells = (int)vfb_scene_int(sc, "column1d.umf_cells");
  c.fric.zeta_min = fmax(c.fric.zeta_min, vfb_scene_num(sc, "column1d.umf_zeta_min"));
  c.dz = c.length / c.n_cells;
  vfb_vibration none = {0.0, 0.0};
  c.vib = none;
  vfb_umf_result r;
  int st = vfb_column_umf(&c, vfb_scene_num(sc, "flow.u_start_over_umf") * u_wy,
                          vfb_scene_num(sc, "column1d.umf_ramp_time"), &r);
  vfb_umf_result_free(&r);
  if (st) {
    char msg[1024];
    snprintf(msg, sizeof msg, "%s", vfb_last_error());
    return vfb_scene_fail(sc, "flow.u_mf_model",
                          "u_mf_model = auto: the decreasing-U column failed (%s); allowed: "
                          "wen_yu, ergun, value, or auto with other column1d.umf_* keys",
                          msg);
  }
  *u_mf = r.u_mf;
  *eps_s_mf = r.eps_s_mf;
  return VFB_SUCCESS;
}

int vfb_column1d_flow_from_scene(const vfb_scene *sc, vfb_flow *flow) {
  if (!vfb_scene_is(sc, "flow.u_mf_model", "auto")) return vfb_flow_from_scene(sc, flow);
  double u_mf = NAN, eps_s_mf = NAN;
  VFB_TRY(vfb_umf_auto(sc, &u_mf, &eps_s_mf));
  return vfb_flow_from_scene_umf(sc, u_mf, eps_s_mf, "measured", flow);
}
