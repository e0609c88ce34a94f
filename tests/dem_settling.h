/**
 * # One bead settling in still gas (DEM)
 *
 * A bead of diameter `d` starts at rest 50 m up a column of 1 x 2 mm (one gas
 * cell of 1 mm height, no walls in reach) filled with still air (1.2 kg/m^3,
 * 1.8e-5 Pa s, the hydrostatic pressure gradient of the gas giving buoyancy)
 * and falls under Gidaspow's drag, recomputed every step from the eps_s of
 * its cell (cell-volume method), until `t_end`. Shared by tests/test_dem.c
 * (test_settling_in_gas checks the velocity against the drag law's terminal
 * velocity) and lesson 6 (notebooks-c/06-dem.c), so that both run the same
 * bead. No cmocka here: the callers check.
 */
#ifndef VFB_DEM_SETTLING_H
#define VFB_DEM_SETTLING_H

#include "closures/closures.h"
#include "core/constants.h"
#include "dem/dem.h"

#include <stdio.h>

typedef struct {
  double lx, ly, dz; /* the column's width and depth, the gas cell's height [m] */
  double eps_s;      /* solids fraction of the bead's gas cell */
  double v_down;     /* the bead's settling velocity at t_end [m/s], > 0 downwards */
  double time;       /* the time reached [s] */
} dem_settling;

/* Run the bead with contact law `law` and time step 1e-5 s (one gas update a
 * step) to t_end; when `table` is not NULL, write "t v_down" every 500 steps.
 * Returns 0, or the first nonzero status of vfb_dem_init or
 * vfb_dem_gas_forces (the run stops there). */
static inline int dem_settle_bead(const vfb_dem_law *law, double d, double t_end, FILE *table,
                                  dem_settling *out) {
  *out = (dem_settling){.lx = 1e-3, .ly = 2e-3, .dz = 1e-3};
  vfb_dem s;
  int st = vfb_dem_init(&s, 1, out->lx, out->ly, 1.0, false, law, 1e-5, 1e3);
  if (st) return st;
  double x[3] = {0.5e-3, 1e-3, 50.0}, v[3] = {0, 0, 0};
  vfb_dem_add(&s, x, v, d);
  vfb_dem_gas gas = {.rho_g = 1.2,
                     .mu_g = 1.8e-5,
                     .drag_model = VFB_DRAG_GIDASPOW,
                     .dp_dz = -1.2 * VFB_G0_EARTH,
                     .nx = 1,
                     .nz = 1,
                     .dx = out->lx,
                     .dz = out->dz,
                     .eps_s = &out->eps_s};
  vfb_dem_eps_s_cells(&s, 1, 1, out->lx, out->dz, &out->eps_s);
  st = vfb_dem_gas_forces(&s, &gas);
  if (!st) vfb_dem_forces(&s);
  while (!st && s.time < t_end) {
    vfb_dem_step(&s);
    st = vfb_dem_gas_forces(&s, &gas); /* dt_cfd = dt */
    if (table && s.steps % 500 == 0) fprintf(table, "%.4g %.6g\n", s.time, -s.v[2]);
  }
  out->v_down = -s.v[2];
  out->time = s.time;
  vfb_dem_free(&s);
  return st;
}

#endif
