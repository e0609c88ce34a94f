/**
 * # tfm2d: The multigrid-CG solves of a step (steps 2, 4, 5, 7): setup, tolerance and the message of a failure
 * (the algorithm: tfm2d.h)
 */
#include "tfm2d/tfm2d_internal.h"

#include <stdio.h>

/* One multigrid-CG solve of mg with right-hand side f; the CG iterations are
 * added to *iterations (not to S: the predictor runs two solves at once). */
int tfm2d_mg_solve_setup(const vfb_tfm2d *S, vfb_mg *mg, const char *what, const double *f,
                         double *x, double rtol, long *iterations, double *fnorm, bool diag_only) {
  vfb_mg_report rep = {0, 0, 0, 0};
  VFB_TRY(diag_only ? vfb_mg_setup_diag(mg) : vfb_mg_setup(mg));
  int st = vfb_mg_solve(mg, f, x, rtol, 0.0, S->P.mg_max_iter, &rep);
  *iterations += rep.iterations;
  if (fnorm) *fnorm = rep.fnorm;
  if (st) {
    char msg[300];
    snprintf(msg, sizeof msg, "%s solve: %s", what, vfb_last_error());
    vfb_error_set("%s", msg);
  }
  return st;
}

int tfm2d_mg_solve_f(const vfb_tfm2d *S, vfb_mg *mg, const char *what, const double *f, double *x,
                     double rtol, long *iterations, double *fnorm) {
  return tfm2d_mg_solve_setup(S, mg, what, f, x, rtol, iterations, fnorm, false);
}

int tfm2d_mg_solve(vfb_tfm2d *S, vfb_mg *mg, const char *what, double *x, double rtol) {
  return tfm2d_mg_solve_f(S, mg, what, S->buf_f, x, rtol, &S->mg_iterations, NULL);
}
