/**
 * # CFD-DEM coupling to the tfm2d gas solver (cfd.h)
 */
#include "dem/cfd.h"

#include "closures/closures.h"
#include "core/constants.h"
#include "core/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define AT(f, i, j) (f)[vfb_grid2d_at(&c->g, (i), (j))]

void vfb_dem_cfd_free(vfb_dem_cfd *c) {
  vfb_gas2d_free(c->gas);
  free(c->eps_s);
  free(c->eps_g_new);
  free(c->eps_g_old);
  free(c->beta_x);
  free(c->beta_z);
  free(c->us);
  free(c->ws);
  free(c->bx);
  free(c->bz);
  free(c->face_x);
  free(c->face_z);
  free(c->cell);
  free(c->k_drag);
  free(c->vsx);
  free(c->vsz);
  memset(c, 0, sizeof *c);
}

int vfb_dem_cfd_init(vfb_dem_cfd *c, const vfb_dem *s, double h, double rho_g, double mu_g,
                     int drag_model) {
  memset(c, 0, sizeof *c);
  c->g.nx = (int)fmax(1, floor(s->lx / h + 0.5));
  c->g.h = s->lx / c->g.nx;
  c->g.nz = (int)fmax(2, ceil(s->lz / c->g.h - 1e-9));
  c->g.stride = c->g.nx + 2 * VFB_HALO;
  c->rho_g = rho_g;
  c->mu_g = mu_g;
  c->drag_model = drag_model;
  c->rtol = 1e-10;
  c->cap = s->cap > 0 ? s->cap : 1;
  c->gas = vfb_gas2d_create(&c->g, rho_g);
  c->eps_s = calloc((size_t)c->g.nx * c->g.nz, sizeof(double));
  c->eps_g_new = vfb_grid2d_alloc(&c->g, VFB_FIELD_CELL);
  c->eps_g_old = vfb_grid2d_alloc(&c->g, VFB_FIELD_CELL);
  c->beta_x = vfb_grid2d_alloc(&c->g, VFB_FIELD_XFACE);
  c->beta_z = vfb_grid2d_alloc(&c->g, VFB_FIELD_ZFACE);
  c->us = vfb_grid2d_alloc(&c->g, VFB_FIELD_XFACE);
  c->ws = vfb_grid2d_alloc(&c->g, VFB_FIELD_ZFACE);
  c->bx = vfb_grid2d_alloc(&c->g, VFB_FIELD_XFACE);
  c->bz = vfb_grid2d_alloc(&c->g, VFB_FIELD_ZFACE);
  c->face_x = malloc(sizeof(int) * (size_t)c->cap);
  c->face_z = malloc(sizeof(int) * (size_t)c->cap);
  c->cell = malloc(sizeof(int) * (size_t)c->cap);
  c->k_drag = malloc(2 * sizeof(double) * (size_t)c->cap);
  c->vsx = vfb_grid2d_alloc(&c->g, VFB_FIELD_XFACE);
  c->vsz = vfb_grid2d_alloc(&c->g, VFB_FIELD_ZFACE);
  if (!c->gas || !c->eps_s || !c->eps_g_new || !c->eps_g_old || !c->beta_x || !c->beta_z ||
      !c->us || !c->ws || !c->bx || !c->bz || !c->face_x || !c->face_z || !c->cell || !c->k_drag ||
      !c->vsx || !c->vsz) {
    vfb_dem_cfd_free(c);
    VFB_ERROR(VFB_ENOMEM, "dem: out of memory for the coupled gas");
  }
  return VFB_SUCCESS;
}

/* Cell of a position and the staggered faces whose control volume holds it. */
static void locate(const vfb_dem_cfd *c, const double *x, int *ci, int *cj, int *fi, int *fj) {
  int nx = c->g.nx, nz = c->g.nz;
  double h = c->g.h;
  double sx = x[0] / h, sz = x[2] / h;
  int i = (int)floor(sx), j = (int)floor(sz);
  i = i < 0 ? 0 : (i >= nx ? nx - 1 : i);
  j = j < 0 ? 0 : (j >= nz ? nz - 1 : j);
  double fx = sx - i, fz = sz - j;
  int a = fx < 0.5 ? i : i + 1;
  if (a >= nx) a -= nx; /* periodic: face nx is face 0 */
  int b = fz < 0.5 ? j : j + 1;
  if (b < 1) b = 1; /* the distributor face has no momentum equation */
  if (b > nz) b = nz;
  *ci = i, *cj = j, *fi = a, *fj = b;
}

