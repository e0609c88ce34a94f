/**
 * # Integrating the column with CVODE
 *
 * In the shape of SUNDIALS' `cvAdvDiff_bnd.c`: BDF, Newton iterations, a band
 * matrix with half-bandwidths mu = ml = 2 (column1d.h) and the band direct
 * solver; the Jacobian by CVODE's band difference quotients (mu + ml + 1 = 5
 * right-hand sides per Jacobian, whatever N). Scalar tolerances from the
 * scene. Every SUNDIALS call is checked; handles start NULL and are freed in
 * reverse order under one label.
 *
 * The run is cut into sample intervals: after each, the state is checked (no
 * NaN, eps_s <= eps_s_cap) and handed to the sampler. A failure leaves the
 * samples already delivered (and the files the sampler wrote) intact.
 */
#include "column1d/column1d.h"

#include "core/run.h"
#include "core/status.h"

#include <cvode/cvode.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunmatrix/sunmatrix_band.h>

static int rhs_cb(realtype t, N_Vector y, N_Vector ydot, void *user) {
  const vfb_column *c = user;
  return vfb_column_rhs(c, t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
}

/* CVODE's own messages are folded into our one-line failure message. */
static void err_cb(int code, const char *module, const char *function, char *msg, void *user) {
  (void)code;
  char *buf = user;
  snprintf(buf, 512, "%s/%s: %s", module, function, msg);
}

#define CHECK_FLAG(call)                                                                           \
  do {                                                                                             \
    int flag_ = (call);                                                                            \
    if (flag_ < 0) {                                                                               \
      vfb_error_set("%s failed with flag %d", #call, flag_);                                       \
      status = VFB_ESOLVER;                                                                        \
      goto cleanup;                                                                                \
    }                                                                                              \
  } while (0)

#define CHECK_NULL(ptr, what)                                                                      \
  do {                                                                                             \
    if (!(ptr)) {                                                                                  \
      vfb_error_set("%s returned NULL", what);                                                     \
      status = VFB_ENOMEM;                                                                         \
      goto cleanup;                                                                                \
    }                                                                                              \
  } while (0)

/* The state check after each sample: NaN or overpacking stops the run. */
static int check_state(const vfb_column *c, double t, const double *y) {
  int n = vfb_column_size(c);
  for (int k = 0; k < n; k++) {
    if (!isfinite(y[k])) {
      int cell = k % 2 == 0 ? k / 2 : (k + 1) / 2;
      VFB_ERROR(VFB_ESOLVER,
                "column1d: %s = %g in %s %d at t = %.6g s; hint: lower column1d.rtol or "
                "raise column1d.cells",
                k % 2 == 0 ? "eps_s" : "w_s", y[k], k % 2 == 0 ? "cell" : "face", cell, t);
    }
  }
  for (int i = 0; i < c->n_cells; i++) {
    if (y[2 * i] > c->eps_s_cap)
      VFB_ERROR(VFB_ESOLVER,
                "column1d: eps_s = %.6f in cell %d (z = %.4g m) at t = %.6g s exceeds "
                "eps_s_cap = %.6f (%s: p_f of a bed at rest = %g x its weight); hint: the "
                "frictional pressure cannot hold this packing: lower the initial eps_s, the "
                "driving, or column1d.rtol",
                y[2 * i], i, (i + 0.5) * c->dz, t, c->eps_s_cap, vfb_friction_name(c->fric_model),
                c->cap_factor);
  }
  return VFB_SUCCESS;
}

int vfb_column_integrate(const vfb_column *c, const vfb_column_integration *in, double *y_end,
                         vfb_column_stats *stats) {
  int status = VFB_SUCCESS;
  SUNContext ctx = NULL;
  N_Vector y = NULL;
  SUNMatrix a = NULL;
  SUNLinearSolver ls = NULL;
  void *mem = NULL;
  char cv_msg[512] = "";
  double wall0 = vfb_wall_time();
  int n = vfb_column_size(c);
  memset(stats, 0, sizeof *stats);

  CHECK_FLAG(SUNContext_Create(NULL, &ctx));
  y = N_VNew_Serial(n, ctx);
  CHECK_NULL(y, "N_VNew_Serial");
  double *yv = N_VGetArrayPointer(y);
  if (in->y0)
    memcpy(yv, in->y0, sizeof(double) * (size_t)n);
  else
    vfb_column_initial(c, yv);
  if ((status = check_state(c, in->t0, yv))) goto cleanup;
  vfb_column_diag d;
  vfb_column_diagnose(c, in->t0, yv, &d);
  d.steps = 0;
  if (in->sample && in->sample(in->user, in->t0, yv, &d)) goto cleanup;

  mem = CVodeCreate(CV_BDF, ctx);
  CHECK_NULL(mem, "CVodeCreate");
  CHECK_FLAG(CVodeSetErrHandlerFn(mem, err_cb, cv_msg));
  CHECK_FLAG(CVodeInit(mem, rhs_cb, in->t0, y));
  CHECK_FLAG(CVodeSetUserData(mem, (void *)c));
  CHECK_FLAG(CVodeSStolerances(mem, c->rtol, c->atol));
  a = SUNBandMatrix(n, 2, 2, ctx);
  CHECK_NULL(a, "SUNBandMatrix");
  ls = SUNLinSol_Band(y, a, ctx);
  CHECK_NULL(ls, "SUNLinSol_Band");
  CHECK_FLAG(CVodeSetLinearSolver(mem, ls, a));
  CHECK_FLAG(CVodeSetMaxNumSteps(mem, c->max_steps));
  CHECK_FLAG(CVodeSetStopTime(mem, in->t_end));

  double t = in->t0;
  long nsample = (long)ceil(in->t_end / in->sample_interval - 1e-9);
  long k0 = (long)floor(in->t0 / in->sample_interval + 1e-9);
  for (long k = k0 + 1; k <= nsample; k++) {
    double tout = k == nsample ? in->t_end : k * in->sample_interval;
    if (tout <= t) continue;
    int flag = CVode(mem, tout, y, &t, CV_NORMAL);
    if (flag < 0) {
      char *name = CVodeGetReturnFlagName(flag);
      vfb_error_set("column1d: CVODE failed at t = %.9g s with flag %d (%s)%s%s; hint: a "
                    "feasible column1d.rtol/atol (1e-8..1e-3), more column1d.max_steps",
                    t, flag, name ? name : "?", cv_msg[0] ? ": " : "", cv_msg);
      free(name);
      status = VFB_ESOLVER;
      goto cleanup;
    }
    if ((status = check_state(c, t, yv))) goto cleanup;
    vfb_column_diagnose(c, t, yv, &d);
    if (CVodeGetNumSteps(mem, &d.steps) != CV_SUCCESS) d.steps = -1;
    if (in->sample && in->sample(in->user, t, yv, &d)) break;
    if (vfb_interrupted() && k < nsample) { /* SIGINT/SIGTERM: stop at this sample */
      vfb_error_set("column1d: interrupted by a signal at t = %.9g s", t);
      status = VFB_EINTR;
      goto cleanup;
    }
  }

cleanup:
  if (mem) {
    /* statistics, also of a failed run */
    long v;
    if (CVodeGetNumSteps(mem, &v) == CV_SUCCESS) stats->steps = v;
    if (CVodeGetNumRhsEvals(mem, &v) == CV_SUCCESS) stats->rhs_evals = v;
    if (CVodeGetNumLinRhsEvals(mem, &v) == CV_SUCCESS) stats->rhs_evals_jac = v;
    if (CVodeGetNumJacEvals(mem, &v) == CV_SUCCESS) stats->jac_evals = v;
    if (CVodeGetNumNonlinSolvIters(mem, &v) == CV_SUCCESS) stats->nonlin_iters = v;
    if (CVodeGetNumNonlinSolvConvFails(mem, &v) == CV_SUCCESS) stats->nonlin_fails = v;
    if (CVodeGetNumErrTestFails(mem, &v) == CV_SUCCESS) stats->err_fails = v;
  }
  if (y_end && y) memcpy(y_end, N_VGetArrayPointer(y), sizeof(double) * (size_t)n);
  stats->wall_s = vfb_wall_time() - wall0;
  CVodeFree(&mem);           /* the integrator */
  if (ls) SUNLinSolFree(ls); /* the band solver */
  if (a) SUNMatDestroy(a);   /* the band matrix */
  if (y) N_VDestroy(y);      /* the state */
  if (ctx) SUNContext_Free(&ctx);
  return status;
}
