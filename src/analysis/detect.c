/**
 * # Bubble detection: threshold, bed surface, connected components
 *
 * We threshold the gas value, cut off the freeboard column by column, label
 * the connected gas cells with a union-find forest (Hoshen-Kopelman style:
 * each cell is joined to its already visited neighbours, and across the
 * periodic x boundary the last column is joined to the first), drop the
 * components smaller than `min_diameter` (or `min_area` cells), and measure
 * area, centroid and second moments with each cell's void weight
 * w = (g - g_e) / (1 - g_e) (g_e: the median of the dense cells), over the
 * component and the ring of dense cells around it: area averaging onto a
 * coarser grid keeps the sum of w, so these are the same on every grid.
 * A component that wraps across x has its cells unwrapped about the
 * component's circular mean, so a bubble cut in two by the boundary is one
 * bubble with its true area and centre. The bed surface height of a column
 * is refined within its top cells by the solids they hold.
 */
#include "analysis/bubbles.h"

#include "core/constants.h"
#include "core/status.h"

#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

void vfb_bubble_opts_default(vfb_bubble_opts *o) {
  memset(o, 0, sizeof *o);
  o->threshold = VFB_GAS_THRESHOLD;
  o->connectivity = 8;
  o->min_diameter = VFB_MIN_DIAMETER;
  o->min_area = 0;
  o->periodic_x = true;
  o->find_surface = true;
  o->region_set = false;
  o->grayscale_map = false;
  o->lag = 0;
  o->lag_1t = 0;
  o->segment = 1000;
  o->max_jump = 0;
}

void vfb_bubble_list_free(vfb_bubble_list *l) {
  free(l->b);
  l->b = NULL;
  l->n = l->cap = 0;
}

void vfb_bubble_work_free(vfb_bubble_work *w) {
  free(w->label);
  free(w->parent);
  free(w->mask);
  free(w->surface);
  free(w->vals);
  memset(w, 0, sizeof *w);
}

static int work_resize(vfb_bubble_work *w, int nx, int nz) {
  if (w->nx == nx && w->nz == nz && w->label) return VFB_SUCCESS;
  vfb_bubble_work_free(w);
  size_t n = (size_t)nx * (size_t)nz;
  w->label = malloc(n * sizeof *w->label);
  w->parent = malloc(n * sizeof *w->parent);
  w->mask = malloc(n);
  w->surface = malloc((size_t)nx * sizeof *w->surface);
  w->vals = malloc(n * sizeof *w->vals);
  if (!w->label || !w->parent || !w->mask || !w->surface || !w->vals) {
    vfb_bubble_work_free(w);
    VFB_ERROR(VFB_ENOMEM, "out of memory for a %d x %d frame", nx, nz);
  }
  w->nx = nx;
  w->nz = nz;
  return VFB_SUCCESS;
}

double vfb_elongation(double ixx, double izz, double ixz) {
  double m = 0.5 * (ixx + izz), d = sqrt(0.25 * (ixx - izz) * (ixx - izz) + ixz * ixz);
  double lo = m - d, hi = m + d;
  if (!(lo > 0)) return INFINITY;
  return sqrt(hi / lo);
}

/* Union-find with path halving. */
static int uf_find(int *parent, int a) {
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];
    a = parent[a];
  }
  return a;
}

static void uf_union(int *parent, int a, int b) {
  a = uf_find(parent, a);
  b = uf_find(parent, b);
  if (a == b) return;
  if (a < b)
    parent[b] = a;
  else
    parent[a] = b;
}

static int list_push(vfb_bubble_list *l, const vfb_bubble *b) {
  if (l->n == l->cap) {
    int cap = l->cap ? 2 * l->cap : 64;
    vfb_bubble *nb = realloc(l->b, (size_t)cap * sizeof *nb);
    if (!nb) VFB_ERROR(VFB_ENOMEM, "out of memory for the bubble list");
    l->b = nb;
    l->cap = cap;
  }
  l->b[l->n++] = *b;
  return VFB_SUCCESS;
}

/* Per-component accumulators. */
typedef struct {
  int ncells;
  double sum_cos, sum_sin;         /* circular mean of x (cell units) */
  double w, wx, wz, wxx, wzz, wxz; /* void-weighted sums (cells and ring, unwrapped) */
  int out;                         /* index in the output list, -1 if dropped */
  int freeboard;                   /* holds a freeboard cell */
  int ncols, last_col;             /* columns it occupies; last counted + 1 */
} comp_acc;