/* Control volume of z-face j per unit depth and width h (h^2, h^2/2 at the top). */
static inline double zface_volume(const vfb_dem_cfd *c, int j, double ly) {
  return (j == c->g.nz ? 0.5 : 1.0) * c->g.h * c->g.h * ly;
}

/* gas2d's gas fraction at x-face (i, j) and z-face (i, j): the mean of the two cells. */
static inline double eg_xface(const vfb_dem_cfd *c, int i, int j) {
  return 0.5 * (AT(c->eps_g_new, i - 1, j) + AT(c->eps_g_new, i, j));
}
static inline double eg_zface(const vfb_dem_cfd *c, int i, int j) {
  return j == c->g.nz ? AT(c->eps_g_new, i, j - 1)
                      : 0.5 * (AT(c->eps_g_new, i, j - 1) + AT(c->eps_g_new, i, j));
}

int vfb_dem_cfd_step(vfb_dem_cfd *c, vfb_dem *s, double U, double g, double dt_cfd) {
  int nx = c->g.nx, nz = c->g.nz, n = s->n;
  double h = c->g.h, ly = s->ly, vx = h * h * ly;
  size_t nxf = vfb_grid2d_size(&c->g, VFB_FIELD_XFACE),
         nzf = vfb_grid2d_size(&c->g, VFB_FIELD_ZFACE);
  if (n > c->cap)
    VFB_ERROR(VFB_EINVAL, "dem: more particles (%d) than the coupled gas holds (%d)", n, c->cap);
  if (!s->f_gas) {
    s->f_gas = calloc(3 * (size_t)(s->cap > 0 ? s->cap : 1), sizeof(double));
    if (!s->f_gas) VFB_ERROR(VFB_ENOMEM, "dem: out of memory for the gas forces");
  }
  /* eps_s (cell-volume method), eps_g with the floor of the drag laws */
  vfb_dem_eps_s_cells(s, nx, nz, h, h, c->eps_s);
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++) {
      double eg = fmax(1.0 - c->eps_s[j * nx + i], VFB_EPS_G_FLOOR);
      AT(c->eps_g_new, i, j) = eg;
      if (c->steps == 0) AT(c->eps_g_old, i, j) = eg;
    }
  vfb_grid2d_fill_halo(&c->g, VFB_FIELD_CELL, c->eps_g_new, VFB_HALO_EVEN, VFB_HALO_EVEN);
  /* per particle: its faces, K_x and K_z, with the slip magnitude of the
   * previous gas step */
  memset(c->bx, 0, sizeof(double) * nxf);
  memset(c->bz, 0, sizeof(double) * nzf);
  memset(c->us, 0, sizeof(double) * nxf);
  memset(c->ws, 0, sizeof(double) * nzf);
  memset(c->vsx, 0, sizeof(double) * nxf);
  memset(c->vsz, 0, sizeof(double) * nzf);
  vfb_drag_params dp = {.rho_g = c->rho_g, .mu_g = c->mu_g};
