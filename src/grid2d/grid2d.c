/**
 * # The 2D grid: allocation and the one halo-filling function (grid2d.h)
 */
#include "grid2d/grid2d.h"

#include <stdlib.h>
#include <string.h>

/* Row loops over a field run on the threads' static blocks of rows, the
 * blocks of the solver's own row loops (schedule(static) over j): each
 * thread writes the rows it reads next, and no row's cache lines move
 * between cores (measured at 1 mm: docs/performance.md, "Rows stay on
 * their thread"). Below this many cells, one thread. */
#define GRID2D_OMP_MIN_CELLS 1024

size_t vfb_grid2d_size(const vfb_grid2d *g, vfb_field_kind k) {
  return (size_t)g->stride * (size_t)(vfb_grid2d_rows(g, k) + 2 * VFB_HALO);
}

double *vfb_grid2d_alloc(const vfb_grid2d *g, vfb_field_kind k) {
  return calloc(vfb_grid2d_size(g, k), sizeof(double));
}

void vfb_grid2d_fill_halo(const vfb_grid2d *g, vfb_field_kind k, double *f, vfb_halo_bc bottom,
                          vfb_halo_bc top) {
  int nx = g->nx, rows = vfb_grid2d_rows(g, k);
  /* periodic in x, interior rows (one thread: a parallel region here costs
     more than the two cache lines per row it would keep local) */
  for (int j = 0; j < rows; j++) {
    double *r = f + vfb_grid2d_at(g, 0, j);
    for (int q = 1; q <= VFB_HALO; q++) {
      r[-q] = r[nx - q];
      r[nx - 1 + q] = r[q - 1];
    }
  }
  /* bottom and top ghost rows (whole rows, x ghosts included) */
  int w = g->stride;
  for (int q = 1; q <= VFB_HALO; q++) {
    double *gb = f + vfb_grid2d_at(g, -VFB_HALO, -q);
    double *gt = f + vfb_grid2d_at(g, -VFB_HALO, rows - 1 + q);
    const double *sb, *st;
    double sign_b = 1, sign_t = 1;
    switch (bottom) {
    case VFB_HALO_EVEN: sb = f + vfb_grid2d_at(g, -VFB_HALO, q - 1); break;
    case VFB_HALO_ODD:
      sb = f + vfb_grid2d_at(g, -VFB_HALO, q - 1);
      sign_b = -1;
      break;
    default:
      sb = f + vfb_grid2d_at(g, -VFB_HALO, q);
      sign_b = -1;
      break;
    }
    switch (top) {
    case VFB_HALO_EVEN: st = f + vfb_grid2d_at(g, -VFB_HALO, rows - q); break;
    case VFB_HALO_ODD:
      st = f + vfb_grid2d_at(g, -VFB_HALO, rows - q);
      sign_t = -1;
      break;
    default:
      st = f + vfb_grid2d_at(g, -VFB_HALO, rows - 1 - q);
      sign_t = -1;
      break;
    }
    const double *wb = f + vfb_grid2d_at(g, -VFB_HALO, 0);
    const double *wt = f + vfb_grid2d_at(g, -VFB_HALO, rows - 1);
    for (int i = 0; i < w; i++) {
      gb[i] = bottom == VFB_HALO_WALL ? 2.0 * wb[i] - sb[i] : sign_b * sb[i];
      gt[i] = top == VFB_HALO_WALL ? 2.0 * wt[i] - st[i] : sign_t * st[i];
    }
  }
}

void vfb_grid2d_pack(const vfb_grid2d *g, vfb_field_kind k, const double *f, double *out) {
  int rows = vfb_grid2d_rows(g, k);
#pragma omp parallel for schedule(static) if (rows * g->nx > GRID2D_OMP_MIN_CELLS)
  for (int j = 0; j < rows; j++)
    memcpy(out + (size_t)j * g->nx, f + vfb_grid2d_at(g, 0, j), sizeof(double) * g->nx);
}

void vfb_grid2d_unpack(const vfb_grid2d *g, vfb_field_kind k, const double *in, double *f) {
  int rows = vfb_grid2d_rows(g, k);
#pragma omp parallel for schedule(static) if (rows * g->nx > GRID2D_OMP_MIN_CELLS)
  for (int j = 0; j < rows; j++)
    memcpy(f + vfb_grid2d_at(g, 0, j), in + (size_t)j * g->nx, sizeof(double) * g->nx);
}

void vfb_grid2d_zero(const vfb_grid2d *g, vfb_field_kind k, double *f) {
  int rows = vfb_grid2d_rows(g, k), w = g->stride;
  /* the interior rows (x ghosts included) on their threads, then the ghost rows */
#pragma omp parallel for schedule(static) if (rows * g->nx > GRID2D_OMP_MIN_CELLS)
  for (int j = 0; j < rows; j++) memset(f + vfb_grid2d_at(g, -VFB_HALO, j), 0, sizeof(double) * w);
  memset(f, 0, sizeof(double) * (size_t)(VFB_HALO * w));
  memset(f + (size_t)(rows + VFB_HALO) * (size_t)w, 0, sizeof(double) * (size_t)(VFB_HALO * w));
}