int vfb_bubble_region(const vfb_frame *f, const vfb_bubble_opts *o, vfb_region *rg) {
  *rg = (vfb_region){0, f->nx, 0, f->nz};
  if (!o->region_set) return VFB_SUCCESS;
  /* Cell i is inside when x0 <= x0 + (i + 1/2) dx < x1. */
  rg->i0 = (int)ceil((o->region[0] - f->x0) / f->dx - 0.5);
  rg->i1 = (int)ceil((o->region[1] - f->x0) / f->dx - 0.5);
  rg->j0 = (int)ceil((o->region[2] - f->z0) / f->dz - 0.5);
  rg->j1 = (int)ceil((o->region[3] - f->z0) / f->dz - 0.5);
  if (rg->i0 < 0) rg->i0 = 0;
  if (rg->j0 < 0) rg->j0 = 0;
  if (rg->i1 > f->nx) rg->i1 = f->nx;
  if (rg->j1 > f->nz) rg->j1 = f->nz;
  if (rg->i1 <= rg->i0 || rg->j1 <= rg->j0)
    VFB_ERROR(VFB_EINVAL,
              "--region %g,%g,%g,%g holds no cell of the %d x %d frame (x %g..%g m, z %g..%g m); "
              "allowed: x_min < x_max, z_min < z_max inside the frame",
              o->region[0], o->region[1], o->region[2], o->region[3], f->nx, f->nz, f->x0,
              f->x0 + f->nx * f->dx, f->z0, f->z0 + f->nz * f->dz);
  return VFB_SUCCESS;
}

int vfb_bubbles_detect(const vfb_frame *f, const vfb_bubble_opts *o, vfb_bubble_work *w,
                       vfb_bubble_list *out) {
  const int nx = f->nx, nz = f->nz;
  if (nx < 1 || nz < 1)
    VFB_ERROR(VFB_EINVAL, "a frame of %d x %d cells; allowed: at least 1 x 1", nx, nz);
  VFB_TRY(work_resize(w, nx, nz));
  out->n = 0;
  vfb_region rg;
  VFB_TRY(vfb_bubble_region(f, o, &rg));
  /* Periodic wrap only when the region spans the whole width. */
  const bool wrap = o->periodic_x && rg.i0 == 0 && rg.i1 == nx && nx > 2;

  /* 1. Threshold inside the region. */
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++) {
      size_t c = (size_t)i + (size_t)nx * j;
      bool in = i >= rg.i0 && i < rg.i1 && j >= rg.j0 && j < rg.j1;
      w->mask[c] = in && f->gas[c] > o->threshold;
    }

  /* 2. Bed surface, column by column: from the top of the region down, the
   * gas cells before the first dense cell are freeboard (mask 2). */
  for (int i = 0; i < nx; i++) {
    w->surface[i] = rg.j1;
    if (!o->find_surface || i < rg.i0 || i >= rg.i1) continue;
    int j = rg.j1 - 1;
    while (j >= rg.j0 && w->mask[(size_t)i + (size_t)nx * j]) {
      w->mask[(size_t)i + (size_t)nx * j] = 2; /* freeboard */
      j--;
    }
    w->surface[i] = j + 1;
  }

  /* The emulsion level: the median of the dense cells of the region. */
  size_t nd = 0;
  for (int j = rg.j0; j < rg.j1; j++)
    for (int i = rg.i0; i < rg.i1; i++)
      if (!w->mask[(size_t)i + (size_t)nx * j]) w->vals[nd++] = f->gas[(size_t)i + (size_t)nx * j];
  double ge = 0;
  if (nd > 0) {
    gsl_sort(w->vals, 1, nd);
    ge = gsl_stats_median_from_sorted_data(w->vals, 1, nd);
  }
  if (!(ge < 1) || !(ge >= 0)) ge = 0;
  out->emulsion = ge;
  const double inv_void = 1 / (1 - ge);
