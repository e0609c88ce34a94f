/**
 * # The column's right-hand side and diagnostics
 *
 * Equations, unknowns and layout: column1d.h. Here the closures of each cell
 * (solids stress) and each face (drag, gravity) and the assembly of dy/dt.
 */
#include "column1d/column1d.h"

#include "core/constants.h"
#include "core/status.h"

#include <math.h>
#include <stdlib.h>

#define EPS(y, i) ((y)[2 * (i)])
#define W(y, j)   ((y)[2 * (j)-1])

int vfb_column_from_scene(const vfb_scene *sc, const vfb_flow *flow, vfb_column *c) {
  c->n_cells = (int)vfb_scene_int(sc, "column1d.cells");
  c->length = vfb_scene_num(sc, "domain.height");
  c->dz = c->length / c->n_cells;
  c->rho_s = vfb_scene_num(sc, "material.rho_p");
  c->rho_g = vfb_scene_num(sc, "gas.rho_g");
  c->bed_height = vfb_scene_num(sc, "bed.height");
  c->eps_s_init = vfb_scene_num(sc, "bed.eps_s_init");
  c->eps_floor = vfb_scene_num(sc, "column1d.eps_s_inertia_floor");
  c->nu_n_max = vfb_scene_num(sc, "column1d.nu_n_max");
  c->rtol = vfb_scene_num(sc, "column1d.rtol");
  c->atol = vfb_scene_num(sc, "column1d.atol");
  c->max_steps = vfb_scene_int(sc, "column1d.max_steps");
  c->cap_factor = vfb_scene_num(sc, "column1d.cap_factor");
  vfb_drag_from_scene(sc, &c->drag_model, &c->drag);
  vfb_kinetic_from_scene(sc, &c->kin);
  vfb_friction_from_scene(sc, &c->fric_model, &c->fric);
  c->c_f = c->fric_model == VFB_FRICTION_SCHAEFFER ? 2.0 : 4.0 / 3.0;
  c->flow = *flow;
  vfb_vibration_from_scene(sc, &c->vib);
  c->weight = (c->rho_s - c->rho_g) * VFB_G0_EARTH * c->eps_s_init * c->bed_height;
  double cap = vfb_friction_eps_s_cap(c->fric_model, &c->fric, c->weight, c->cap_factor);
  c->eps_s_cap = isfinite(cap) ? cap : 1.0;
  return VFB_SUCCESS;
}

void vfb_column_initial(const vfb_column *c, double *y) {
  int n = c->n_cells;
  for (int i = 0; i < n; i++) {
    double lo = i * c->dz, hi = lo + c->dz;
    double filled = hi <= c->bed_height   ? 1.0
                    : lo >= c->bed_height ? 0.0
                                          : (c->bed_height - lo) / c->dz;
    EPS(y, i) = c->eps_s_init * filled;
  }
  for (int j = 1; j < n; j++) W(y, j) = 0.0;
}

/**
 * ## Drag-plus-buoyancy force on the solids per unit volume
 * beta (U - w)/eps_g^2 at the slip |U - w|/eps_g (column1d.h), written as
 * eps_s D(eps_pack) (U - w) with the coefficient per unit solids volume
 * D = beta/(eps_s eps_g^2) evaluated at `eps_pack`, the packing of the solids
 * that are there. In a cell or a face inside the bed eps_pack = eps_s; on a
 * face between a full and a partly filled cell (the bed surface, the bottom
 * of a lifted bed) the solids of the partial cell sit packed as in the bed,
 * not spread over the cell, so eps_pack is the denser neighbour's packing
 * (a smooth maximum, column1d.h). Without it the surface face loses most of
 * its drag (Ergun is steep in eps_s) and a 40-cell bed appears 3 % more
 * permeable than Ergun's law.
 */
static double drag_coeff(const vfb_column *c, double eps_pack, double u, double w) {
  if (!(eps_pack > VFB_EPS_S_TINY)) eps_pack = VFB_EPS_S_TINY;
  double eps_g = 1.0 - eps_pack;
  if (eps_g < VFB_EPS_G_FLOOR) eps_g = VFB_EPS_G_FLOOR;
  double slip = (u - w) / eps_g;
  double beta = vfb_drag_beta(c->drag_model, &c->drag, eps_g, slip);
  return beta / (eps_pack * eps_g * eps_g);
}

