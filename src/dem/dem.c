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
  s->g = VFB_G0_EARTH;
  size_t c3 = 3 * (size_t)cap;
  s->x = xcalloc(c3, sizeof(double));
  s->v = xcalloc(c3, sizeof(double));
  s->w = xcalloc(c3, sizeof(double));
  s->f = xcalloc(c3, sizeof(double));
  s->t = xcalloc(c3, sizeof(double));
  s->fc = xcalloc(c3, sizeof(double));
  s->fc_n = xcalloc(c3, sizeof(double));
  s->x_list = xcalloc(c3, sizeof(double));
  s->r = xcalloc(cap, sizeof(double));
  s->m = xcalloc(cap, sizeof(double));
  s->inertia = xcalloc(cap, sizeof(double));
  s->fc_sum = xcalloc(cap, sizeof(double));
  s->wall_xi = xcalloc(12 * (size_t)cap, sizeof(double));
  if (!s->x || !s->v || !s->w || !s->f || !s->t || !s->fc || !s->fc_n || !s->x_list || !s->r ||
      !s->m || !s->inertia || !s->fc_sum || !s->wall_xi) {
    vfb_dem_free(s);
    VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate %d particles", cap);
  }
  return VFB_SUCCESS;
}

void vfb_dem_free(vfb_dem *s) {
  free(s->x);
  free(s->v);
  free(s->w);
  free(s->f);
  free(s->t);
  free(s->fc);
  free(s->fc_n);
  free(s->x_list);
  free(s->r);
  free(s->m);
  free(s->inertia);
  free(s->fc_sum);
  free(s->wall_xi);
  free(s->nbr);
  free(s->in_entry);
  free(s->in_start);
  free(s->nbr_start);
  free(s->nbr_old);
  free(s->pair_xi);
  free(s->pair_f);
  free(s->pair_active);
  free(s->f_gas);
  free(s->cell_start);
  free(s->cell_part);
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
  s->r[i] = 0.5 * d;
  s->m[i] = s->law.rho_p * M_PI / 6.0 * d * d * d;
  s->inertia[i] = 0.4 * s->m[i] * s->r[i] * s->r[i];
  s->need_build = true;
  return i;
}

/* ---------------------------------------------------------------- lists */
static double max_radius(const vfb_dem *s) {
  double r = 0;
  for (int i = 0; i < s->n; i++)
    r = s->r[i] > r ? s->r[i] : r;
  return r;
}

static inline double wrap_dx(double dx, double lx) {
  if (dx > 0.5 * lx) return dx - lx;
  if (dx < -0.5 * lx) return dx + lx;
  return dx;
}

/* Linked cells by counting sort, then each particle's list of the particles
 * within r_i + r_j + skin (full list: j appears in i's list and i in j's). */
