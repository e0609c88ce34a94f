/**
 * # CFD-DEM: the particles coupled to the tfm2d gas solver (gas2d.h)
 *
 * Unresolved CFD-DEM in the form of Zhou et al. (J. Fluid Mech. 661 (2010)
 * 482, "model A"): the gas obeys gas2d's equations
 *
 *     eps_g rho_g du_g/dt = -eps_g grad p - beta (u_g - u_s) - eps_g rho_g g z
 *
 * on its 2D MAC grid, and each particle gets the Gidaspow drag plus the
 * pressure-gradient force,
 *
 *     F_i = K_i (u_g(x_i) - v_i) - V_i grad p(x_i),   K_i = beta(eps_g, |u_g - v_i|) V_i / eps_s.
 *
 * ## The adapter (how the particles enter gas2d, which takes no source term)
 * gas2d's drag is beta_f (u_g,f - u_s,f) at each face f, implicit in u_g.
 * Each particle is assigned to one x-face and one z-face: the faces whose
 * staggered control volume (half a cell either side of the face) holds its
 * centre (the cell-volume method on the staggered grid). Summing over the
 * particles of face f,
 *
 *     sum_i K_i (u_g,f - v_i) = B_f (u_g,f - U_f),  B_f = sum K_i,  U_f = sum K_i v_i / B_f,
 *
 * so gas2d is handed beta_f = B_f / V_f and u_s,f = U_f (V_f = h^2 L_y, the
 * face's control volume; h^2 L_y / 2 at the top face), and the gas feels
 * exactly minus the drag the particles get: the exchange balances to
 * round-off. K_i uses the slip of the previous gas step for |u_g - v_i|
 * (explicit in the magnitude only). Particles in the lower half of the bottom
 * row (where gas2d has no momentum equation: the distributor face carries
 * the inflow) go to the first interior z-face. The y (depth) drag acts
 * against gas at rest in y: the 2D gas has no y momentum.
 *
 * The pressure-gradient force -V_i grad p is model A's buoyancy: the gas
 * equation carries it as -eps_g grad p (not as a source), with gas2d's face
 * eps_g = mean of the two cells; that part balances only as well as the
 * particle volume in a face's control volume matches 1 - eps_g,f there
 * (reported as pressure_force_mismatch).
 *
 * eps_s is the cell-volume field of vfb_dem_eps_s_cells on the h x h cells.
 * The forces are computed once per gas step (dt_cfd) into s->f_gas and held
 * over the DEM sub-steps.
 */
#ifndef VFB_DEM_CFD_H
#define VFB_DEM_CFD_H

#include "dem/dem.h"
#include "grid2d/gas2d.h"

#include <stdio.h>

typedef struct {
  vfb_grid2d g;
  vfb_gas2d *gas;
  double rho_g, mu_g;
  int drag_model;
  double rtol;                       /* multigrid relative tolerance */
  double *eps_s;                     /* nx*nz cells (cell-volume method) */
  double *eps_g_new, *eps_g_old;     /* grid2d cell fields */
  double *beta_x, *beta_z, *us, *ws; /* grid2d x-face / z-face fields */
  double *bx, *bz;                   /* sum K_i per face (grid2d face fields) */
  double *vsx, *vsz;                 /* particle volume per face (grid2d face fields) */
  int *face_x, *face_z, *cell; /* per particle: grid2d index of its faces, its cell (nx*nz index) */
  double *k_drag;              /* per particle K_x, K_z [kg/s] (2n) */
  int cap;
  int steps;
  /* diagnostics of the last step (x, y, z) */
  double drag_on_particles[3]; /* sum of the drag forces on the particles [N] */
  double
      drag_on_gas[3]; /* sum over faces of V_f beta_f (u_g - u_s), i.e. minus the gas' source [N] */
  double pressure_on_particles[3]; /* sum of the pressure-gradient forces on the particles [N] */
  double pressure_on_gas[3];       /* sum over faces of -(1 - eps_g,f) V_f grad p [N] */
  double dp_plate;                 /* mean over x of the gas pressure in the bottom row [Pa] */
} vfb_dem_cfd;

/* A coupled gas on square cells of size about h over the box (nx = lx/h
 * rounded, nz = ceil(lz/h)); the gas at rest with p = 0. */
int vfb_dem_cfd_init(vfb_dem_cfd *c, const vfb_dem *s, double h, double rho_g, double mu_g,
                     int drag_model);
void vfb_dem_cfd_free(vfb_dem_cfd *c);
/* One gas step of dt_cfd at superficial inflow U and gravity g: eps_s and the
 * drag coefficients from the particles, gas2d, then the force on each
 * particle into s->f_gas (held over the DEM sub-steps). VFB_ESOLVER when the
 * multigrid fails or a NaN appears (message with the time and the cell). */
int vfb_dem_cfd_step(vfb_dem_cfd *c, vfb_dem *s, double U, double g, double dt_cfd);

/* Checkpoint of the gas (gas2d's velocities and pressure, the old gas
 * fraction, the step count): a restarted run continues bit for bit. */
int vfb_dem_cfd_state_write(const vfb_dem_cfd *c, FILE *f);
int vfb_dem_cfd_state_read(vfb_dem_cfd *c, FILE *f);

#endif
