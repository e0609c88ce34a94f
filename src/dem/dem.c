/**
 * # The DEM engine: neighbours, forces, velocity Verlet
 *
 * See dem.h for the layout. One step (kick-drift-kick):
 *
 *     v += dt/2 F/m,  w += dt/2 T/I         (half kick)
 *     x += dt v, wrap x into [0, Lx)        (drift)
 *     rebuild the Verlet list if a particle moved more than skin/2
 *     F, T = contacts(x, v, w) + gravity (+ gas)
 *     v += dt/2 F/m,  w += dt/2 T/I         (half kick)
 *
 * which is exact for a free fall (constant acceleration) and second order
 * otherwise.
 */
#include "dem/dem.h"
#include "dem/contact_law.h"

#include "closures/closures.h"
#include "core/constants.h"
#include "core/status.h"

#include <gsl/gsl_rng.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static void *xcalloc(size_t n, size_t size) { return calloc(n ? n : 1, size); }

int vfb_dem_init(vfb_dem *s, int cap, double lx, double ly, double lz, bool top_wall,
                 const vfb_dem_law *law, double dt, double skin) {
  memset(s, 0, sizeof *s);
  s->cap = cap;
  s->lx = lx;
  s->ly = ly;
  s->lz = lz;
  s->top_wall = top_wall;
  s->law = *law;
  vfb_dem_law_init(&s->law);
  s->dt = dt;
  s->skin = skin;
  s->sort = true;
  s->track_energy = true;
  s->track_fc_sum = true;
  s->g = VFB_G0_EARTH;
  size_t c3 = 3 * (size_t)cap;
  s->x = xcalloc(c3, sizeof(double));
  s->v = xcalloc(c3, sizeof(double));
  s->w = xcalloc(c3, sizeof(double));
  s->acc = xcalloc(8 * (size_t)cap, sizeof(double));
  s->fc = xcalloc(c3, sizeof(double));
  s->fc_n = xcalloc(c3, sizeof(double));
  s->x_list = xcalloc(c3, sizeof(double));
  s->r = xcalloc(cap, sizeof(double));
  s->m = xcalloc(cap, sizeof(double));
  s->inertia = xcalloc(cap, sizeof(double));
  s->fc_sum = xcalloc(cap, sizeof(double));
  s->wall_xi = xcalloc(12 * (size_t)cap, sizeof(double));
  s->wall_on = xcalloc(cap, 1);
  s->id = xcalloc(cap, sizeof(int));
  if (!s->x || !s->v || !s->w || !s->acc || !s->fc || !s->fc_n || !s->x_list || !s->r || !s->m ||
      !s->inertia || !s->fc_sum || !s->wall_xi || !s->wall_on || !s->id) {
    vfb_dem_free(s);
    VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate %d particles", cap);
  }
  return VFB_SUCCESS;
}

/* The chunk index of the list (index_chunks), freed and cleared. */
static void free_chunk_index(vfb_dem *s) {
  free(s->chunk_lo);
  free(s->cross_slot);
  free(s->cross_tgt);
  free(s->cross_gstart);
  free(s->cross_f);
  free(s->cross_e);
  s->chunk_lo = s->cross_slot = s->cross_tgt = s->cross_gstart = NULL;
  s->cross_e = NULL;
  s->cross_f = NULL;
}

static void free_lists(vfb_dem *s) {
  free(s->nbr);
  free(s->nbr_start);
  free(s->pair_xi);
  free(s->pair_active);
  free_chunk_index(s);
  free(s->cell_start);
  free(s->cell_part);
  s->nbr = s->nbr_start = NULL;
  s->cell_start = s->cell_part = NULL;
  s->pair_xi = NULL;
  s->pair_active = NULL;
  s->nbr_cap = s->ncell_cap = 0;
}

void vfb_dem_free(vfb_dem *s) {
  free(s->x);
  free(s->v);
  free(s->w);
  free(s->acc);
  free(s->fc);
  free(s->fc_n);
  free(s->x_list);
  free(s->r);
  free(s->m);
  free(s->inertia);
  free(s->fc_sum);
  free(s->wall_xi);
  free(s->wall_on);
  free(s->id);
  free(s->f_gas);
  free_lists(s);
  memset(s, 0, sizeof *s);
}

int vfb_dem_add(vfb_dem *s, const double x[3], const double v[3], double d) {
  if (s->n >= s->cap) return -1;
  int i = s->n++;
  for (int k = 0; k < 3; k++) {
    s->x[3 * i + k] = x[k];
    s->v[3 * i + k] = v[k];
    s->w[3 * i + k] = 0.0;
  }
  for (int k = 0; k < 12; k++) s->wall_xi[12 * (size_t)i + k] = 0.0;
  s->wall_on[i] = 0;
  s->id[i] = i;
  s->r[i] = 0.5 * d;
  s->m[i] = s->law.rho_p * M_PI / 6.0 * d * d * d;
  s->inertia[i] = 0.4 * s->m[i] * s->r[i] * s->r[i];
  s->need_build = true;
  s->mono = false; /* until the next list build looks */
  return i;
}

/* ---------------------------------------------------------------- lists */
static inline double wrap_dx(double dx, double lx) {
  if (dx > 0.5 * lx) return dx - lx;
  if (dx < -0.5 * lx) return dx + lx;
  return dx;
}

/* Reorder a per-particle array of k values: a[new] = a[old_of_new[new]]. */
static void permute_d(double *a, int k, const int *old_of_new, int n, double *scratch) {
  for (int i = 0; i < n; i++)
    for (int c = 0; c < k; c++) scratch[(size_t)k * i + c] = a[(size_t)k * old_of_new[i] + c];
  memcpy(a, scratch, (size_t)n * k * sizeof(double));
}

/* Chunks (a fixed number for a given n, whatever the threads) and the
 * cross-chunk slots of the current list. */
