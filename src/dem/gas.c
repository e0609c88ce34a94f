/**
 * # Gas-particle pieces: eps_s on a grid and the drag on one particle
 *
 * Kept apart from the contact loop so that a coupled gas solver (tfm2d's
 * grid) can call them: the solids fraction the gas sees, and the force a gas
 * of known velocity exerts on a particle.
 */
#include "dem/dem.h"

#include "closures/closures.h"
#include "core/constants.h"
#include "core/status.h"

#include <stdlib.h>

#include <math.h>
#include <string.h>

/**
 * ## Solids fraction by the cell-volume method
 * $$\varepsilon_{s,c} = \frac{1}{\Delta x\,\Delta z\,L_y}\sum_{i:\ x_i \in c} V_{p,i}$$
 * Each particle's whole volume goes to the cell that holds its centre (the
 * simplest of the methods of Peng et al., Powder Technol. 257 (2014) 14; a
 * particle straddling a face puts up to half its volume into the wrong cell,
 * so cells should be several diameters wide: 1 mm = 4 d_p here, as in the SI).
 * x is periodic; particles above the grid go into its top row.
 */
void vfb_dem_eps_s_cells(const vfb_dem *s, int nx, int nz, double dx, double dz, double *eps_s) {
  memset(eps_s, 0, (size_t)nx * nz * sizeof(double));
  double cell_volume = dx * dz * s->ly;
  for (int i = 0; i < s->n; i++) {
    int cx = (int)floor(s->x[3 * i] / dx), cz = (int)floor(s->x[3 * i + 2] / dz);
    cx = cx < 0 ? 0 : (cx >= nx ? nx - 1 : cx);
    cz = cz < 0 ? 0 : (cz >= nz ? nz - 1 : cz);
    double r = s->r[i];
    /* plane mode: the area fraction of the discs in the x-z plane */
    eps_s[cz * nx + cx] +=
        s->plane ? M_PI * r * r / (dx * dz) : 4.0 / 3.0 * M_PI * r * r * r / cell_volume;
  }
}

/**
 * ## Drag on one particle from the continuum coefficient
 * The two-fluid drag per unit volume is beta (u_g - u_s) on a solids fraction
 * eps_s; shared among the eps_s / V_p particles per unit volume, each gets
 * $$\mathbf F_d = \frac{\beta V_p}{\varepsilon_s}(\mathbf u_g - \mathbf v_p)$$
 * (the usual CFD-DEM form of the Gidaspow model, e.g. Zhou et al., J. Fluid
 * Mech. 661 (2010) 482, model A without the pressure gradient, which the
 * caller adds as -V_p grad p). beta is linear in eps_s in the Wen-Yu branch,
 * so beta/eps_s stays finite for a lone particle: eps_s is floored at
 * VFB_EPS_S_TINY.
 */
void vfb_dem_drag_force(int drag_model, double rho_g, double mu_g, double d_p, double eps_s,
                        const double u_g[3], const double v_p[3], double f[3]) {
  double slip[3] = {u_g[0] - v_p[0], u_g[1] - v_p[1], u_g[2] - v_p[2]};
  double mag = sqrt(slip[0] * slip[0] + slip[1] * slip[1] + slip[2] * slip[2]);
  if (eps_s < VFB_EPS_S_TINY) eps_s = VFB_EPS_S_TINY;
  vfb_drag_params p = {.d_p = d_p, .rho_g = rho_g, .mu_g = mu_g};
  double beta = vfb_drag_beta((vfb_drag_model)drag_model, &p, 1.0 - eps_s, mag);
  double vol = M_PI / 6.0 * d_p * d_p * d_p;
  for (int k = 0; k < 3; k++) f[k] = beta * vol / eps_s * slip[k];
}

void vfb_dem_gas_column_update(const vfb_dem *s, vfb_dem_gas *gas, double u_superficial, double g) {
  int nc = gas->nx * gas->nz;
  vfb_dem_eps_s_cells(s, gas->nx, gas->nz, gas->dx, gas->dz, gas->eps_s);
  for (int c = 0; c < nc; c++) {
    double eps_g = fmax(1.0 - gas->eps_s[c], VFB_EPS_G_FLOOR);
    gas->u_gz[c] = u_superficial / eps_g;
    gas->dpdz[c] = 0.0; /* drag sum first */
  }
  for (int i = 0; i < s->n; i++) {
    int cx = (int)floor(s->x[3 * i] / gas->dx), cz = (int)floor(s->x[3 * i + 2] / gas->dz);
    cx = cx < 0 ? 0 : (cx >= gas->nx ? gas->nx - 1 : cx);
    cz = cz < 0 ? 0 : (cz >= gas->nz ? gas->nz - 1 : cz);
    int c = cz * gas->nx + cx;
    double ug[3] = {0, 0, gas->u_gz[c]}, f[3];
    vfb_dem_drag_force(gas->drag_model, gas->rho_g, gas->mu_g, 2 * s->r[i], gas->eps_s[c], ug,
                       s->v + 3 * i, f);
    gas->dpdz[c] += f[2];
  }
  double cell_volume = gas->dx * gas->dz * s->ly;
  for (int c = 0; c < nc; c++) {
    double eps_g = fmax(1.0 - gas->eps_s[c], VFB_EPS_G_FLOOR);
    gas->dpdz[c] = -gas->dpdz[c] / (cell_volume * eps_g) - gas->rho_g * g;
  }
}

static inline int cell_of(const vfb_dem_gas *gas, const double *x) {
  int cx = (int)floor(x[0] / gas->dx), cz = (int)floor(x[2] / gas->dz);
  cx = cx < 0 ? 0 : (cx >= gas->nx ? gas->nx - 1 : cx);
  cz = cz < 0 ? 0 : (cz >= gas->nz ? gas->nz - 1 : cz);
  return cz * gas->nx + cx;
}

int vfb_dem_gas_forces(vfb_dem *s, const vfb_dem_gas *gas) {
  if (!s->f_gas) {
    s->f_gas = calloc(3 * (size_t)(s->cap > 0 ? s->cap : 1), sizeof(double));
    if (!s->f_gas) VFB_ERROR(VFB_ENOMEM, "dem: out of memory for the gas forces");
  }
#pragma omp parallel for schedule(static) if (s->n >= VFB_DEM_PARALLEL_MIN)
  for (int i = 0; i < s->n; i++) {
    int c = cell_of(gas, s->x + 3 * i);
    double ug[3] = {gas->u_g[0], gas->u_g[1], gas->u_gz ? gas->u_gz[c] : gas->u_g[2]}, fd[3];
    double r = s->r[i];
    vfb_dem_drag_force(gas->drag_model, gas->rho_g, gas->mu_g, 2 * r, gas->eps_s[c], ug,
                       s->v + 3 * i, fd);
    double vol = 4.0 / 3.0 * M_PI * r * r * r;
    s->f_gas[3 * i] = fd[0];
    s->f_gas[3 * i + 1] = fd[1];
    s->f_gas[3 * i + 2] = fd[2] - vol * (gas->dpdz ? gas->dpdz[c] : gas->dp_dz);
  }
  return VFB_SUCCESS;
}
