/**
 * # U_mf of a DEM bed, measured as the paper did: decreasing U, watching Δp
 *
 * With `dem.protocol = umf` the run starts at U_0 = dem.umf_u_start_over_umf
 * U_mf,ref (fluidized; U_mf,ref is the scene's flow.u_mf, Wen-Yu by default)
 * and lowers the inflow in dem.umf_levels equal steps to
 * dem.umf_u_end_over_umf U_mf,ref, each step lasting run.t_end / levels. The
 * plate pressure drop of the coupled gas (minus the gas column's own weight
 * rho_g g H) is averaged over the second half of each step and divided by the
 * bed weight per area W = m g / (L_x L_y):
 *
 *   - fluidized steps: Δp/W on a plateau P (about 1: the gas carries the bed);
 *   - fixed-bed steps: Δp/W falls on a straight line with U (Ergun's linear
 *     term dominates at Re_p ~ 1).
 *
 * U_mf is the knee: the intersection of the straight line fitted
 * (gsl_fit_linear; through the origin when only one step is on it) to the
 * steps with Δp/W < VFB_DEM_UMF_FIXED P, and the plateau P, the mean of the
 * fastest third of the steps (fluidized by construction). The packing of the slowest step (bulk eps_s, see stage.c) gives
 * Ergun's U_mf at the measured packing for comparison.
 *
 * Outputs: umf.dat (one row a step), umf.gp + umf.png (gnuplot), summary keys
 * u_mf, u_mf_wen_yu, u_mf_ergun_at_packing, eps_s_packed, dp_plateau_over_weight.
 */
#include "dem/umf.h"