static int index_chunks(vfb_dem *s) {
  int n = s->n;
  /* an even number (two threads share them evenly) of chunks of about
   * VFB_DEM_CHUNK_SIZE particles */
  int nchunk = n / VFB_DEM_CHUNK_SIZE;
  nchunk = nchunk > 1 ? nchunk - nchunk % 2 : 1;
  nchunk = nchunk > VFB_DEM_MAX_CHUNKS ? VFB_DEM_MAX_CHUNKS : nchunk;
  free_chunk_index(s);
  size_t ne = (size_t)s->nbr_start[n];
  s->chunk_lo = malloc(((size_t)nchunk + 1) * sizeof(int));
  s->cross_slot = malloc((ne + 1) * sizeof(int));
  int *count = calloc((size_t)n + 1, sizeof(int));
  if (!s->chunk_lo || !s->cross_slot || !count) {
    free(count);
    VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate the chunk index");
  }
  s->nchunk = nchunk;
  for (int c = 0; c <= nchunk; c++) s->chunk_lo[c] = (int)((long)n * c / nchunk);
  int ncross = 0;
  for (int c = 0; c < nchunk; c++)
    for (int i = s->chunk_lo[c]; i < s->chunk_lo[c + 1]; i++)
      for (int e = s->nbr_start[i]; e < s->nbr_start[i + 1]; e++) {
        s->cross_slot[e] = -1;
        if (s->nbr[e] >= s->chunk_lo[c + 1]) {
          count[s->nbr[e]]++;
          ncross++;
        }
      }
  int ngroups = 0;
  for (int j = 0; j < n; j++) ngroups += count[j] > 0;
  s->cross_tgt = malloc(((size_t)ngroups + 1) * sizeof(int));
  s->cross_gstart = malloc(((size_t)ngroups + 2) * sizeof(int));
  s->cross_f = malloc((10 * (size_t)ncross + 10) * sizeof(double));
  s->cross_e = malloc(((size_t)ncross + 1) * sizeof(int));
  if (!s->cross_tgt || !s->cross_gstart || !s->cross_f || !s->cross_e) {
    free(count);
    VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate the chunk index");
  }
  /* groups in target order; count[j] becomes the next free slot of j */
  int g = 0, at = 0;
  for (int j = 0; j < n; j++)
    if (count[j] > 0) {
      s->cross_tgt[g] = j;
      s->cross_gstart[g] = at;
      at += count[j];
      count[j] = s->cross_gstart[g];
      g++;
    }
  s->cross_gstart[g] = at;
  for (int c = 0; c < nchunk; c++)
    for (int i = s->chunk_lo[c]; i < s->chunk_lo[c + 1]; i++)
      for (int e = s->nbr_start[i]; e < s->nbr_start[i + 1]; e++)
        if (s->nbr[e] >= s->chunk_lo[c + 1]) {
          s->cross_slot[e] = count[s->nbr[e]]++;
          s->cross_e[s->cross_slot[e]] = e;
        }
  s->n_cross = ncross;
  s->n_cross_groups = ngroups;
  free(count);
  return VFB_SUCCESS;
}

/* Linked cells by counting sort (x slowest): the cell grid of the current
 * positions (cells at least 2 r_max + skin wide) into s, every particle's
 * cell into cell_of (n ints), the particles of each cell into s->cell_part
 * from s->cell_start. */
static int bin_particles(vfb_dem *s, int *cell_of) {
  int n = s->n;
  double rmax = 0, zmax = 0;
  for (int i = 0; i < n; i++) {
    rmax = s->r[i] > rmax ? s->r[i] : rmax;
    zmax = fmax(zmax, s->x[3 * i + 2]);
  }
  double cs = 2.0 * rmax + s->skin;
  int ncx = (int)floor(s->lx / cs);
  if (ncx < 1) ncx = 1; /* below 3 columns every column is visited once */
  double csx = s->lx / ncx;
  int ncy = (int)floor(s->ly / cs);
  if (ncy < 1) ncy = 1;
  double csy = s->ly / ncy;
  int ncz = (int)floor(zmax / cs) + 1;
  if (ncz < 1) ncz = 1;
  int ncell = ncx * ncy * ncz;
  if (ncell + 1 > s->ncell_cap || !s->cell_start) {
    free(s->cell_start);
    s->ncell_cap = ncell + 1;
    s->cell_start = malloc((size_t)s->ncell_cap * sizeof(int));
    if (!s->cell_start) VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate %d cells", ncell);
  }
  if (!s->cell_part) {
    s->cell_part = malloc((size_t)s->cap * sizeof(int) + 1);
    if (!s->cell_part) VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate the cell list");
  }
  int *fill = calloc((size_t)ncell + 1, sizeof(int)); /* the next free place of each cell */
  if (!fill) VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate the cell list");
  memset(s->cell_start, 0, (size_t)(ncell + 1) * sizeof(int));
  for (int i = 0; i < n; i++) {
    int cx = (int)(s->x[3 * i] / csx), cy = (int)(s->x[3 * i + 1] / csy),
        cz = (int)(s->x[3 * i + 2] / cs);
    cx = cx < 0 ? 0 : (cx >= ncx ? ncx - 1 : cx);
    cy = cy < 0 ? 0 : (cy >= ncy ? ncy - 1 : cy);
    cz = cz < 0 ? 0 : (cz >= ncz ? ncz - 1 : cz);
    cell_of[i] = (cx * ncz + cz) * ncy + cy;
    s->cell_start[cell_of[i] + 1]++;
  }
  for (int c = 0; c < ncell; c++) s->cell_start[c + 1] += s->cell_start[c];
  memcpy(fill, s->cell_start, (size_t)ncell * sizeof(int));
  for (int i = 0; i < n; i++) s->cell_part[fill[cell_of[i]]++] = i;
  free(fill);
  s->ncx = ncx;
  s->ncy = ncy;
  s->ncz = ncz;
  s->cell_size = cs;
  return VFB_SUCCESS;
}

/* Spatial sort: the particles reordered by cell, particle k of the new
 * order being cell_part[k] of the old (*old_of_new, n ints: free it);
 * cell_of follows, and the cells then hold 0, 1, ... n-1 in order. */
static int sort_by_cell(vfb_dem *s, int *cell_of, int **old_of_new) {
  int n = s->n;
  int *old = malloc((size_t)n * sizeof(int));
  double *scratch = malloc(12 * (size_t)n * sizeof(double));
  /* the int and byte arrays through an int scratch */
  int *iscr = malloc((size_t)n * sizeof(int) + 1);
  if (!old || !scratch || !iscr) {
    free(old);
    free(scratch);
    free(iscr);
    VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate the sort buffers");
  }
  memcpy(old, s->cell_part, (size_t)n * sizeof(int));
  permute_d(s->x, 3, old, n, scratch);
  permute_d(s->v, 3, old, n, scratch);
  permute_d(s->w, 3, old, n, scratch);
  permute_d(s->r, 1, old, n, scratch);
  permute_d(s->m, 1, old, n, scratch);
  permute_d(s->inertia, 1, old, n, scratch);
  permute_d(s->wall_xi, 12, old, n, scratch);
  if (s->f_gas) permute_d(s->f_gas, 3, old, n, scratch);
  for (int k = 0; k < n; k++) iscr[k] = s->id[old[k]];
  memcpy(s->id, iscr, (size_t)n * sizeof(int));
  for (int k = 0; k < n; k++) iscr[k] = cell_of[old[k]];
  memcpy(cell_of, iscr, (size_t)n * sizeof(int));
  for (int k = 0; k < n; k++) iscr[k] = s->wall_on[old[k]];
  for (int k = 0; k < n; k++) s->wall_on[k] = (unsigned char)iscr[k];
  free(iscr);
  for (int k = 0; k < n; k++) s->cell_part[k] = k;
  free(scratch);
  *old_of_new = old;
  return VFB_SUCCESS;
}

/* The pair search: each particle's half list, the partners j > i in its
 * and the neighbouring cells within r_i + r_j + skin, in CSR form
 * (*start: n + 1 ints, *nbr: start[n]; free them). Pass 1 counts, pass 2
 * fills. */
