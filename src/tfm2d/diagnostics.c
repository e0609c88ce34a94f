/**
 * # tfm2d: Diagnostics of the state: volume, extremes, pressure drop, wall force, bed height, cell fields
 * (the algorithm: tfm2d.h)
 */
#include "tfm2d/tfm2d_internal.h"

#include <string.h>

/* ------------------------------------------------------------ diagnostics */
double vfb_tfm2d_solids_volume(const vfb_tfm2d *S) {
  double s = 0;
  for (int j = 0; j < S->P.nz; j++)
    for (int i = 0; i < S->P.nx; i++) s += AT(S->eps, i, j);
  return s * S->P.h * S->P.h;
}

/* The run's per-step diagnostics in one pass over the rows in parallel:
 * the solids volume (row sums added in row order: the same on any number of
 * threads, though not to the last bit the serial sum of
 * vfb_tfm2d_solids_volume) and the largest eps_s. */
void vfb_tfm2d_volume_max(const vfb_tfm2d *S, double *volume, double *max_eps) {
  int nx = S->P.nx, nz = S->P.nz;
  double m = -1, *row = S->row_sum;
#pragma omp parallel for schedule(static) reduction(max : m) if (nz * nx > VFB_OMP_MIN_WORK)
  for (int j = 0; j < nz; j++) {
    const double *e = S->eps + vfb_grid2d_at(&S->g, 0, j);
    double sum = 0, top = -1;
    for (int i = 0; i < nx; i++) {
      sum += e[i];
      top = e[i] > top ? e[i] : top;
    }
    row[j] = sum;
    m = top > m ? top : m;
  }
  double v = 0;
  for (int j = 0; j < nz; j++) v += row[j];
  *volume = v * S->P.h * S->P.h;
  *max_eps = m;
}

double vfb_tfm2d_max_eps(const vfb_tfm2d *S, int *ci, int *cj) {
  double m = -1;
  for (int j = 0; j < S->P.nz; j++)
    for (int i = 0; i < S->P.nx; i++)
      if (AT(S->eps, i, j) > m) {
        m = AT(S->eps, i, j);
        if (ci) *ci = i;
        if (cj) *cj = j;
      }
  return m;
}

double vfb_tfm2d_min_eps(const vfb_tfm2d *S) {
  double m = 2;
  for (int j = 0; j < S->P.nz; j++)
    for (int i = 0; i < S->P.nx; i++) m = vfb_min(m, AT(S->eps, i, j));
  return m;
}

double vfb_tfm2d_max_us(const vfb_tfm2d *S) {
  double m = 0;
  for (int j = 0; j <= S->P.nz; j++)
    for (int i = 0; i < S->P.nx; i++) {
      if (AT(S->ez, i, j) > 1e-3) m = vfb_max(m, fabs(AT(S->ws, i, j)));
      if (j < S->P.nz && AT(S->ex, i, j) > 1e-3) m = vfb_max(m, fabs(AT(S->us, i, j)));
    }
  return m;
}

double vfb_tfm2d_mixture_imbalance(const vfb_tfm2d *S) {
  int nx = S->P.nx, nz = S->P.nz;
  double h = S->P.h, s2 = 0;
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++) {
      double out = AT(S->jx, i + 1, j) - AT(S->jx, i, j) + AT(S->jz, i, j + 1) - AT(S->jz, i, j);
      s2 += (h * out) * (h * out);
    }
  return sqrt(s2);
}

double vfb_tfm2d_plate_dp(const vfb_tfm2d *S) {
  double s = 0;
  for (int i = 0; i < S->P.nx; i++) s += 1.5 * AT(S->p, i, 0) - 0.5 * AT(S->p, i, 1);
  return s / S->P.nx - S->P.rho_g * vfb_gravity(&S->P.vib, S->t) * S->P.height;
}

double vfb_tfm2d_plate_stress(const vfb_tfm2d *S) {
  double s = 0;
  for (int i = 0; i < S->P.nx; i++) s += 1.5 * AT(S->ps, i, 0) - 0.5 * AT(S->ps, i, 1);
  return vfb_tfm2d_plate_dp(S) + s / S->P.nx;
}

double vfb_tfm2d_wall_force(const vfb_tfm2d *S) {
  if (!S->P.wall_friction) return 0.0;
  double s = 0;
  for (int j = 1; j < S->P.nz; j++)
    for (int i = 0; i < S->P.nx; i++) s -= AT(S->zW, i, j) * AT(S->ws, i, j);
  return s * S->P.h * S->P.h / S->P.width;
}

double vfb_tfm2d_weight(const vfb_tfm2d *S) {
  return (S->P.rho_s - S->P.rho_g) * VFB_G0_EARTH * vfb_tfm2d_solids_volume(S) / S->P.width;
}

double vfb_tfm2d_bed_height(const vfb_tfm2d *S) {
  double thr = 0.5 * S->P.eps_s_init, prev = 0;
  for (int j = S->P.nz - 1; j >= 0; j--) {
    double m = 0;
    for (int i = 0; i < S->P.nx; i++) m += AT(S->eps, i, j);
    m /= S->P.nx;
    if (m >= thr) {
      double f = (m - thr) / vfb_max(m - prev, 1e-30);
      return (j + 0.5 + f) * S->P.h;
    }
    prev = m;
  }
  return 0;
}

int vfb_tfm2d_cell_field(const vfb_tfm2d *S, const char *name, double *out) {
  int nx = S->P.nx, nz = S->P.nz;
  /* a cell field is stored as it is; a velocity is the mean of the cell's
     two faces (x periodic: the east face of the last cell is face 0) */
  enum { CELL, FACES_X, FACES_Z } how = CELL;
  const double *f = !strcmp(name, "eps_s")   ? S->eps
                    : !strcmp(name, "p_s")   ? S->ps
                    : !strcmp(name, "theta") ? S->theta
                    : !strcmp(name, "p_g")   ? S->p
                                             : NULL;
  if (!f) {
    how = !strcmp(name, "u_s_x") || !strcmp(name, "u_g_x") ? FACES_X : FACES_Z;
    f = !strcmp(name, "u_s_x")   ? S->us
        : !strcmp(name, "u_g_x") ? S->ug
        : !strcmp(name, "u_s_z") ? S->ws
        : !strcmp(name, "u_g_z") ? S->wg
                                 : NULL;
  }
  if (!f) return -1;
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++)
      out[j * nx + i] = how == CELL      ? AT(f, i, j)
                        : how == FACES_X ? 0.5 * (AT(f, i, j) + AT(f, (i + 1) % nx, j))
                                         : 0.5 * (AT(f, i, j) + AT(f, i, j + 1));
  return 0;
}
