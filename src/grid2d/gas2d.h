/**
 * # The gas phase on the 2D grid, given the solids (for CFD-DEM and tests)
 *
 * One implicit step of the gas momentum and continuity when the solids are
 * known (from particles, in the dem stage): on the MAC grid of grid2d.h,
 *
 *     eps_g rho_g (u_g - u_g^n)/dt = -eps_g grad p - beta (u_g - u_s) - eps_g rho_g g z
 *     div(eps_g u_g) = -(eps_g^{n+1} - eps_g^n)/dt
 *
 * with the drag implicit in u_g (u_s given at the faces), gas inertia kept,
 * advection and gas viscosity neglected (small at these Reynolds numbers),
 * periodic in x, inflow U at z = 0 (superficial), p = 0 (gauge) at the top.
 * The pressure is a variable-coefficient Poisson problem solved by
 * multigrid.h. Face gas fractions are the means of the two cells. The
 * tfm2d solver does not call this (it couples both phases per face); it
 * shares the grid and the multigrid.
 */
#ifndef VFB_GRID2D_GAS2D_H
#define VFB_GRID2D_GAS2D_H

#include "grid2d/grid2d.h"
#include "grid2d/multigrid.h"

typedef struct {
  vfb_grid2d g;
  double rho_g;    /* [kg/m^3] */
  double *ug, *wg; /* x-face and z-face gas velocities [m/s] (grid2d fields) */
  double *p;       /* cell gauge pressure [Pa] (grid2d field) */
  vfb_mg *mg;
  double *f, *x; /* work */
  int last_iterations;
} vfb_gas2d;

/* A gas phase at rest on grid g; NULL when out of memory. */
vfb_gas2d *vfb_gas2d_create(const vfb_grid2d *g, double rho_g);
void vfb_gas2d_free(vfb_gas2d *G);
/* One step. eps_g_new/eps_g_old: cell gas fractions (grid2d cell fields,
 * halo filled by the caller or not: this function fills a copy); beta_x,
 * beta_z: drag coefficients at x- and z-faces [kg/(m^3 s)]; us, ws: solids
 * velocities there; U: superficial inflow [m/s]; g: gravity [m/s^2]. */
int vfb_gas2d_step(vfb_gas2d *G, const double *eps_g_new, const double *eps_g_old,
                   const double *beta_x, const double *beta_z, const double *us, const double *ws,
                   double U, double g, double dt, double rtol);

#endif