static int search_pairs(const vfb_dem *s, const int *cell_of, int **start_out, int **nbr_out) {
  const int n = s->n, ncx = s->ncx, ncy = s->ncy, ncz = s->ncz;
  int *start = malloc(((size_t)n + 1) * sizeof(int));
  int *nbr = NULL;
  if (!start) VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate the neighbour list");
  start[0] = 0;
  for (int pass = 0; pass < 2; pass++) {
#pragma omp parallel for schedule(static) if (n >= VFB_DEM_PARALLEL_MIN)
    for (int i = 0; i < n; i++) {
      int c = cell_of[i];
      int cy = c % ncy, cz = (c / ncy) % ncz, cx = c / (ncy * ncz);
      int cnt = 0, at = pass ? start[i] : 0;
      const double *xi = s->x + 3 * i;
      int dx_lo = ncx >= 3 ? -1 : -cx, dx_hi = ncx >= 3 ? 1 : ncx - 1 - cx;
      for (int dx = dx_lo; dx <= dx_hi; dx++) {
        int x = (cx + dx + ncx) % ncx;
        for (int dz = -1; dz <= 1; dz++) {
          int z = cz + dz;
          if (z < 0 || z >= ncz) continue;
          for (int dy = -1; dy <= 1; dy++) {
            int y = cy + dy;
            if (y < 0 || y >= ncy) continue;
            int cc = (x * ncz + z) * ncy + y;
            for (int p = s->cell_start[cc]; p < s->cell_start[cc + 1]; p++) {
              int j = s->cell_part[p];
              if (j <= i) continue;
              const double *xj = s->x + 3 * j;
              double ddx = wrap_dx(xi[0] - xj[0], s->lx), ddy = xi[1] - xj[1], ddz = xi[2] - xj[2];
              double rc = s->r[i] + s->r[j] + s->skin;
              if (ddx * ddx + ddy * ddy + ddz * ddz < rc * rc) {
                if (pass) nbr[at + cnt] = j;
                cnt++;
              }
            }
          }
        }
      }
      if (!pass) start[i + 1] = cnt;
    }
    if (!pass) {
      for (int i = 0; i < n; i++) start[i + 1] += start[i];
      nbr = malloc(((size_t)start[n] + 1) * sizeof(int));
      if (!nbr) {
        free(start);
        VFB_ERROR(VFB_ENOMEM, "dem: cannot grow the neighbour list");
      }
    }
  }
  /* each list sorted by j (a deterministic order whatever the cell layout) */
  for (int i = 0; i < n; i++)
    for (int a = start[i] + 1; a < start[i + 1]; a++) {
      int v = nbr[a], b = a - 1;
      while (b >= start[i] && nbr[b] > v) {
        nbr[b + 1] = nbr[b];
        b--;
      }
      nbr[b + 1] = v;
    }
  *start_out = start;
  *nbr_out = nbr;
  return VFB_SUCCESS;
}

/* The tangential history of the new list (start, nbr) from the old one in
 * s, which names particles by their order before this build (old_of_new;
 * NULL: the same order): xi_new and act_new per entry. */
static void carry_history(const vfb_dem *s, const int *start, const int *nbr, const int *old_of_new,
                          double *xi_new, unsigned char *act_new) {
  const int n = s->n, n_old = s->n_list;
  const int *os = s->nbr_start, *on = s->nbr;
#pragma omp parallel for schedule(static) if (n >= VFB_DEM_PARALLEL_MIN)
  for (int i = 0; i < n; i++) {
    int oi = old_of_new ? old_of_new[i] : i;
    for (int e = start[i]; e < start[i + 1]; e++) {
      int oj = old_of_new ? old_of_new[nbr[e]] : nbr[e];
      int a = oi < oj ? oi : oj, b = oi < oj ? oj : oi;
      if (a >= n_old || b >= n_old) continue;
      int lo = os[a], hi = os[a + 1]; /* binary search for b in a's sorted old list */
      while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (on[mid] < b)
          lo = mid + 1;
        else
          hi = mid;
      }
      if (lo < os[a + 1] && on[lo] == b && s->pair_active[lo]) {
        /* the history is the shear of the lower index's side; the pair's
         * sides swap when the sort swaps their order */
        double sg = oi < oj ? 1.0 : -1.0;
        xi_new[3 * e] = sg * s->pair_xi[3 * (size_t)lo];
        xi_new[3 * e + 1] = sg * s->pair_xi[3 * (size_t)lo + 1];
        xi_new[3 * e + 2] = sg * s->pair_xi[3 * (size_t)lo + 2];
        act_new[e] = 1;
      }
    }
  }
}

/* A new Verlet list: the particles binned into linked cells, reordered by
 * cell when sorting is on, then each particle's half list (the pair
 * search); the tangential history moves over from the old list, and the
 * chunk index follows. */
static int build_lists(vfb_dem *s) {
  int n = s->n;
  int *cell_of = malloc((size_t)n * sizeof(int) + 1);
  if (!cell_of) VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate the cell list");
  int st = bin_particles(s, cell_of);
  int *old_of_new = NULL;
  if (!st && s->sort && n >= VFB_DEM_SORT_MIN) st = sort_by_cell(s, cell_of, &old_of_new);
  int *start = NULL, *nbr = NULL;
  if (!st) st = search_pairs(s, cell_of, &start, &nbr);
  free(cell_of);
  if (st) {
    free(old_of_new);
    return st;
  }
  /* pair data of the new list */
  size_t ne = (size_t)start[n];
  double *xi_new = calloc(3 * ne + 3, sizeof(double));
  unsigned char *act_new = calloc(ne + 1, 1);
  if (!xi_new || !act_new) {
    free(xi_new);
    free(act_new);
    free(nbr);
    free(start);
    free(old_of_new);
    VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate the pair data");
  }
  if (s->pair_xi && s->nbr_start) carry_history(s, start, nbr, old_of_new, xi_new, act_new);
  free(old_of_new);
  free(s->nbr);
  free(s->nbr_start);
  free(s->pair_xi);
  free(s->pair_active);
  s->nbr = nbr;
  s->nbr_start = start;
  s->nbr_cap = (int)ne;
  s->pair_xi = xi_new;
  s->pair_active = act_new;
  s->n_list = n;
  VFB_TRY(index_chunks(s));
  /* one size and mass: constant R* and m* */
  s->mono = true;
  for (int i = 1; i < n && s->mono; i++) s->mono = s->r[i] == s->r[0] && s->m[i] == s->m[0];
  memcpy(s->x_list, s->x, 3 * (size_t)n * sizeof(double));
  s->list_builds++;
  return VFB_SUCCESS;
}