#pragma omp parallel for schedule(static) if (n >= VFB_DEM_PARALLEL_MIN)
  for (int p = 0; p < n; p++) {
    int ci, cj, fi, fj;
    locate(c, s->x + 3 * p, &ci, &cj, &fi, &fj);
    size_t ix = vfb_grid2d_at(&c->g, fi, cj), iz = vfb_grid2d_at(&c->g, ci, fj);
    c->face_x[p] = (int)ix;
    c->face_z[p] = (int)iz;
    c->cell[p] = cj * nx + ci;
    const double *v = s->v + 3 * p;
    double sl[3] = {c->gas->ug[ix] - v[0], -v[1], c->gas->wg[iz] - v[2]};
    double slip = sqrt(sl[0] * sl[0] + sl[1] * sl[1] + sl[2] * sl[2]);
    double r = s->r[p], vol = 4.0 / 3.0 * M_PI * r * r * r;
    vfb_drag_params q = dp;
    q.d_p = 2 * r;
    /* Gidaspow at the particle's own cell, K = beta V_p / eps_s, carried to
     * the face by (eps_g,f / eps_g,c)^2 so that the face's pressure drop is
     * the sum of its two half-cells' drops (cfd.h) */
    double es = fmax(c->eps_s[cj * nx + ci], VFB_EPS_S_TINY), eg = AT(c->eps_g_new, ci, cj);
    double k = vfb_drag_beta((vfb_drag_model)c->drag_model, &q, eg, slip) * vol / es;
    double rx = eg_xface(c, fi, cj) / eg, rz = eg_zface(c, ci, fj) / eg;
    c->k_drag[2 * p] = k * rx * rx;
    c->k_drag[2 * p + 1] = k * rz * rz;
  }
  /* face sums in particle order (serial: a fixed order, no atomics) */
  for (int p = 0; p < n; p++) {
    double kx = c->k_drag[2 * p], kz = c->k_drag[2 * p + 1], r = s->r[p];
    double vol = 4.0 / 3.0 * M_PI * r * r * r;
    c->bx[c->face_x[p]] += kx;
    c->us[c->face_x[p]] += kx * s->v[3 * p];
    c->vsx[c->face_x[p]] += vol;
    c->bz[c->face_z[p]] += kz;
    c->ws[c->face_z[p]] += kz * s->v[3 * p + 2];
    c->vsz[c->face_z[p]] += vol;
  }
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++) {
      double b = AT(c->bx, i, j);
      AT(c->us, i, j) = b > 0 ? AT(c->us, i, j) / b : 0.0;
      AT(c->beta_x, i, j) = b / vx;
    }
  for (int j = 0; j <= nz; j++)
    for (int i = 0; i < nx; i++) {
      double b = AT(c->bz, i, j);
      AT(c->ws, i, j) = b > 0 ? AT(c->ws, i, j) / b : 0.0;
      AT(c->beta_z, i, j) = b / zface_volume(c, j, ly);
    }
  int st = vfb_gas2d_step(c->gas, c->eps_g_new, c->eps_g_old, c->beta_x, c->beta_z, c->us, c->ws, U,
                          g, dt_cfd, c->rtol);
  if (st) {
    char why[512];
    snprintf(why, sizeof why, "%s", vfb_last_error());
    VFB_ERROR(VFB_ESOLVER,
              "dem: the coupled gas step failed at t = %.6g s (%s); hint: a smaller dem.dt_cfd",
              s->time, why);
  }
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++) AT(c->eps_g_old, i, j) = AT(c->eps_g_new, i, j);
  c->steps++;
  /* gas velocity and pressure gradient back to the particles */
  const double *ug = c->gas->ug, *wg = c->gas->wg, *pr = c->gas->p;
  double sd[3] = {0, 0, 0}, spf[3] = {0, 0, 0};
  int bad = -1;
  for (int p = 0; p < n; p++) {
    int ix = c->face_x[p], iz = c->face_z[p];
    int fi = ix % c->g.stride - VFB_HALO, fj = iz / c->g.stride - VFB_HALO;
    int ci = c->cell[p] % nx, cj = c->cell[p] / nx;
    double dpdx = (AT(pr, fi, cj) - AT(pr, fi - 1, cj)) / h;
    double dpdz = fj == nz ? (0.0 - AT(pr, ci, nz - 1)) / (0.5 * h)
                           : (AT(pr, ci, fj) - AT(pr, ci, fj - 1)) / h;
    /* buoyancy share: the face's (1 - eps_g,f) V_f grad p over its particles by volume */
    double r = s->r[p], vol = 4.0 / 3.0 * M_PI * r * r * r;
    double share_x = (1.0 - eg_xface(c, fi, cj)) * vx / c->vsx[ix];
    double share_z = (1.0 - eg_zface(c, ci, fj)) * zface_volume(c, fj, ly) / c->vsz[iz];
    const double *v = s->v + 3 * p;
    double kx = c->k_drag[2 * p], kz = c->k_drag[2 * p + 1];
    double fd[3] = {kx * (ug[ix] - v[0]), -kx * v[1], kz * (wg[iz] - v[2])};
    double fp[3] = {-vol * share_x * dpdx, 0.0, -vol * share_z * dpdz};
    double *f = s->f_gas + 3 * p;
    for (int d = 0; d < 3; d++) {
      f[d] = fd[d] + fp[d];
      sd[d] += fd[d];
      spf[d] += fp[d];
    }
    if (bad < 0 && !isfinite(f[0] + f[1] + f[2])) bad = p;
  }
  if (bad >= 0)
    VFB_ERROR(VFB_ESOLVER,
              "dem: the gas force on particle %d (cell %d, %d) is not finite at t = %.6g s; "
              "hint: a smaller dem.dt_cfd",
              bad, c->cell[bad] % nx, c->cell[bad] / nx, s->time);
  /* the gas side, from the fields gas2d solved with: its drag source and the
   * solids' share (1 - eps_g,f) of its pressure gradient */
  double gx = 0, gz = 0, px = 0, pz = 0;
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++) {
      gx += vx * AT(c->beta_x, i, j) * (AT(ug, i, j) - AT(c->us, i, j));
      if (AT(c->vsx, i, j) > 0)
        px -= (1.0 - eg_xface(c, i, j)) * vx * (AT(pr, i, j) - AT(pr, i - 1, j)) / h;
    }
  for (int j = 1; j <= nz; j++)
    for (int i = 0; i < nx; i++) {
      double vz = zface_volume(c, j, ly);
      gz += vz * AT(c->beta_z, i, j) * (AT(wg, i, j) - AT(c->ws, i, j));
      double dpdz =
          j == nz ? (0.0 - AT(pr, i, nz - 1)) / (0.5 * h) : (AT(pr, i, j) - AT(pr, i, j - 1)) / h;
      if (AT(c->vsz, i, j) > 0) pz -= (1.0 - eg_zface(c, i, j)) * vz * dpdz;
    }
  double dpl = 0;
  for (int i = 0; i < nx; i++) dpl += AT(pr, i, 0);
  for (int d = 0; d < 3; d++) {
    c->drag_on_particles[d] = sd[d];
    c->pressure_on_particles[d] = spf[d];
  }
  c->drag_on_gas[0] = gx;
  c->drag_on_gas[1] = sd[1]; /* no y momentum in the 2D gas */
  c->drag_on_gas[2] = gz;
  c->pressure_on_gas[0] = px;
  c->pressure_on_gas[1] = 0;
  c->pressure_on_gas[2] = pz;
  c->dp_plate = dpl / nx;
  return VFB_SUCCESS;
}