#define VOID_W(c) fmin(1.0, fmax(0.0, (f->gas[c] - ge) * inv_void))

  /* The bed surface height: the top dense cell and the first freeboard cell
   * hold the fraction phi = (1 - g) / (1 - g_e) of solids; sd over x. */
  out->surface_sd = NAN;
  if (o->find_surface) {
    double sh = 0;
    int ncol = 0, nfree = 0;
    for (int i = rg.i0; i < rg.i1; i++) {
      int s = w->surface[i];
      if (s < rg.j1) nfree++;
      double h = s > rg.j0 ? s - 1 : s;
      for (int j = s > rg.j0 ? s - 1 : s; j <= s && j < rg.j1; j++)
        h += fmin(1.0, fmax(0.0, (1 - f->gas[(size_t)i + (size_t)nx * j]) * inv_void));
      h *= f->dz;
      sh += h;
      ncol++;
      w->vals[i] = h;
    }
    if (nfree > 0 && ncol > 0) {
      double mean = sh / ncol, var = 0;
      for (int i = rg.i0; i < rg.i1; i++) var += (w->vals[i] - mean) * (w->vals[i] - mean);
      out->surface_sd = sqrt(var / ncol);
    }
  }

  /* 3. Union-find over the gas cells: join each cell to its visited
   * neighbours (left, below, below-left, below-right), then across x. */
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++) {
      int c = i + nx * j;
      w->parent[c] = c;
      if (!w->mask[c]) continue;
      if (i > 0 && w->mask[c - 1]) uf_union(w->parent, c, c - 1);
      if (j > 0) {
        if (w->mask[c - nx]) uf_union(w->parent, c, c - nx);
        if (o->connectivity == 8) {
          if (i > 0 && w->mask[c - nx - 1]) uf_union(w->parent, c, c - nx - 1);
          if (i < nx - 1 && w->mask[c - nx + 1]) uf_union(w->parent, c, c - nx + 1);
        }
      }
    }
  if (wrap)
    for (int j = 0; j < nz; j++) {
      int a = nx * j, b = nx - 1 + nx * j; /* first and last cell of row j */
      if (w->mask[a] && w->mask[b]) uf_union(w->parent, a, b);
      if (o->connectivity == 8 && j > 0) {
        if (w->mask[a] && w->mask[b - nx]) uf_union(w->parent, a, b - nx);
        if (w->mask[b] && w->mask[a - nx]) uf_union(w->parent, b, a - nx);
      }
    }

  /* 4. Number the roots and accumulate; a component holding a freeboard
   * cell (a bubble that has opened into the freeboard) is freeboard. */
  int ncomp = 0;
  for (int c = 0; c < nx * nz; c++) {
    w->label[c] = -1;
    if (w->mask[c] && uf_find(w->parent, c) == c) w->label[c] = ncomp++;
  }
  comp_acc *acc = calloc(ncomp ? (size_t)ncomp : 1, sizeof *acc);
  if (!acc) VFB_ERROR(VFB_ENOMEM, "out of memory for %d components", ncomp);
  const double two_pi_over_nx = 2 * M_PI / nx;
  for (int c = 0; c < nx * nz; c++) {
    if (!w->mask[c]) continue;
    int k = w->label[uf_find(w->parent, c)];
    w->label[c] = k;
    double i = c % nx + 0.5;
    acc[k].ncells++;
    if (w->mask[c] == 2) acc[k].freeboard = 1;
    acc[k].sum_cos += cos(two_pi_over_nx * i);
    acc[k].sum_sin += sin(two_pi_over_nx * i);
  }
  /* A component occupying every column of the region is a band of gas
   * across the bed (a slug, or a voidage wave of a 2D model), not a bubble. */
  for (int i = 0; i < nx; i++)
    for (int j = 0; j < nz; j++) {
      int c = i + nx * j;
      if (!w->mask[c]) continue;
      int k = w->label[c];
      if (acc[k].last_col != i + 1) {
        acc[k].ncols++;
        acc[k].last_col = i + 1;
      }
    }
  /* 5. Unwrapped x about the circular mean (plain x without wrap). */
  double *centre = malloc((ncomp ? (size_t)ncomp : 1) * sizeof *centre);
  if (!centre) {
    free(acc);
    VFB_ERROR(VFB_ENOMEM, "out of memory for %d components", ncomp);
  }
  for (int k = 0; k < ncomp; k++) {
    double a = atan2(acc[k].sum_sin, acc[k].sum_cos);
    if (a < 0) a += 2 * M_PI;
    centre[k] = a / two_pi_over_nx;
  }
  for (int c = 0; c < nx * nz; c++) {
    if (!w->mask[c]) continue;
    int k = w->label[c];
    const int row = c / nx; /* integer division: the row index */
    double i = c % nx + 0.5, j = row + 0.5, wt = VOID_W(c);
    if (wrap) {
      while (i - centre[k] > 0.5 * nx) i -= nx;
      while (i - centre[k] < -0.5 * nx) i += nx;
    }
    acc[k].w += wt;
    acc[k].wx += wt * i;
    acc[k].wz += wt * j;
    acc[k].wxx += wt * i * i;
    acc[k].wzz += wt * j * j;
    acc[k].wxz += wt * i * j;
  }
  /* The ring: each dense cell of the region adds its weight to every
   * component among its 8 neighbours (a bubble's smeared edge). */
  for (int jj = rg.j0; jj < rg.j1; jj++)
    for (int ii = rg.i0; ii < rg.i1; ii++) {
      int c = ii + nx * jj;
      if (w->mask[c]) continue;
      double wt = VOID_W(c);
      if (!(wt > 0)) continue;
      int seen[8], nseen = 0;
      for (int dj = -1; dj <= 1; dj++)
        for (int di = -1; di <= 1; di++) {
          int ni = ii + di, nj = jj + dj;
          if (nj < 0 || nj >= nz) continue;
          if (ni < 0 || ni >= nx) {
            if (!wrap) continue;
            ni = (ni + nx) % nx;
          }
          int nc = ni + nx * nj;
          if (w->mask[nc] != 1) continue;
          int k = w->label[nc];
          bool dup = false;
          for (int q = 0; q < nseen; q++) dup |= seen[q] == k;
          if (dup) continue;
          seen[nseen++] = k;
          double i = ii + 0.5, j = jj + 0.5;
          if (wrap) {
            while (i - centre[k] > 0.5 * nx) i -= nx;
            while (i - centre[k] < -0.5 * nx) i += nx;
          }
          acc[k].w += wt;
          acc[k].wx += wt * i;
          acc[k].wz += wt * j;
          acc[k].wxx += wt * i * i;
          acc[k].wzz += wt * j * j;
          acc[k].wxz += wt * i * j;
        }
    }