/* --------------------------------------------------------------- forces */
static inline void cross(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

/* Contact of particle i with a plane wall at distance `gap` from its
 * centre, inward normal n; the wall's shear history is slot `w` of i.
 * a: i's accumulator (force, |F| sum, torque). */
static inline double wall_contact(vfb_dem *s, int i, int w, double gap, const double n[3],
                                  double *a, double *fcn, double wf[3]) {
  double *xi = s->wall_xi + 12 * (size_t)i + 3 * w;
  double delta = s->r[i] - gap;
  if (delta <= 0) {
    if (s->wall_on[i] & (1u << w)) {
      xi[0] = xi[1] = xi[2] = 0.0; /* contact over: history cleared */
      s->wall_on[i] &= (unsigned char)~(1u << w);
    }
    return 0.0;
  }
  s->wall_on[i] |= (unsigned char)(1u << w);
  double ri = s->r[i];
  double wr[3], rw[3];
  const double *vi = s->v + 3 * i, *wi = s->w + 3 * i;
  double rwn[3] = {ri * wi[0], ri * wi[1], ri * wi[2]};
  cross(rwn, n, wr);
  for (int k = 0; k < 3; k++) rw[k] = vi[k] - wr[k];
  double f_n[3], f_t[3];
  double e = vfb_dem_contact_inline(&s->law, s->law.y_star_wall, s->law.g_star_wall, delta, ri,
                                    s->m[i], n, rw, xi, s->dt, f_n, f_t);
  double tq[3], rn[3] = {-ri * n[0], -ri * n[1], -ri * n[2]};
  cross(rn, f_t, tq);
  for (int k = 0; k < 3; k++) {
    a[k] += f_n[k] + f_t[k];
    fcn[k] += f_n[k];
    a[4 + k] += tq[k];
    wf[k] -= f_n[k] + f_t[k];
  }
  a[3] += sqrt((f_n[0] + f_t[0]) * (f_n[0] + f_t[0]) + (f_n[1] + f_t[1]) * (f_n[1] + f_t[1]) +
               (f_n[2] + f_t[2]) * (f_n[2] + f_t[2]));
  return e;
}

/* What one force pass reads of the particles and the contact law, for the
 * pair loop (taken by value, so that it lives in registers). */
typedef struct {
  const int *start, *nbr, *cross_slot;
  const double *x, *v, *w, *r, *m;
  double *acc, *pxi, *cf, *fc_n; /* accumulators, histories, cross slots, normal forces */
  unsigned char *act;            /* the pairs in contact */
  double lx, dt, mu, y_star, g_star, damp_n, damp_t;
  double r_eff_mono, m_eff_mono; /* R* and m* of one bead size (mono) */
  bool mono, track, want_e, want_mag;
} force_pass;

/* The distance test of the list entries e0..e1-1 of particle i (at xi,
 * radius ri): the touching ones into touch_e and their separation (x, y,
 * z, squared distance) into touch_d, without a branch (the test is
 * unpredictable); the count is returned. An entry no longer touching has
 * its history cleared. */
static inline int touching_pairs(const force_pass P, const double *xi_, double ri, int e0, int e1,
                                 int *touch_e, double *touch_d) {
  int nt = 0;
  for (int e = e0; e < e1; e++) {
    const double *xj = P.x + 3 * P.nbr[e];
    double d0 = wrap_dx(xi_[0] - xj[0], P.lx), d1 = xi_[1] - xj[1], d2 = xi_[2] - xj[2];
    double dist2 = d0 * d0 + d1 * d1 + d2 * d2, rsum = ri + P.r[P.nbr[e]];
    /* 0 or 1 (the ?: lets the static analyzer see it; the same code) */
    const int touch = dist2 < rsum * rsum ? 1 : 0;
    touch_e[nt] = e;
    touch_d[4 * nt] = d0;
    touch_d[4 * nt + 1] = d1;
    touch_d[4 * nt + 2] = d2;
    touch_d[4 * nt + 3] = dist2;
    nt += touch;
    if (P.act[e] > touch) { /* contact over: history cleared */
      P.act[e] = 0;
      double *xi = P.pxi + 3 * (size_t)e;
      xi[0] = xi[1] = xi[2] = 0.0;
    }
  }
  return nt;
}

/* The pair force of the touching entry e (partner j, separation d: x, y,
 * z, squared distance) of particle i: Hertz-Mindlin (contact_law.h, the
 * same law as vfb_dem_contact_inline, written out for the pair loop), the
 * history updated; +F on i's accumulator a (force, |F| sum, torque) and
 * fcn, -F on j when j is in the chunk (below hi), else into j's slot. */
static inline void pair_force(const force_pass P, int i, int e, const double *d, int hi, double *a,
                              double *fcn, double *e_el) {
  const int j = P.nbr[e];
  const double d0 = d[0], d1 = d[1], d2 = d[2], dist2 = d[3];
  const double *vi = P.v + 3 * i, *wi = P.w + 3 * i;
  const double ri = P.r[i], mi = P.m[i];
  const double rj = P.r[j], rsum = ri + rj;
  double *xi = P.pxi + 3 * (size_t)e;
  double dist = sqrt(dist2), inv = 1.0 / dist;
  double n0 = d0 * inv, n1 = d1 * inv, n2 = d2 * inv;
  double delta = rsum - dist;
  const double *vj = P.v + 3 * j, *wj = P.w + 3 * j;
  double r_eff, m_eff;
  if (P.mono) {
    r_eff = P.r_eff_mono;
    m_eff = P.m_eff_mono;
  } else {
    r_eff = ri * rj / rsum;
    m_eff = mi * P.m[j] / (mi + P.m[j]);
  }
  /* contact-point velocity of i relative to j: v_i - v_j - (R_i w_i + R_j w_j) x n */
  double q0 = ri * wi[0] + rj * wj[0], q1 = ri * wi[1] + rj * wj[1], q2 = ri * wi[2] + rj * wj[2];
  double vr0 = vi[0] - vj[0] - (q1 * n2 - q2 * n1);
  double vr1 = vi[1] - vj[1] - (q2 * n0 - q0 * n2);
  double vr2 = vi[2] - vj[2] - (q0 * n1 - q1 * n0);
  double sq = sqrt(r_eff * delta);
  double k_n = (4.0 / 3.0) * P.y_star * sq, k_t = 8.0 * P.g_star * sq;
  double root = sqrt(sq * m_eff);
  double gamma_n = root * P.damp_n, gamma_t = root * P.damp_t;
  double v_n = vr0 * n0 + vr1 * n1 + vr2 * n2;
  double fn = k_n * delta - gamma_n * v_n;
  double vt0 = vr0 - v_n * n0, vt1 = vr1 - v_n * n1, vt2 = vr2 - v_n * n2;
  double x0 = xi[0] + vt0 * P.dt, x1 = xi[1] + vt1 * P.dt, x2 = xi[2] + vt2 * P.dt;
  double xn = x0 * n0 + x1 * n1 + x2 * n2;
  x0 -= xn * n0;
  x1 -= xn * n1;
  x2 -= xn * n2;
  double ft0 = -k_t * x0 - gamma_t * vt0, ft1 = -k_t * x1 - gamma_t * vt1,
         ft2 = -k_t * x2 - gamma_t * vt2;
  double ft_sq = ft0 * ft0 + ft1 * ft1 + ft2 * ft2, ft_limit = P.mu * fabs(fn);
  if (ft_sq > ft_limit * ft_limit) {
    double scale = ft_limit / sqrt(ft_sq);
    ft0 *= scale;
    ft1 *= scale;
    ft2 *= scale;
    x0 = k_t > 0 ? -(ft0 + gamma_t * vt0) / k_t : 0.0;
    x1 = k_t > 0 ? -(ft1 + gamma_t * vt1) / k_t : 0.0;
    x2 = k_t > 0 ? -(ft2 + gamma_t * vt2) / k_t : 0.0;
  }
  xi[0] = x0;
  xi[1] = x1;
  xi[2] = x2;
  P.act[e] = 1;
  if (P.want_e) *e_el += 0.4 * k_n * delta * delta + 0.5 * k_t * (x0 * x0 + x1 * x1 + x2 * x2);
  double F0 = fn * n0 + ft0, F1 = fn * n1 + ft1, F2 = fn * n2 + ft2;
  double mag = P.want_mag ? sqrt(F0 * F0 + F1 * F1 + F2 * F2) : 0.0;
  /* n x F_t: the torque on i is -R_i n x F_t, on j -R_j n x F_t */
  double c0 = n1 * ft2 - n2 * ft1, c1 = n2 * ft0 - n0 * ft2, c2 = n0 * ft1 - n1 * ft0;
  a[0] += F0;
  a[1] += F1;
  a[2] += F2;
  a[3] += mag;
  a[4] -= ri * c0;
  a[5] -= ri * c1;
  a[6] -= ri * c2;
  if (P.track) {
    fcn[0] += fn * n0;
    fcn[1] += fn * n1;
    fcn[2] += fn * n2;
  }
  if (j < hi) {
    double *aj = P.acc + 8 * (size_t)j;
    aj[0] -= F0;
    aj[1] -= F1;
    aj[2] -= F2;
    aj[3] += mag;
    aj[4] -= rj * c0;
    aj[5] -= rj * c1;
    aj[6] -= rj * c2;
    if (P.track) {
      P.fc_n[3 * j] -= fn * n0;
      P.fc_n[3 * j + 1] -= fn * n1;
      P.fc_n[3 * j + 2] -= fn * n2;
    }
  } else {
    double *p = P.cf + 10 * (size_t)P.cross_slot[e];
    p[0] = F0;
    p[1] = F1;
    p[2] = F2;
    p[3] = c0;
    p[4] = c1;
    p[5] = c2;
    p[6] = mag;
    p[7] = fn * n0;
    p[8] = fn * n1;
    p[9] = fn * n2;
  }
}

/* The wall forces on particle i (at xi, radius ri): bottom z = 0, y = 0,
 * y = Ly, lid z = Lz, each only when touching; into i's accumulator a and
 * fcn, the walls' forces wf (4 x 3), the elastic energy e_el. */
static inline void wall_forces(vfb_dem *s, int i, const double *xi_, double ri, double *a,
                               double *fcn, double *wf, double *e_el) {
  static const double n_bottom[3] = {0, 0, 1}, n_y0[3] = {0, 1, 0}, n_y1[3] = {0, -1, 0},
                      n_top[3] = {0, 0, -1};
  if (xi_[2] < ri || s->wall_on[i]) {
    *e_el += wall_contact(s, i, 0, xi_[2], n_bottom, a, fcn, wf + 0);
    *e_el += wall_contact(s, i, 1, xi_[1], n_y0, a, fcn, wf + 3);
    *e_el += wall_contact(s, i, 2, s->ly - xi_[1], n_y1, a, fcn, wf + 6);
    if (s->top_wall) *e_el += wall_contact(s, i, 3, s->lz - xi_[2], n_top, a, fcn, wf + 9);
  } else {
    if (xi_[1] < ri) *e_el += wall_contact(s, i, 1, xi_[1], n_y0, a, fcn, wf + 3);
    if (s->ly - xi_[1] < ri) *e_el += wall_contact(s, i, 2, s->ly - xi_[1], n_y1, a, fcn, wf + 6);
    if (s->top_wall && s->lz - xi_[2] < ri)
      *e_el += wall_contact(s, i, 3, s->lz - xi_[2], n_top, a, fcn, wf + 9);
  }
}

/* Particle i's contact force (a: force, |F| sum) and its normal part fcn
 * into fc, fc_sum, fc_n; then gravity (gx, gz: the tilted g) and the gas
 * force (drag + pressure gradient, once per gas step by vfb_dem_gas_forces,
 * held over the DEM sub-steps) added to a. */
static inline void body_forces(vfb_dem *s, int i, bool track, double gx, double gz, double *a,
                               const double *fcn) {
  const double mi = s->m[i];
  s->fc[3 * i] = a[0];
  s->fc[3 * i + 1] = a[1];
  s->fc[3 * i + 2] = a[2];
  s->fc_sum[i] = a[3];
  if (track) {
    s->fc_n[3 * i] = fcn[0];
    s->fc_n[3 * i + 1] = fcn[1];
    s->fc_n[3 * i + 2] = fcn[2];
  }
  a[0] += mi * gx;
  a[2] += mi * gz;
  if (s->f_gas) {
    a[0] += s->f_gas[3 * i];
    a[1] += s->f_gas[3 * i + 1];
    a[2] += s->f_gas[3 * i + 2];
  }
}

/* The cross-chunk slots added to their targets, per target in source order
 * (a slot of a pair not in contact is stale and skipped). */
static void add_cross_slots(vfb_dem *s) {
  const int ng = s->n_cross_groups;
  const bool track = s->track_fc_n;
  double *acc = s->acc;
  const double *cf = s->cross_f;
#pragma omp parallel for schedule(static) if (ng > 256 && s->nchunk > 1)
  for (int g = 0; g < ng; g++) {
    int j = s->cross_tgt[g];
    double *aj = acc + 8 * (size_t)j;
    double rj = s->r[j];
    for (int q = s->cross_gstart[g]; q < s->cross_gstart[g + 1]; q++) {
      if (!s->pair_active[s->cross_e[q]]) continue;
      const double *p = cf + 10 * (size_t)q;
      for (int k = 0; k < 3; k++) {
        aj[k] -= p[k];
        s->fc[3 * j + k] -= p[k];
        aj[4 + k] -= rj * p[3 + k];
        if (track) s->fc_n[3 * j + k] -= p[7 + k];
      }
      aj[3] += p[6];
      s->fc_sum[j] += p[6];
    }
  }
}

/* Forces for the current positions and (half-step) velocities. Each chunk
 * (in parallel) zeroes its particles' accumulators, then visits its pairs
 * in order: +F on i, -F on j when j is in the chunk, else into j's slot;
 * then i's walls, gravity, gas. A serial-order pass adds the slots. The
 * order of every sum is fixed by n, so any number of threads gives the same
 * bits. The closing half kick cannot go into this pass: the pairs read the
 * velocities of both particles. */
static int forces(vfb_dem *s, bool rebuild) {
  if (rebuild) VFB_TRY(build_lists(s));
  const double gx = s->g * sin(s->tilt), gz = -s->g * cos(s->tilt);
  const int nchunk = s->nchunk;
  double e_part[VFB_DEM_MAX_CHUNKS], wf_part[VFB_DEM_MAX_CHUNKS][12];
  const bool mono = s->mono && s->n > 0;
  force_pass P = {.start = s->nbr_start,
                  .nbr = s->nbr,
                  .cross_slot = s->cross_slot,
                  .x = s->x,
                  .v = s->v,
                  .w = s->w,
                  .r = s->r,
                  .m = s->m,
                  .acc = s->acc,
                  .pxi = s->pair_xi,
                  .cf = s->cross_f,
                  .fc_n = s->fc_n,
                  .act = s->pair_active,
                  .lx = s->lx,
                  .dt = s->dt,
                  .mu = s->law.friction,
                  .y_star = s->law.y_star,
                  .g_star = s->law.g_star,
                  .damp_n = s->law.damp_n,
                  .damp_t = s->law.damp_t,
                  .r_eff_mono = mono ? 0.5 * s->r[0] : 0,
                  .m_eff_mono = mono ? 0.5 * s->m[0] : 0,
                  .mono = mono,
                  .track = s->track_fc_n,
                  .want_e = s->track_energy,
                  .want_mag = s->track_fc_sum};
  /* P private to each thread: a copy in registers, which the stores of the
   * pair loop cannot alias */
#pragma omp parallel for schedule(static) if (nchunk > 1) firstprivate(P)
  for (int c = 0; c < nchunk; c++) {
    const int lo = s->chunk_lo[c], hi = s->chunk_lo[c + 1];
    memset(P.acc + 8 * (size_t)lo, 0, 8 * (size_t)(hi - lo) * sizeof(double));
    if (P.track) memset(P.fc_n + 3 * (size_t)lo, 0, 3 * (size_t)(hi - lo) * sizeof(double));
    double e_el = 0, wf[12] = {0};
    for (int i = lo; i < hi; i++) {
      const double *xi_ = P.x + 3 * i;
      const double ri = P.r[i];
      double *ai = P.acc + 8 * (size_t)i;
      double a[7] = {ai[0], ai[1], ai[2], ai[3], ai[4], ai[5], ai[6]};
      double fcn[3] = {0, 0, 0};
      if (P.track) {
        fcn[0] = P.fc_n[3 * i];
        fcn[1] = P.fc_n[3 * i + 1];
        fcn[2] = P.fc_n[3 * i + 2];
      }
      /* in blocks: first the distance test of every entry, then the pair
       * force of the touching ones */
      for (int e0 = P.start[i]; e0 < P.start[i + 1]; e0 += VFB_DEM_BLOCK) {
        const int e1 = e0 + VFB_DEM_BLOCK < P.start[i + 1] ? e0 + VFB_DEM_BLOCK : P.start[i + 1];
        int touch_e[VFB_DEM_BLOCK];
        double touch_d[4 * VFB_DEM_BLOCK];
        const int nt = touching_pairs(P, xi_, ri, e0, e1, touch_e, touch_d);
        for (int q = 0; q < nt; q++)
          pair_force(P, i, touch_e[q], touch_d + 4 * q, hi, a, fcn, &e_el);
      }
      wall_forces(s, i, xi_, ri, a, fcn, wf, &e_el);
      body_forces(s, i, P.track, gx, gz, a, fcn);
      for (int k = 0; k < 7; k++) ai[k] = a[k];
    }
    e_part[c] = e_el;
    memcpy(wf_part[c], wf, sizeof wf);
  }
  add_cross_slots(s);
  double e_el = 0, wfs[12] = {0};
  for (int c = 0; c < nchunk; c++) {
    e_el += e_part[c];
    for (int k = 0; k < 12; k++) wfs[k] += wf_part[c][k];
  }
  memcpy(s->wall_force, wfs, sizeof wfs);
  s->e_elastic = e_el;
  return VFB_SUCCESS;
}

int vfb_dem_forces(vfb_dem *s) {
  bool rebuild = s->list_builds == 0 || s->need_build;
  for (int i = 0; i < s->n && !rebuild; i++) {
    double dx = wrap_dx(s->x[3 * i] - s->x_list[3 * i], s->lx);
    double dy = s->x[3 * i + 1] - s->x_list[3 * i + 1], dz = s->x[3 * i + 2] - s->x_list[3 * i + 2];
    if (dx * dx + dy * dy + dz * dz >= 0.25 * s->skin * s->skin) rebuild = true;
  }
  s->need_build = false;
  return forces(s, rebuild);
}

int vfb_dem_step(vfb_dem *s) {
  double h = 0.5 * s->dt, dt = s->dt;
  int bad = -1, stale = s->need_build || s->list_builds == 0;
  double lim2 = 0.25 * s->skin * s->skin;
  const bool mono = s->mono && s->n > 0;
  const double im0 = mono ? 1.0 / s->m[0] : 0, ii0 = mono ? 1.0 / s->inertia[0] : 0;
#pragma omp parallel for schedule(static) if (s->n >= VFB_DEM_PARALLEL_MIN) reduction(max          \
                                                                                      : bad)       \
    reduction(|                                                                                    \
              : stale)
  for (int i = 0; i < s->n; i++) {
    double im = mono ? im0 : 1.0 / s->m[i], ii = mono ? ii0 : 1.0 / s->inertia[i];
    const double *a = s->acc + 8 * (size_t)i;
    for (int k = 0; k < 3; k++) {
      s->v[3 * i + k] += h * a[k] * im;
      s->w[3 * i + k] += h * a[4 + k] * ii;
      s->x[3 * i + k] += dt * s->v[3 * i + k];
    }
    double *x = s->x + 3 * i;
    if (x[0] >= s->lx)
      x[0] -= s->lx;
    else if (x[0] < 0)
      x[0] += s->lx;
    if (!isfinite(x[0] + x[1] + x[2])) bad = i;
    double dx = wrap_dx(x[0] - s->x_list[3 * i], s->lx);
    double dy = x[1] - s->x_list[3 * i + 1], dz = x[2] - s->x_list[3 * i + 2];
    if (dx * dx + dy * dy + dz * dz >= lim2) stale = 1;
  }
  if (bad >= 0)
    VFB_ERROR(VFB_ESOLVER,
              "dem: particle %d has a non-finite position at t = %g s; hint: dt too large for "
              "the contact stiffness (Rayleigh check) or a corrupted input",
              s->id[bad], s->time);
  s->time += dt;
  s->steps++;
  s->need_build = false;
  VFB_TRY(forces(s, stale));
#pragma omp parallel for schedule(static) if (s->n >= VFB_DEM_PARALLEL_MIN)
  for (int i = 0; i < s->n; i++) {
    double im = mono ? h * im0 : h / s->m[i], ii = mono ? h * ii0 : h / s->inertia[i];
    const double *a = s->acc + 8 * (size_t)i;
    for (int k = 0; k < 3; k++) {
      s->v[3 * i + k] += a[k] * im;
      s->w[3 * i + k] += a[4 + k] * ii;
    }
  }
  return VFB_SUCCESS;
}