static int build_lists(vfb_dem *s) {
  double rmax = max_radius(s);
  double cs = 2.0 * rmax + s->skin;
  double zmax = 0;
  for (int i = 0; i < s->n; i++)
    zmax = fmax(zmax, s->x[3 * i + 2]);
  int ncx = (int)floor(s->lx / cs);
  if (ncx < 1) ncx = 1; /* below 3 columns every column is visited once */
  double csx = s->lx / ncx;
  int ncy = (int)floor(s->ly / cs);
  if (ncy < 1) ncy = 1;
  double csy = s->ly / ncy;
  int ncz = (int)floor(zmax / cs) + 1;
  if (ncz < 1) ncz = 1;
  int ncell = ncx * ncy * ncz;
  if (ncell + 1 > s->ncell_cap) {
    free(s->cell_start);
    s->ncell_cap = ncell + 1;
    s->cell_start = malloc((size_t)s->ncell_cap * sizeof(int));
    if (!s->cell_start) VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate %d cells", ncell);
  }
  if (!s->cell_part) {
    s->cell_part = malloc((size_t)s->cap * sizeof(int) + 1);
    if (!s->cell_part) VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate the cell list");
  }
  int *cell_of = malloc((size_t)s->n * sizeof(int) + 1);
  if (!cell_of) VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate the cell list");
  memset(s->cell_start, 0, (size_t)(ncell + 1) * sizeof(int));
  for (int i = 0; i < s->n; i++) {
    int cx = (int)(s->x[3 * i] / csx), cy = (int)(s->x[3 * i + 1] / csy),
        cz = (int)(s->x[3 * i + 2] / cs);
    cx = cx < 0 ? 0 : (cx >= ncx ? ncx - 1 : cx);
    cy = cy < 0 ? 0 : (cy >= ncy ? ncy - 1 : cy);
    cz = cz < 0 ? 0 : (cz >= ncz ? ncz - 1 : cz);
    cell_of[i] = (cz * ncy + cy) * ncx + cx;
    s->cell_start[cell_of[i] + 1]++;
  }
  for (int c = 0; c < ncell; c++)
    s->cell_start[c + 1] += s->cell_start[c];
  {
    int *fill = malloc((size_t)ncell * sizeof(int) + 1);
    if (!fill) {
      free(cell_of);
      VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate the cell list");
    }
    memcpy(fill, s->cell_start, (size_t)ncell * sizeof(int));
    for (int i = 0; i < s->n; i++)
      s->cell_part[fill[cell_of[i]]++] = i;
    free(fill);
  }
  s->ncx = ncx;
  s->ncy = ncy;
  s->ncz = ncz;
  s->cell_size = cs;

  /* Half Verlet list in CSR form: for each i the particles j > i within
   * r_i + r_j + skin (pass 1 counts, pass 2 fills), and the "incoming" list
   * of each j: the entries (i, j), i < j, that name it. The shear history of
   * a pair lives in its entry and is carried over from the old list. */
  int n = s->n;
  int *start = malloc(((size_t)n + 1) * sizeof(int));
  if (!start) { free(cell_of); VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate the neighbour list"); }
  start[0] = 0;
  for (int pass = 0; pass < 2; pass++) {
    int *nbr = pass ? s->nbr : NULL;
#pragma omp parallel for schedule(static) if (n > 512)
    for (int i = 0; i < n; i++) {
      int c = cell_of[i];
      int cx = c % ncx, cy = (c / ncx) % ncy, cz = c / (ncx * ncy);
      int cnt = 0, at = pass ? start[i] : 0;
      const double *xi = s->x + 3 * i;
      for (int dz = -1; dz <= 1; dz++) {
        int z = cz + dz;
        if (z < 0 || z >= ncz) continue;
        for (int dy = -1; dy <= 1; dy++) {
          int y = cy + dy;
          if (y < 0 || y >= ncy) continue;
          int dx_lo = ncx >= 3 ? -1 : -cx, dx_hi = ncx >= 3 ? 1 : ncx - 1 - cx;
          for (int dx = dx_lo; dx <= dx_hi; dx++) {
            int x = (cx + dx + ncx) % ncx;
            int cc = (z * ncy + y) * ncx + x;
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
      size_t ne = (size_t)start[n];
      if (ne + 1 > (size_t)s->nbr_cap) {
        size_t cap = ne + ne / 4 + 16;
        int *nb = realloc(s->nbr, cap * sizeof(int));
        int *in = realloc(s->in_entry, cap * sizeof(int));
        if (nb) s->nbr = nb;
        if (in) s->in_entry = in;
        if (!nb || !in) { free(start); free(cell_of); VFB_ERROR(VFB_ENOMEM, "dem: cannot grow the neighbour list"); }
        s->nbr_cap = (int)cap;
      }
    }
  }
  /* sort each list by j (deterministic order whatever the cell layout) */
  for (int i = 0; i < n; i++)
    for (int a = start[i] + 1; a < start[i + 1]; a++) {
      int v = s->nbr[a], b = a - 1;
      while (b >= start[i] && s->nbr[b] > v) { s->nbr[b + 1] = s->nbr[b]; b--; }
      s->nbr[b + 1] = v;
    }
  /* pair data of the new list; the history moves over from the old one */
  size_t ne = (size_t)start[n];
  double *xi_new = calloc(3 * ne + 3, sizeof(double));
  double *pf_new = malloc((10 * ne + 10) * sizeof(double));
  unsigned char *act_new = calloc(ne + 1, 1);
  int *in_start = calloc((size_t)n + 2, sizeof(int));
  if (!xi_new || !pf_new || !act_new || !in_start) {
    free(xi_new); free(pf_new); free(act_new); free(in_start); free(start); free(cell_of);
    VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate the pair data");
  }
  if (s->pair_xi && s->nbr_start) {
    int n_old = s->n_list;
#pragma omp parallel for schedule(static) if (n > 512)
    for (int i = 0; i < n; i++) {
      if (i >= n_old) continue;
      int a = s->nbr_start[i], a_end = s->nbr_start[i + 1];
      for (int e = start[i]; e < start[i + 1]; e++) {
        int j = s->nbr[e];
        while (a < a_end && s->nbr_old[a] < j) a++;
        if (a < a_end && s->nbr_old[a] == j && s->pair_active[a]) {
          xi_new[3 * e] = s->pair_xi[3 * a];
          xi_new[3 * e + 1] = s->pair_xi[3 * a + 1];
          xi_new[3 * e + 2] = s->pair_xi[3 * a + 2];
          act_new[e] = 1;
        }
      }
    }
  }
  for (size_t e = 0; e < ne; e++) in_start[s->nbr[e] + 1]++;
  for (int i = 0; i < n; i++) in_start[i + 1] += in_start[i];
  {
    int *fill = malloc(((size_t)n + 1) * sizeof(int));
    if (!fill) {
      free(xi_new); free(pf_new); free(act_new); free(in_start); free(start); free(cell_of);
      VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate the pair data");
    }
    memcpy(fill, in_start, (size_t)n * sizeof(int));
    for (int i = 0; i < n; i++)
      for (int e = start[i]; e < start[i + 1]; e++) s->in_entry[fill[s->nbr[e]]++] = e;
    free(fill);
  }
  /* keep the new list as "old" for the next rebuild */
  free(s->pair_xi); free(s->pair_f); free(s->pair_active); free(s->in_start);
  free(s->nbr_start); free(s->nbr_old);
  s->pair_xi = xi_new;
  s->pair_f = pf_new;
  s->pair_active = act_new;
  s->in_start = in_start;
  s->nbr_start = start;
  s->nbr_old = malloc((ne + 1) * sizeof(int));
  if (!s->nbr_old) { free(cell_of); VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate the neighbour list"); }
  memcpy(s->nbr_old, s->nbr, ne * sizeof(int));
  s->n_list = n;
  free(cell_of);
  memcpy(s->x_list, s->x, 3 * (size_t)s->n * sizeof(double));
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
 * centre, inward normal n; the wall's shear history is slot `w` of i. */
static inline double wall_contact(vfb_dem *s, int i, int w, double gap, const double n[3],
                                  double *fi, double *ti, double *fcn, double *fcs, int *nc,
                                  double wf[3]) {
  double *xi = s->wall_xi + 12 * (size_t)i + 3 * w;
  double delta = s->r[i] - gap;
  if (delta <= 0) {
    xi[0] = xi[1] = xi[2] = 0.0; /* contact over: history cleared */
    return 0.0;
  }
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
    fi[k] += f_n[k] + f_t[k];
    fcn[k] += f_n[k];
    ti[k] += tq[k];
    wf[k] -= f_n[k] + f_t[k];
  }
  *fcs += sqrt((f_n[0] + f_t[0]) * (f_n[0] + f_t[0]) + (f_n[1] + f_t[1]) * (f_n[1] + f_t[1]) +
               (f_n[2] + f_t[2]) * (f_n[2] + f_t[2]));
  (*nc)++;
  return e;
}

/* Forces for the current positions and (half-step) velocities, in two
 * parallel passes: (1) every pair of the half list once, its force on the
 * lower index i stored in the pair's entry (normal part, tangential part,
 * n x F_t, |F|); (2) per particle, the sum of its own entries (+) and of its
 * incoming entries (-: Newton's third law, exact), walls, gravity, gas. The
 * sums run in a fixed order, so any number of threads gives the same bits.
 * The closing half kick cannot go into pass 2: the pairs of pass 1 of the
 * next step read the velocities of both particles. */
static int forces(vfb_dem *s, bool rebuild) {
  if (rebuild) VFB_TRY(build_lists(s));
  double gx = s->g * sin(s->tilt), gz = -s->g * cos(s->tilt);
  double wf[12] = {0};
  double e_el = 0;
  int maxc = 0;
  const int *start = s->nbr_start;
#pragma omp parallel for schedule(static) if (s->n > 512) reduction(+ : e_el)
  for (int i = 0; i < s->n; i++) {
    const double *xi_ = s->x + 3 * i, *vi = s->v + 3 * i, *wi = s->w + 3 * i;
    double ri = s->r[i];
    for (int e = start[i]; e < start[i + 1]; e++) {
      int j = s->nbr[e];
      const double *xj = s->x + 3 * j;
      double d[3] = {wrap_dx(xi_[0] - xj[0], s->lx), xi_[1] - xj[1], xi_[2] - xj[2]};
      double dist2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      double rsum = ri + s->r[j];
      double *xi = s->pair_xi + 3 * (size_t)e;
      if (dist2 >= rsum * rsum) {
        if (s->pair_active[e]) {
          s->pair_active[e] = 0; /* contact over: history cleared */
          xi[0] = xi[1] = xi[2] = 0.0;
        }
        continue;
      }
      double dist = sqrt(dist2);
      double n[3] = {d[0] / dist, d[1] / dist, d[2] / dist};
      double delta = rsum - dist;
      const double *vj = s->v + 3 * j, *wj = s->w + 3 * j;
      /* contact-point velocity of i relative to j: v_i - v_j - (R_i w_i + R_j w_j) x n */
      double rw[3] = {ri * wi[0] + s->r[j] * wj[0], ri * wi[1] + s->r[j] * wj[1],
                      ri * wi[2] + s->r[j] * wj[2]};
      double rwxn[3];
      cross(rw, n, rwxn);
      double vrel[3] = {vi[0] - vj[0] - rwxn[0], vi[1] - vj[1] - rwxn[1], vi[2] - vj[2] - rwxn[2]};
      double r_eff = ri * s->r[j] / rsum;
      double m_eff = s->m[i] * s->m[j] / (s->m[i] + s->m[j]);
      double f_n[3], f_t[3], ct[3];
      e_el += vfb_dem_contact_inline(&s->law, s->law.y_star, s->law.g_star, delta, r_eff, m_eff, n,
                                     vrel, xi, s->dt, f_n, f_t);
      cross(n, f_t, ct);
      double *pf = s->pair_f + 10 * (size_t)e;
      for (int k = 0; k < 3; k++) {
        pf[k] = f_n[k];
        pf[3 + k] = f_t[k];
        pf[6 + k] = ct[k];
      }
      pf[9] = sqrt((f_n[0] + f_t[0]) * (f_n[0] + f_t[0]) + (f_n[1] + f_t[1]) * (f_n[1] + f_t[1]) +
                   (f_n[2] + f_t[2]) * (f_n[2] + f_t[2]));
      s->pair_active[e] = 1;
    }
  }
#pragma omp parallel for schedule(static) if (s->n > 512) reduction(+ : wf[:12], e_el) reduction(max : maxc)
  for (int i = 0; i < s->n; i++) {
    const double *xi_ = s->x + 3 * i;
    double ri = s->r[i];
    double fi[3] = {s->m[i] * gx, 0.0, s->m[i] * gz}, ti[3] = {0, 0, 0};
    double fcn[3] = {0, 0, 0}, fcs = 0;
    double fg[3] = {fi[0], fi[1], fi[2]};
    int nc = 0;
    /* own pairs: the stored force acts on i; the torque is -R_i n x F_t */
    for (int e = start[i]; e < start[i + 1]; e++) {
      if (!s->pair_active[e]) continue;
      const double *pf = s->pair_f + 10 * (size_t)e;
      for (int k = 0; k < 3; k++) {
        fi[k] += pf[k] + pf[3 + k];
        fcn[k] += pf[k];
        ti[k] -= ri * pf[6 + k];
      }
      fcs += pf[9];
      nc++;
    }
    /* incoming pairs (lower index first): minus the force, torque -R_i n x F_t */
    for (int q = s->in_start[i]; q < s->in_start[i + 1]; q++) {
      int e = s->in_entry[q];
      if (!s->pair_active[e]) continue;
      const double *pf = s->pair_f + 10 * (size_t)e;
      for (int k = 0; k < 3; k++) {
        fi[k] -= pf[k] + pf[3 + k];
        fcn[k] -= pf[k];
        ti[k] -= ri * pf[6 + k];
      }
      fcs += pf[9];
      nc++;
    }
    /* walls: bottom z = 0, y = 0, y = Ly, lid z = Lz */
    static const double n_bottom[3] = {0, 0, 1}, n_y0[3] = {0, 1, 0}, n_y1[3] = {0, -1, 0},
                        n_top[3] = {0, 0, -1};
    e_el += wall_contact(s, i, 0, xi_[2], n_bottom, fi, ti, fcn, &fcs, &nc, wf + 0);
    e_el += wall_contact(s, i, 1, xi_[1], n_y0, fi, ti, fcn, &fcs, &nc, wf + 3);
    e_el += wall_contact(s, i, 2, s->ly - xi_[1], n_y1, fi, ti, fcn, &fcs, &nc, wf + 6);
    if (s->top_wall) e_el += wall_contact(s, i, 3, s->lz - xi_[2], n_top, fi, ti, fcn, &fcs, &nc, wf + 9);
    if (nc > maxc) maxc = nc;
    for (int k = 0; k < 3; k++) s->fc[3 * i + k] = fi[k] - fg[k];
    /* gas: drag + pressure-gradient force, computed once per gas step
     * (vfb_dem_gas_forces) and held over the DEM sub-steps */
    if (s->f_gas) {
      fi[0] += s->f_gas[3 * i];
      fi[1] += s->f_gas[3 * i + 1];
      fi[2] += s->f_gas[3 * i + 2];
    }
    for (int k = 0; k < 3; k++) {
      s->f[3 * i + k] = fi[k];
      s->t[3 * i + k] = ti[k];
      s->fc_n[3 * i + k] = fcn[k];
    }
    s->fc_sum[i] = fcs;
  }
  memcpy(s->wall_force, wf, sizeof wf);
  s->e_elastic = e_el;
  s->max_contacts = maxc;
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
#pragma omp parallel for schedule(static) if (s->n > 512) reduction(max : bad) reduction(| : stale)
  for (int i = 0; i < s->n; i++) {
    double im = 1.0 / s->m[i], ii = 1.0 / s->inertia[i];
    for (int k = 0; k < 3; k++) {
      s->v[3 * i + k] += h * s->f[3 * i + k] * im;
      s->w[3 * i + k] += h * s->t[3 * i + k] * ii;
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
              bad, s->time);
  s->time += dt;
  s->steps++;
  s->need_build = false;
  VFB_TRY(forces(s, stale));
#pragma omp parallel for schedule(static) if (s->n > 512)
  for (int i = 0; i < s->n; i++) {
    double im = h / s->m[i], ii = h / s->inertia[i];
    for (int k = 0; k < 3; k++) {
      s->v[3 * i + k] += s->f[3 * i + k] * im;
      s->w[3 * i + k] += s->t[3 * i + k] * ii;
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
  for (int i = 0; i < s->n; i++)
    e += s->m[i] * s->g * cos(s->tilt) * s->x[3 * i + 2];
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
  for (size_t c = 0; c < ncell; c++)
    head[c] = -1;
  int first = s->n, placed = 0;
  long tries = 0, max_tries = 200L * n + 1000;
  while (placed < n && tries < max_tries && s->n < s->cap) {
    tries++;
    double di = d * (1.0 + d_spread * (2.0 * gsl_rng_uniform(rng) - 1.0));
    double ri = 0.5 * di;
    double p[3] = {s->lx * gsl_rng_uniform(rng), ri + (s->ly - di) * gsl_rng_uniform(rng),
                   z0 + ri + (z1 - z0 - di) * gsl_rng_uniform(rng)};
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
  int nx = (int)floor(s->lx / a), ny = (int)floor(s->ly / a);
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
        double v0[3] = {0, 0, 0};
        if (s->top_wall && p[2] + 0.5 * a > s->lz) { k = INT_MAX - 1; j = ny; break; }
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
  /* pair overlaps: a half list with no skin on a copy without lists */
  vfb_dem tmp = *s;
  tmp.skin = 0;
  tmp.x_list = malloc(3 * (size_t)s->cap * sizeof(double) + 1);
  tmp.cell_start = NULL;
  tmp.cell_part = NULL;
  tmp.ncell_cap = 0;
  tmp.nbr = NULL;
  tmp.in_entry = NULL;
  tmp.nbr_cap = 0;
  tmp.nbr_start = tmp.nbr_old = NULL;
  tmp.in_start = NULL;
  tmp.pair_xi = tmp.pair_f = NULL;
  tmp.pair_active = NULL;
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
  free(tmp.cell_start);
  free(tmp.cell_part);
  free(tmp.nbr);
  free(tmp.in_entry);
  free(tmp.in_start);
  free(tmp.nbr_start);
  free(tmp.nbr_old);
  free(tmp.pair_xi);
  free(tmp.pair_f);
  free(tmp.pair_active);
  return bad;
}