#include "closures/closures.h"
#include "core/output.h"
#include "core/status.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A step belongs to the fixed-bed line when its Δp/W is below this share of
 * the plateau (the knee's rounded part is left out). */
#define VFB_DEM_UMF_FIXED 0.7

double vfb_dem_umf_u(const vfb_dem_umf *u, double t) {
  int k = (int)floor(t / u->t_level);
  if (k < 0) k = 0;
  if (k >= u->levels) k = u->levels - 1;
  return vfb_dem_umf_level_u(u, k);
}

double vfb_dem_umf_level_u(const vfb_dem_umf *u, int k) {
  if (u->levels < 2) return u->u_start;
  return u->u_start + (u->u_end - u->u_start) * k / (u->levels - 1);
}

int vfb_dem_umf_init(vfb_dem_umf *u, int levels, double u_start, double u_end, double t_end) {
  memset(u, 0, sizeof *u);
  u->levels = levels;
  u->u_start = u_start;
  u->u_end = u_end;
  u->t_level = t_end / levels;
  u->dp = calloc((size_t)levels, sizeof(double));
  u->eps = calloc((size_t)levels, sizeof(double));
  u->h = calloc((size_t)levels, sizeof(double));
  u->n_dp = calloc((size_t)levels, sizeof(int));
  u->n_bed = calloc((size_t)levels, sizeof(int));
  if (!u->dp || !u->eps || !u->h || !u->n_dp || !u->n_bed) {
    vfb_dem_umf_free(u);
    VFB_ERROR(VFB_ENOMEM, "dem: out of memory for the U_mf steps");
  }
  return VFB_SUCCESS;
}

void vfb_dem_umf_free(vfb_dem_umf *u) {
  free(u->dp);
  free(u->eps);
  free(u->h);
  free(u->n_dp);
  free(u->n_bed);
  memset(u, 0, sizeof *u);
}

/* Which step t is in, and whether it is in that step's averaging half (-1: no). */
static int averaging_level(const vfb_dem_umf *u, double t) {
  int k = (int)floor(t / u->t_level);
  if (k < 0 || k >= u->levels) return -1;
  return t - k * u->t_level >= 0.5 * u->t_level ? k : -1;
}

void vfb_dem_umf_add_dp(vfb_dem_umf *u, double t, double dp) {
  int k = averaging_level(u, t);
  if (k < 0) return;
  u->dp[k] += dp;
  u->n_dp[k]++;
}

void vfb_dem_umf_add_bed(vfb_dem_umf *u, double t, double h_bed, double eps_s) {
  int k = averaging_level(u, t);
  if (k < 0 || !isfinite(eps_s)) return;
  u->h[k] += h_bed;
  u->eps[k] += eps_s;
  u->n_bed[k]++;
}

int vfb_dem_umf_finish(vfb_dem_umf *u, const vfb_umf_params *up, double weight_per_area,
                       double dp_gas_column, double u_mf_ref, const char *dir) {
  int L = u->levels;
  if (L < 1) VFB_ERROR(VFB_EINVAL, "dem: %d U_mf steps; allowed: >= 1", L);
  double *x = malloc(sizeof(double) * (size_t)L), *y = malloc(sizeof(double) * (size_t)L);
  double *ratio = malloc(sizeof(double) * (size_t)L);
  if (!x || !y || !ratio) {
    free(x);
    free(y);
    free(ratio);
    VFB_ERROR(VFB_ENOMEM, "dem: out of memory for the U_mf fit");
  }
  for (int k = 0; k < L; k++)
    ratio[k] = u->n_dp[k] ? (u->dp[k] / u->n_dp[k] - dp_gas_column) / weight_per_area : NAN;
  /* plateau: the median of the fastest third of the steps (they start
   * fluidized; the median ignores a first step still settling in) */
  int n_top = (L + 2) / 3, np = 0;
  for (int k = 0; k < n_top; k++)
    if (isfinite(ratio[k])) y[np++] = ratio[k];
  double plateau = NAN;
  if (np > 0) {
    gsl_sort(y, 1, (size_t)np);
    plateau = gsl_stats_median_from_sorted_data(y, 1, (size_t)np);
  }
  int m = 0;
  for (int k = 0; k < L; k++)
    if (isfinite(ratio[k]) && ratio[k] < VFB_DEM_UMF_FIXED * plateau) {
      x[m] = vfb_dem_umf_level_u(u, k);
      y[m] = ratio[k];
      m++;
    }
  double c0 = 0, c1 = NAN, cov00, cov01, cov11, sumsq;
  if (m >= 2) {
    int gs = gsl_fit_linear(x, 1, y, 1, (size_t)m, &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
    if (gs != GSL_SUCCESS) c1 = NAN;
  } else if (m == 1) {
    c1 = y[0] / x[0];
  }
  u->plateau = plateau;
  u->slope = c1;
  u->intercept = c0;
  u->fixed_steps = m;
  u->u_mf = c1 > 0 ? (plateau - c0) / c1 : NAN;
  /* packing of the slowest step with a bed sample */
  u->eps_packed = NAN;
  for (int k = L - 1; k >= 0; k--)
    if (u->n_bed[k]) {
      u->eps_packed = u->eps[k] / u->n_bed[k];
      break;
    }
  u->u_mf_wen_yu = vfb_umf_wen_yu(up);
  u->u_mf_ergun = isfinite(u->eps_packed) ? vfb_umf_ergun(up, u->eps_packed) : NAN;

  char path[4200];
  snprintf(path, sizeof path, "%s/umf.dat", dir);
  FILE *f = vfb_table_open(path,
                           "vfb dem U_mf by decreasing U: step means over the second half of "
                           "each step; dp = plate pressure drop minus the gas column's weight",
                           "U_m_s U_over_umf_ref dp_Pa dp_over_W h_bed_m eps_s_bulk");
  if (!f) {
    free(x);
    free(y);
    free(ratio);
    VFB_ERROR(VFB_EIO, "%s: cannot write", path);
  }
  for (int k = 0; k < L; k++) {
    double uk = vfb_dem_umf_level_u(u, k);
    fprintf(f, "%.6g %.6g %.6g %.6g %.6g %.6g\n", uk, uk / u_mf_ref,
            u->n_dp[k] ? u->dp[k] / u->n_dp[k] - dp_gas_column : NAN, ratio[k],
            u->n_bed[k] ? u->h[k] / u->n_bed[k] : NAN, u->n_bed[k] ? u->eps[k] / u->n_bed[k] : NAN);
  }
  fclose(f);
  free(x);
  free(y);
  free(ratio);

  FILE *g = vfb_gp_open(dir, "umf", 800, 560, "font 'sans,11'",
                        "U_mf of a vfb dem bed by decreasing U (vfb run, dem.protocol = umf)");
  if (!g) return VFB_EIO;
  fprintf(g,
          "set xlabel 'U [cm/s]'\nset ylabel '{/Symbol D}p / W'\n"
          "set key bottom right\nset grid\nset yrange [0:*]\n"
          "plateau = %.9g; a = %.9g; b = %.9g; umf = %.9g\n"
          "set arrow from umf*100, graph 0 to umf*100, graph 1 nohead dt 2 lc rgb 'gray40'\n"
          "set label sprintf('U_{mf} = %%.2f cm/s', umf*100) at umf*100, graph 0.08 offset 0.5,0\n"
          "plot 'umf.dat' using ($1*100):4 with linespoints pt 7 lc rgb '#1f77b4' title "
          "'DEM, decreasing U', \\\n"
          "     (x/100 <= umf ? b + a*x/100 : 1/0) lc rgb '#d62728' title 'fixed-bed line', \\\n"
          "     (x/100 >= umf ? plateau : 1/0) lc rgb '#2ca02c' title 'plateau', \\\n"
          "     1 dt 3 lc rgb 'black' title '{/Symbol D}p = W'\n",
          u->plateau, isfinite(u->slope) ? u->slope : 0.0, u->intercept,
          isfinite(u->u_mf) ? u->u_mf : 0.0);
  fclose(g);
  return VFB_SUCCESS;
}