double vfb_dem_kinetic_energy(const vfb_dem *s) {
  double e = 0;
  for (int i = 0; i < s->n; i++) {
    const double *v = s->v + 3 * i, *w = s->w + 3 * i;
    e += 0.5 * s->m[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) +
         0.5 * s->inertia[i] * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  }
  return e;
}

double vfb_dem_potential_energy(const vfb_dem *s) {
  double e = 0;
  for (int i = 0; i < s->n; i++) e += s->m[i] * s->g * cos(s->tilt) * s->x[3 * i + 2];
  return e + s->e_elastic;
}

double vfb_dem_max_speed(const vfb_dem *s) {
  double v2 = 0;
  for (int i = 0; i < s->n; i++) {
    const double *v = s->v + 3 * i;
    v2 = fmax(v2, v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  }
  return sqrt(v2);
}

void vfb_dem_force_over_weight(const vfb_dem *s, double *mean, double *max) {
  double fm = 0, fx = 0;
  for (int i = 0; i < s->n; i++) {
    double fow = s->fc_sum[i] / (s->m[i] * VFB_G0_EARTH);
    fm += fow / s->n;
    fx = fmax(fx, fow);
  }
  *mean = fm;
  *max = fx;
}

/* ------------------------------------------------------------ insertion */
int vfb_dem_insert_random(vfb_dem *s, int n, double d, double d_spread, double z0, double z1,
                          unsigned long seed, double gap) {
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  if (!rng) return 0;
  gsl_rng_set(rng, seed);
  /* a coarse occupancy grid of cells of one largest diameter for the overlap test */
  double dmax = d * (1.0 + d_spread) + gap;
  int gx = (int)floor(s->lx / dmax), gy = (int)floor(s->ly / dmax),
      gz = (int)floor((z1 - z0) / dmax);
  if (gx < 1) gx = 1;
  if (gy < 1) gy = 1;
  if (gz < 1) gz = 1;
  double cx = s->lx / gx, cy = s->ly / gy, cz = (z1 - z0) / gz;
  size_t ncell = (size_t)gx * gy * gz;
  int *head = malloc(ncell * sizeof(int)), *next = malloc(((size_t)s->cap + 1) * sizeof(int));
  if (!head || !next) {
    free(head);
    free(next);
    gsl_rng_free(rng);
    return 0;
  }
  for (size_t c = 0; c < ncell; c++) head[c] = -1;
  int first = s->n, placed = 0;
  long tries = 0, max_tries = 200L * n + 1000;
  while (placed < n && tries < max_tries && s->n < s->cap) {
    tries++;
    double di = d * (1.0 + d_spread * (2.0 * gsl_rng_uniform(rng) - 1.0));
    double ri = 0.5 * di;
    double p[3] = {s->lx * gsl_rng_uniform(rng), ri + (s->ly - di) * gsl_rng_uniform(rng),
                   z0 + ri + (z1 - z0 - di) * gsl_rng_uniform(rng)};
    if (s->plane) p[1] = 0.5 * s->ly; /* one layer */
    if (s->top_wall && p[2] + ri > s->lz) continue;
    int ix = (int)(p[0] / cx), iy = (int)(p[1] / cy), iz = (int)((p[2] - z0) / cz);
    ix = ix >= gx ? gx - 1 : ix;
    iy = iy >= gy ? gy - 1 : iy;
    iz = iz >= gz ? gz - 1 : iz;
    bool ok = true;
    for (int dz = -1; dz <= 1 && ok; dz++)
      for (int dy = -1; dy <= 1 && ok; dy++)
        for (int dx = gx >= 3 ? -1 : -ix; dx <= (gx >= 3 ? 1 : gx - 1 - ix) && ok; dx++) {
          int zz = iz + dz, yy = iy + dy, xx = (ix + dx + gx) % gx;
          if (zz < 0 || zz >= gz || yy < 0 || yy >= gy) continue;
          for (int j = head[((size_t)zz * gy + yy) * gx + xx]; j >= 0; j = next[j - first]) {
            double ddx = wrap_dx(p[0] - s->x[3 * j], s->lx), ddy = p[1] - s->x[3 * j + 1],
                   ddz = p[2] - s->x[3 * j + 2];
            double rc = ri + s->r[j] + gap;
            if (ddx * ddx + ddy * ddy + ddz * ddz < rc * rc) {
              ok = false;
              break;
            }
          }
        }
    if (!ok) continue;
    double v0[3] = {0, 0, 0};
    int i = vfb_dem_add(s, p, v0, di);
    size_t c = ((size_t)iz * gy + iy) * gx + ix;
    next[i - first] = head[c];
    head[c] = i;
    placed++;
  }
  free(head);
  free(next);
  gsl_rng_free(rng);
  return placed;
}

int vfb_dem_insert_lattice(vfb_dem *s, int n, double d, double d_spread, unsigned long seed,
                           double gap) {
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  if (!rng) return 0;
  gsl_rng_set(rng, seed);
  double a = d * (1.0 + d_spread) * (1.0 + gap);
  int nx = (int)floor(s->lx / a), ny = s->plane ? 1 : (int)floor(s->ly / a);
  if (nx < 1) nx = 1;
  if (ny < 1) ny = 1;
  double ax = s->lx / nx, ay = s->ly / ny;
  double jitter = 0.5 * (fmin(ax, ay) - d * (1.0 + d_spread)); /* keeps every pair apart */
  int placed = 0;
  for (int k = 0; placed < n && s->n < s->cap; k++)
    for (int j = 0; j < ny && placed < n; j++)
      for (int i = 0; i < nx && placed < n; i++) {
        double di = d * (1.0 + d_spread * (2.0 * gsl_rng_uniform(rng) - 1.0));
        double p[3] = {(i + 0.5) * ax + jitter * (2 * gsl_rng_uniform(rng) - 1),
                       (j + 0.5) * ay + jitter * (2 * gsl_rng_uniform(rng) - 1), (k + 0.5) * a};
        if (s->plane) p[1] = 0.5 * s->ly; /* one layer (the jitter drawn all the same) */
        double v0[3] = {0, 0, 0};
        if (s->top_wall && p[2] + 0.5 * a > s->lz) {
          k = INT_MAX - 1;
          j = ny;
          break;
        }
        vfb_dem_add(s, p, v0, di);
        placed++;
      }
  gsl_rng_free(rng);
  return placed;
}

int vfb_dem_check_state(const vfb_dem *s, double tol, char *why, size_t nwhy) {
  for (int i = 0; i < s->n; i++) {
    const double *x = s->x + 3 * i;
    double r = s->r[i];
    if (!(x[0] >= 0 && x[0] < s->lx) || !(x[1] - r >= -tol * 2 * r) ||
        !(x[1] + r <= s->ly + tol * 2 * r) || !(x[2] - r >= -tol * 2 * r) ||
        (s->top_wall && !(x[2] + r <= s->lz + tol * 2 * r)) || !isfinite(x[2])) {
      snprintf(why, nwhy,
               "particle %d at (%g, %g, %g) m with d = %g m lies outside the box [0,%g) x "
               "[0,%g] x [0,%s]; allowed: inside, wall overlap at most %g d",
               i, x[0], x[1], x[2], 2 * r, s->lx, s->ly, s->top_wall ? "Lz" : "inf", tol);
      return i;
    }
  }
  /* pair overlaps: a half list with no skin on a copy without lists (and
   * without sorting: the copy shares the particle arrays) */
  vfb_dem tmp = *s;
  tmp.skin = 0;
  tmp.sort = false;
  tmp.x_list = malloc(3 * (size_t)s->cap * sizeof(double) + 1);
  tmp.cell_start = tmp.cell_part = NULL;
  tmp.ncell_cap = 0;
  tmp.nbr = tmp.nbr_start = NULL;
  tmp.nbr_cap = 0;
  tmp.pair_xi = NULL;
  tmp.pair_active = NULL;
  tmp.chunk_lo = tmp.cross_slot = tmp.cross_tgt = tmp.cross_gstart = tmp.cross_e = NULL;
  tmp.cross_f = NULL;
  int bad = -1;
  if (tmp.x_list && build_lists(&tmp) == VFB_SUCCESS) {
    for (int i = 0; i < s->n && bad < 0; i++)
      for (int e = tmp.nbr_start[i]; e < tmp.nbr_start[i + 1]; e++) {
        int j = tmp.nbr[e];
        double ddx = wrap_dx(s->x[3 * i] - s->x[3 * j], s->lx),
               ddy = s->x[3 * i + 1] - s->x[3 * j + 1], ddz = s->x[3 * i + 2] - s->x[3 * j + 2];
        double dist = sqrt(ddx * ddx + ddy * ddy + ddz * ddz);
        double delta = s->r[i] + s->r[j] - dist;
        double dmin = 2 * fmin(s->r[i], s->r[j]);
        if (delta > tol * dmin) {
          snprintf(why, nwhy,
                   "particles %d and %d overlap by %.3g %% of the smaller diameter; allowed: at "
                   "most %g %%",
                   i, j, 100 * delta / dmin, 100 * tol);
          bad = j;
          break;
        }
      }
  }
  free(tmp.x_list);
  free_lists(&tmp);
  return bad;
}

/* ----------------------------------------------------------- checkpoint */
typedef struct {
  FILE *f;
  bool write;
  int err;
} ckio;

static void blk(ckio *c, void *p, size_t size, size_t n) {
  if (c->err || n == 0) return;
  /* a stream is only written or only read (cppcheck cannot see that) */
  // cppcheck-suppress IOWithoutPositioning
  size_t got = c->write ? fwrite(p, size, n, c->f) : fread(p, size, n, c->f);
  if (got != n) c->err = 1;
}

/* One body for writing and reading (the same order either way). */
static int state_io(vfb_dem *s, ckio *c) {
  int n = s->n, ne = s->nbr_start && s->n_list == s->n ? s->nbr_start[s->n] : 0;
  int has_list = ne > 0 || (s->nbr_start != NULL && s->n_list == s->n);
  int has_gas = s->f_gas != NULL;
  blk(c, &n, sizeof n, 1);
  blk(c, &ne, sizeof ne, 1);
  blk(c, &has_list, sizeof has_list, 1);
  blk(c, &has_gas, sizeof has_gas, 1);
  blk(c, &s->time, sizeof s->time, 1);
  blk(c, &s->steps, sizeof s->steps, 1);
  blk(c, &s->g, sizeof s->g, 1);
  blk(c, &s->list_builds, sizeof s->list_builds, 1);
  if (c->err) VFB_ERROR(VFB_EIO, "dem: checkpoint header unreadable");
  if (!c->write) {
    if (n < 0 || n > s->cap || ne < 0)
      VFB_ERROR(VFB_EINVAL,
                "dem: checkpoint holds %d particles, the engine %d; allowed: the "
                "same scene",
                n, s->cap);
    free_lists(s);
    s->n = n;
    if (has_list) {
      s->nbr_start = malloc(((size_t)n + 1) * sizeof(int));
      s->nbr = malloc(((size_t)ne + 1) * sizeof(int));
      s->pair_xi = malloc((3 * (size_t)ne + 3) * sizeof(double));
      s->pair_active = malloc((size_t)ne + 1);
      if (!s->nbr_start || !s->nbr || !s->pair_xi || !s->pair_active)
        VFB_ERROR(VFB_ENOMEM, "dem: out of memory reading a checkpoint");
      s->nbr_cap = ne;
      s->n_list = n;
    }
    if (has_gas && !s->f_gas) {
      s->f_gas = calloc(3 * (size_t)(s->cap > 0 ? s->cap : 1), sizeof(double));
      if (!s->f_gas) VFB_ERROR(VFB_ENOMEM, "dem: out of memory reading a checkpoint");
    }
  }
  size_t n3 = 3 * (size_t)n;
  blk(c, s->x, sizeof(double), n3);
  blk(c, s->v, sizeof(double), n3);
  blk(c, s->w, sizeof(double), n3);
  blk(c, s->acc, sizeof(double), 8 * (size_t)n);
  blk(c, s->r, sizeof(double), (size_t)n);
  blk(c, s->m, sizeof(double), (size_t)n);
  blk(c, s->inertia, sizeof(double), (size_t)n);
  blk(c, s->fc, sizeof(double), n3);
  blk(c, s->fc_n, sizeof(double), n3);
  blk(c, s->fc_sum, sizeof(double), (size_t)n);
  blk(c, s->x_list, sizeof(double), n3);
  blk(c, s->wall_xi, sizeof(double), 12 * (size_t)n);
  blk(c, s->wall_on, 1, (size_t)n);
  blk(c, s->id, sizeof(int), (size_t)n);
  if (has_list) {
    blk(c, s->nbr_start, sizeof(int), (size_t)n + 1);
    blk(c, s->nbr, sizeof(int), (size_t)ne);
    blk(c, s->pair_xi, sizeof(double), 3 * (size_t)ne);
    blk(c, s->pair_active, 1, (size_t)ne);
  }
  if (has_gas) blk(c, s->f_gas, sizeof(double), n3);
  blk(c, s->wall_force, sizeof(double), 12);
  blk(c, &s->e_elastic, sizeof(double), 1);
  if (c->err) VFB_ERROR(VFB_EIO, "dem: checkpoint truncated or unwritable");
  if (!c->write && has_list) {
    /* what the list build derives: the chunks and slots, one size or not */
    VFB_TRY(index_chunks(s));
    s->mono = true;
    for (int i = 1; i < n && s->mono; i++) s->mono = s->r[i] == s->r[0] && s->m[i] == s->m[0];
    s->need_build = false;
  }
  if (!c->write && !has_list) s->need_build = true;
  return VFB_SUCCESS;
}

int vfb_dem_state_write(const vfb_dem *s, FILE *f) {
  ckio c = {f, true, 0};
  return state_io((vfb_dem *)s, &c);
}

int vfb_dem_state_read(vfb_dem *s, FILE *f) {
  ckio c = {f, false, 0};
  return state_io(s, &c);
}