static double drag_force(const vfb_column *c, double eps_s, double eps_pack, double u, double w) {
  if (!(eps_s > 0)) return 0.0;
  return eps_s * drag_coeff(c, eps_pack, u, w) * (u - w);
}

/* Smooth maximum of two packings: exact where they are equal. */
static double pack_max(double a, double b) {
  const double width = VFB_COLUMN_PACK_WIDTH;
  return 0.5 * (a + b + sqrt((a - b) * (a - b) + width * width) - width);
}

/**
 * ## Solids normal stress of a cell
 * sigma = p_kin + p_f - nu_n dw/dz with the 1D strain (S:S = (2/3) w'^2) and
 * the algebraic Theta. The drag coefficient in mu_kin uses the cell's slip.
 */
static double cell_sigma(const vfb_column *c, double eps_s, double dwdz, double u, double w_c) {
  if (!(eps_s > VFB_EPS_S_TINY)) return 0.0;
  double sds = (2.0 / 3.0) * dwdz * dwdz;
  double theta = vfb_theta_algebraic(&c->kin, eps_s, dwdz, dwdz * dwdz);
  double p_kin = vfb_lun_pressure(&c->kin, eps_s, theta);
  vfb_strain st = {sds, dwdz, theta};
  vfb_friction_out fo = vfb_friction(c->fric_model, &c->fric, eps_s, &st);
  double nu = 0.0;
  if (theta > 0) {
    double eps_g = fmax(1.0 - eps_s, VFB_EPS_G_FLOOR);
    double beta = vfb_drag_beta(c->drag_model, &c->drag, eps_g, (u - w_c) / eps_g);
    nu = (4.0 / 3.0) * vfb_lun_shear_viscosity(&c->kin, eps_s, theta, beta) +
         vfb_lun_bulk_viscosity(&c->kin, eps_s, theta);
  }
  nu += c->c_f * fo.mu_f;
  if (nu > c->nu_n_max) nu = c->nu_n_max;
  return p_kin + fo.p_f - nu * dwdz;
}

double vfb_column_sigma(const vfb_column *c, const double *y, int i) {
  int n = c->n_cells;
  double wl = i > 0 ? W(y, i) : 0.0, wr = i + 1 < n ? W(y, i + 1) : 0.0;
  double u = vfb_flow_u(&c->flow, 0.0); /* slip in mu_kin only */
  return cell_sigma(c, EPS(y, i), (wr - wl) / c->dz, u, 0.5 * (wl + wr));
}

int vfb_column_rhs(const vfb_column *c, double t, const double *y, double *ydot) {
  int n = c->n_cells;
  double dz = c->dz;
  double u = vfb_flow_u(&c->flow, t), g = vfb_gravity(&c->vib, t);
  double dens = c->rho_s - c->rho_g;
  double sigma_stack[512];
  double *sigma = n <= 512 ? sigma_stack : malloc(sizeof(double) * (size_t)n);
  if (!sigma) return -1;
  /* cells: normal stress */
  for (int i = 0; i < n; i++) {
    double wl = i > 0 ? W(y, i) : 0.0, wr = i + 1 < n ? W(y, i + 1) : 0.0;
    double eps = EPS(y, i);
    sigma[i] = cell_sigma(c, eps > 0 ? eps : 0.0, (wr - wl) / dz, u, 0.5 * (wl + wr));
  }
  /* mass: upwind fluxes */
  double flux_lo = 0.0;
  for (int i = 0; i < n; i++) {
    double flux_hi = 0.0;
    if (i + 1 < n) {
      double w = W(y, i + 1);
      double e_up = w > 0 ? EPS(y, i) : EPS(y, i + 1);
      flux_hi = w * (e_up > 0 ? e_up : 0.0);
    }
    EPS(ydot, i) = -(flux_hi - flux_lo) / dz;
    flux_lo = flux_hi;
  }
  /* momentum on the interior faces */
  for (int j = 1; j < n; j++) {
    double eps_f = 0.5 * (EPS(y, j - 1) + EPS(y, j));
    if (eps_f < 0) eps_f = 0.0;
    double w = W(y, j);
    double pack = pack_max(EPS(y, j - 1), EPS(y, j));
    double force =
        drag_force(c, eps_f, pack, u, w) - eps_f * dens * g - (sigma[j] - sigma[j - 1]) / dz;
    double inertia = c->rho_s * (eps_f > c->eps_floor ? eps_f : c->eps_floor);
    W(ydot, j) = force / inertia;
  }
  if (sigma != sigma_stack) free(sigma);
  return 0;
}

