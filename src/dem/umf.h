/**
 * # U_mf of a DEM bed by decreasing U (dem.protocol = umf); see umf.c
 */
#ifndef VFB_DEM_UMF_H
#define VFB_DEM_UMF_H

#include "closures/closures.h"

typedef struct {
  int levels;
  double u_start, u_end, t_level; /* [m/s], [m/s], [s] */
  /* sums over the second half of each step */
  double *dp, *eps, *h;
  int *n_dp, *n_bed;
  /* results (vfb_dem_umf_finish) */
  double plateau, slope, intercept; /* Δp/W plateau; fixed-bed line b + a U (a [s/m]) */
  int fixed_steps;
  double u_mf, u_mf_wen_yu, u_mf_ergun, eps_packed;
} vfb_dem_umf;

int vfb_dem_umf_init(vfb_dem_umf *u, int levels, double u_start, double u_end, double t_end);
void vfb_dem_umf_free(vfb_dem_umf *u);
/* Inflow at time t, and of step k [m/s]. */
double vfb_dem_umf_u(const vfb_dem_umf *u, double t);
double vfb_dem_umf_level_u(const vfb_dem_umf *u, int k);
/* Samples: the plate pressure (gauge to the top of the grid) [Pa]; bed height and bulk eps_s. */
void vfb_dem_umf_add_dp(vfb_dem_umf *u, double t, double dp);
void vfb_dem_umf_add_bed(vfb_dem_umf *u, double t, double h_bed, double eps_s);
/* The knee fit, umf.dat and umf.gp into dir. W: bed weight per area [Pa];
 * dp_gas_column: rho_g g H of the gas grid [Pa], subtracted from the plate
 * pressure. */
int vfb_dem_umf_finish(vfb_dem_umf *u, const vfb_umf_params *up, double weight_per_area,
                       double dp_gas_column, double u_mf_ref, const char *dir);

#endif