/* The gas state a restart needs: gas2d's face velocities and pressure (the
 * multigrid starts from the last pressure), the old gas fraction, the step
 * count and the last diagnostics. Same order for writing and reading. */
static int cfd_state_io(vfb_dem_cfd *c, FILE *f, bool write) {
  size_t nc = vfb_grid2d_size(&c->g, VFB_FIELD_CELL), nxf = vfb_grid2d_size(&c->g, VFB_FIELD_XFACE),
         nzf = vfb_grid2d_size(&c->g, VFB_FIELD_ZFACE);
  struct {
    void *p;
    size_t size, n;
  } b[] = {{c->gas->ug, sizeof(double), nxf},
           {c->gas->wg, sizeof(double), nzf},
           {c->gas->p, sizeof(double), nc},
           {c->eps_g_old, sizeof(double), nc},
           {&c->steps, sizeof c->steps, 1},
           {&c->dp_plate, sizeof c->dp_plate, 1},
           {c->drag_on_particles, sizeof(double), 3},
           {c->drag_on_gas, sizeof(double), 3},
           {c->pressure_on_particles, sizeof(double), 3},
           {c->pressure_on_gas, sizeof(double), 3}};
  int dims[2] = {c->g.nx, c->g.nz}, got[2] = {c->g.nx, c->g.nz};
  /* a stream is only written or only read (cppcheck cannot see that) */
  // cppcheck-suppress IOWithoutPositioning
  if ((write ? fwrite(dims, sizeof(int), 2, f) : fread(got, sizeof(int), 2, f)) != 2)
    VFB_ERROR(VFB_EIO, "dem: gas checkpoint unreadable or unwritable");
  if (got[0] != dims[0] || got[1] != dims[1])
    VFB_ERROR(VFB_EINVAL,
              "dem: the checkpoint's gas grid is %d x %d, the scene's %d x %d; "
              "allowed: the same grid.dx and box",
              got[0], got[1], dims[0], dims[1]);
  for (size_t k = 0; k < sizeof b / sizeof b[0]; k++)
    // cppcheck-suppress IOWithoutPositioning
    if ((write ? fwrite(b[k].p, b[k].size, b[k].n, f) : fread(b[k].p, b[k].size, b[k].n, f)) !=
        b[k].n)
      VFB_ERROR(VFB_EIO, "dem: gas checkpoint truncated or unwritable");
  return VFB_SUCCESS;
}

int vfb_dem_cfd_state_write(const vfb_dem_cfd *c, FILE *f) {
  return cfd_state_io((vfb_dem_cfd *)c, f, true);
}

int vfb_dem_cfd_state_read(vfb_dem_cfd *c, FILE *f) { return cfd_state_io(c, f, false); }
