/**
 * # The 2D grid: fields with halo cells, filled by one function
 *
 * A uniform Cartesian grid of nx x nz square cells of size h, x horizontal
 * (periodic), z vertical (upwards from the distributor at z = 0). Every field
 * is a plain array of doubles with VFB_HALO ghost layers on each side, x
 * fastest:
 *
 *     value(i, j) = f[(j + VFB_HALO) * stride + i + VFB_HALO],  stride = nx + 2 VFB_HALO
 *
 * Three kinds of field share the layout (the MAC, staggered, grid):
 *   - cell fields (eps_s, p): rows j = 0 .. nz-1, centre (i + 1/2, j + 1/2) h;
 *   - x-face fields (horizontal velocities): rows 0 .. nz-1, point (i, j + 1/2) h,
 *     face i lies between cells i-1 and i;
 *   - z-face fields (vertical velocities): rows 0 .. nz, point (i + 1/2, j) h,
 *     face j lies between cells j-1 and j (j = 0 the distributor, nz the top).
 *
 * Ghost values are written only by vfb_grid2d_fill_halo(): periodic in x, and
 * at the bottom and top the kind the caller names. A later domain
 * decomposition (MPI) changes this function and the linear solver, not the
 * physics that reads the halo.
 */
#ifndef VFB_GRID2D_GRID2D_H
#define VFB_GRID2D_GRID2D_H

#include <stddef.h>

#define VFB_HALO 2

typedef struct {
  int nx, nz; /* cells */
  double h;   /* cell size [m] */
  int stride; /* nx + 2 VFB_HALO */
} vfb_grid2d;

typedef enum {
  VFB_FIELD_CELL,  /* nz rows */
  VFB_FIELD_XFACE, /* nz rows */
  VFB_FIELD_ZFACE  /* nz + 1 rows */
} vfb_field_kind;

/* What the ghost rows below j = 0 and above the last row hold. */
typedef enum {
  VFB_HALO_EVEN, /* mirror: f(-1) = f(0), f(-2) = f(1) (zero normal gradient, free slip) */
  VFB_HALO_ODD,  /* anti-mirror about the boundary: f(-1) = -f(0) (zero on the boundary) */
  VFB_HALO_WALL  /* z-face fields: the boundary row itself is a wall value (kept), ghosts
                    mirror it oddly: f(-k) = 2 f(0) - f(k) */
} vfb_halo_bc;

static inline int vfb_grid2d_rows(const vfb_grid2d *g, vfb_field_kind k) {
  return k == VFB_FIELD_ZFACE ? g->nz + 1 : g->nz;
}
/* Number of doubles of a field of kind k, halo included. */
size_t vfb_grid2d_size(const vfb_grid2d *g, vfb_field_kind k);
/* A zeroed field (free with free()); NULL when out of memory. */
double *vfb_grid2d_alloc(const vfb_grid2d *g, vfb_field_kind k);
/* Index of (i, j), -VFB_HALO <= i < nx + VFB_HALO, likewise j. */
static inline size_t vfb_grid2d_at(const vfb_grid2d *g, int i, int j) {
  return (size_t)(j + VFB_HALO) * (size_t)g->stride + (size_t)(i + VFB_HALO);
}
/* Fill every ghost value of f: periodic in x, `bottom` / `top` in z. */
void vfb_grid2d_fill_halo(const vfb_grid2d *g, vfb_field_kind k, double *f, vfb_halo_bc bottom,
                          vfb_halo_bc top);
/* Copy the interior of f (nx * rows values, x fastest) into out / from in. */
void vfb_grid2d_pack(const vfb_grid2d *g, vfb_field_kind k, const double *f, double *out);
void vfb_grid2d_unpack(const vfb_grid2d *g, vfb_field_kind k, const double *in, double *f);
/* f = 0 everywhere, halo included. */
void vfb_grid2d_zero(const vfb_grid2d *g, vfb_field_kind k, double *f);

#endif