void vfb_column_diagnose(const vfb_column *c, double t, const double *y, vfb_column_diag *d) {
  int n = c->n_cells;
  double dz = c->dz;
  d->u = vfb_flow_u(&c->flow, t);
  d->g = vfb_gravity(&c->vib, t);
  double dens = c->rho_s - c->rho_g;
  d->mass = 0.0;
  d->max_eps = -INFINITY;
  d->max_cell = 0;
  d->bed_speed = 0.0;
  for (int i = 0; i < n; i++) {
    double e = EPS(y, i);
    d->mass += e * dz;
    if (e > d->max_eps || isnan(e)) {
      d->max_eps = e;
      d->max_cell = i;
      if (isnan(e)) break;
    }
  }
  /* gas pressure drop: faces plus the two end half cells */
  double w1 = n > 1 ? W(y, 1) : 0.0, wn = n > 1 ? W(y, n - 1) : 0.0;
  double e0 = fmax(EPS(y, 0), 0.0), en = fmax(EPS(y, n - 1), 0.0);
  double dp = 0.5 * dz * drag_force(c, e0, e0, d->u, 0.5 * w1);
  dp += 0.5 * dz * drag_force(c, en, en, d->u, 0.5 * wn);
  for (int j = 1; j < n; j++) {
    double eps_f = fmax(0.5 * (EPS(y, j - 1) + EPS(y, j)), 0.0);
    double pack = pack_max(EPS(y, j - 1), EPS(y, j));
    dp += dz * drag_force(c, eps_f, pack, d->u, W(y, j));
  }
  d->dp_gas = dp;
  double s0 = cell_sigma(c, e0, w1 / dz, d->u, 0.5 * w1);
  d->sigma_plate = s0 + 0.5 * dz * (e0 * dens * d->g - drag_force(c, e0, e0, d->u, 0.5 * w1));
  /* bed extent: where eps_s crosses half its maximum, interpolated */
  double half = 0.5 * d->max_eps;
  int top = -1, bot = -1;
  for (int i = 0; i < n; i++)
    if (EPS(y, i) >= half) {
      if (bot < 0) bot = i;
      top = i;
    }
  if (top < 0 || !(half > 0)) {
    d->surface = d->bottom = 0.0;
    d->eps_mean = 0.0;
    return;
  }
  /* mass-consistent ends: the solids beyond the last cell that is at least
   * half full, spread at the packing of its inner neighbour */
  double above = 0.0, below = 0.0;
  for (int i = top; i < n; i++) above += EPS(y, i);
  for (int i = 0; i <= bot; i++) below += EPS(y, i);
  double ref_top = top > bot ? EPS(y, top - 1) : EPS(y, top);
  double ref_bot = bot < top ? EPS(y, bot + 1) : EPS(y, bot);
  d->surface = top * dz + dz * above / fmax(ref_top, 1e-300);
  d->bottom = bot > 0 ? (bot + 1) * dz - dz * below / fmax(ref_bot, 1e-300) : 0.0;
  if (d->bottom < 0) d->bottom = 0.0;
  double h = d->surface - d->bottom;
  d->eps_mean = h > 0 ? d->mass / h : 0.0;
  /* faces inside the bed: both cells at least half as packed as the densest */
  for (int j = 1; j < n; j++)
    if (EPS(y, j - 1) >= half && EPS(y, j) >= half)
      d->bed_speed = fmax(d->bed_speed, fabs(W(y, j)));
}