#undef VOID_W
  /* 6. Keep the components of at least min_area cells that are neither
   * freeboard nor bands (bands are counted apart). */
  int st = VFB_SUCCESS;
  out->bands = 0;
  out->band_area = 0;
  for (int k = 0; k < ncomp && st == VFB_SUCCESS; k++) {
    acc[k].out = -1;
    const double area = acc[k].w * f->dx * f->dz, d_eq = sqrt(4 * area / M_PI);
    if (acc[k].freeboard || acc[k].ncells < o->min_area || d_eq < o->min_diameter) continue;
    if (acc[k].ncols >= rg.i1 - rg.i0 && rg.i1 - rg.i0 > 1) {
      out->bands++;
      out->band_area += area;
      continue;
    }
    vfb_bubble b;
    b.ncells = acc[k].ncells;
    double xc = acc[k].wx / acc[k].w, zc = acc[k].wz / acc[k].w;
    double ixx = (acc[k].wxx / acc[k].w - xc * xc + 1.0 / 12) * f->dx * f->dx;
    double izz = (acc[k].wzz / acc[k].w - zc * zc + 1.0 / 12) * f->dz * f->dz;
    double ixz = (acc[k].wxz / acc[k].w - xc * zc) * f->dx * f->dz;
    b.elongation = vfb_elongation(ixx, izz, ixz);
    if (wrap) xc = fmod(fmod(xc, nx) + nx, nx);
    b.x = f->x0 + xc * f->dx;
    b.z = f->z0 + zc * f->dz;
    b.area = area;
    b.d_eq = d_eq;
    b.label = out->n + 1;
    b.track = -1;
    b.u_rise = NAN;
    acc[k].out = out->n;
    st = list_push(out, &b);
  }
  /* 7. The label map: 0 outside bubbles, list index + 1 inside. */
  for (int c = 0; c < nx * nz; c++) {
    int k = w->mask[c] ? w->label[c] : -1;
    w->label[c] = (k >= 0 && acc[k].out >= 0) ? acc[k].out + 1 : 0;
  }
  free(centre);
  free(acc);
  return st;
}
