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

#define EMPTY_SLOT (-9)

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
  s->nbr_n = xcalloc(cap, sizeof(int));
  for (int b = 0; b < 2; b++) {
    s->hist_id[b] = xcalloc((size_t)cap * VFB_DEM_MAXC, sizeof(int));
    s->hist_xi[b] = xcalloc(3 * (size_t)cap * VFB_DEM_MAXC, sizeof(double));
  }
  s->nbr_cap = 32;
  s->nbr = xcalloc((size_t)cap * s->nbr_cap, sizeof(int));
  if (!s->x || !s->v || !s->w || !s->f || !s->t || !s->fc || !s->fc_n || !s->x_list || !s->r ||
      !s->m || !s->inertia || !s->fc_sum || !s->nbr_n || !s->hist_id[0] || !s->hist_id[1] ||
      !s->hist_xi[0] || !s->hist_xi[1] || !s->nbr) {
    vfb_dem_free(s);
    VFB_ERROR(VFB_ENOMEM, "dem: cannot allocate %d particles", cap);
  }
  for (size_t k = 0; k < (size_t)cap * VFB_DEM_MAXC; k++)
    s->hist_id[0][k] = s->hist_id[1][k] = EMPTY_SLOT;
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
  free(s->nbr_n);
  for (int b = 0; b < 2; b++) {
    free(s->hist_id[b]);
    free(s->hist_xi[b]);
  }
  free(s->nbr);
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

  int overflow;
  do {
    overflow = 0;
    int cap = s->nbr_cap;
#pragma omp parallel for schedule(static) if (s->n > 512) reduction(max : overflow)
    for (int i = 0; i < s->n; i++) {
      int c = cell_of[i];
      int cx = c % ncx, cy = (c / ncx) % ncy, cz = c / (ncx * ncy);
      int cnt = 0;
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
              if (j == i) continue;
              const double *xj = s->x + 3 * j;
              double ddx = wrap_dx(xi[0] - xj[0], s->lx), ddy = xi[1] - xj[1], ddz = xi[2] - xj[2];
              double rc = s->r[i] + s->r[j] + s->skin;
              if (ddx * ddx + ddy * ddy + ddz * ddz < rc * rc) {
                if (cnt < cap) s->nbr[(size_t)i * cap + cnt] = j;
                cnt++;
              }
            }
          }
        }
      }
      s->nbr_n[i] = cnt;
      if (cnt > cap && cnt > overflow) overflow = cnt;
    }
    if (overflow) {
      int newcap = 2 * overflow;
      int *nb = realloc(s->nbr, (size_t)s->cap * newcap * sizeof(int));
      if (!nb) {
        free(cell_of);
        VFB_ERROR(VFB_ENOMEM, "dem: cannot grow the neighbour list");
      }
      s->nbr = nb;
      s->nbr_cap = newcap;
    }
  } while (overflow);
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

/* Look up the shear history of partner `id` in the old slots of particle i. */
static inline void old_history(const vfb_dem *s, int i, int id, double xi[3]) {
  const int *ids = s->hist_id[s->hist_cur] + (size_t)i * VFB_DEM_MAXC;
  const double *xs = s->hist_xi[s->hist_cur] + 3 * (size_t)i * VFB_DEM_MAXC;
  for (int k = 0; k < VFB_DEM_MAXC; k++) {
    if (ids[k] == EMPTY_SLOT) break;
    if (ids[k] == id) {
      xi[0] = xs[3 * k];
      xi[1] = xs[3 * k + 1];
      xi[2] = xs[3 * k + 2];
      return;
    }
  }
  xi[0] = xi[1] = xi[2] = 0.0;
}

/* Contact of particle i with a plane wall at distance `gap` from its centre, inward normal n. */
static inline double wall_contact(vfb_dem *s, int i, int id, double gap, const double n[3],
                                  double *fi, double *ti, double *fcn, double *fcs, int *slot,
                                  int *nid, double *nxi, double wf[3]) {
  double delta = s->r[i] - gap;
  if (delta <= 0) return 0.0;
  double ri = s->r[i];
  double wr[3], rw[3];
  const double *vi = s->v + 3 * i, *wi = s->w + 3 * i;
  double rwn[3] = {ri * wi[0], ri * wi[1], ri * wi[2]};
  cross(rwn, n, wr);
  for (int k = 0; k < 3; k++)
    rw[k] = vi[k] - wr[k];
  double xi[3];
  old_history(s, i, id, xi);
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
  if (*slot < VFB_DEM_MAXC) {
    nid[*slot] = id;
    nxi[3 * *slot] = xi[0];
    nxi[3 * *slot + 1] = xi[1];
    nxi[3 * *slot + 2] = xi[2];
  }
  (*slot)++;
  return e;
}

/* Forces for the current positions and (half-step) velocities. The closing
 * half kick cannot go into this loop: particle i reads the velocities of its
 * neighbours, which another thread would be kicking. */
static int forces(vfb_dem *s, bool rebuild) {
  if (rebuild) VFB_TRY(build_lists(s));
  int nxt = 1 - s->hist_cur;
  double gx = s->g * sin(s->tilt), gz = -s->g * cos(s->tilt);
  double wf[12] = {0};
  double e_el = 0;
  int maxc = 0;
  int cap = s->nbr_cap;
#pragma omp parallel for schedule(static) if (s->n > 512) reduction(+ : wf[:12], e_el) reduction(max : maxc)
  for (int i = 0; i < s->n; i++) {
    const double *xi_ = s->x + 3 * i, *vi = s->v + 3 * i, *wi = s->w + 3 * i;
    double fi[3] = {s->m[i] * gx, 0.0, s->m[i] * gz}, ti[3] = {0, 0, 0};
    double fcn[3] = {0, 0, 0}, fcs = 0;
    double fg[3] = {fi[0], fi[1], fi[2]};
    int *nid = s->hist_id[nxt] + (size_t)i * VFB_DEM_MAXC;
    double *nxi = s->hist_xi[nxt] + 3 * (size_t)i * VFB_DEM_MAXC;
    int slot = 0;
    double ri = s->r[i];
    for (int q = 0; q < s->nbr_n[i]; q++) {
      int j = s->nbr[(size_t)i * cap + q];
      const double *xj = s->x + 3 * j;
      double d[3] = {wrap_dx(xi_[0] - xj[0], s->lx), xi_[1] - xj[1], xi_[2] - xj[2]};
      double dist2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      double rsum = ri + s->r[j];
      if (dist2 >= rsum * rsum) continue;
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
      double xi[3];
      old_history(s, i, j, xi);
      double r_eff = ri * s->r[j] / rsum;
      double m_eff = s->m[i] * s->m[j] / (s->m[i] + s->m[j]);
      double f_n[3], f_t[3];
      e_el += 0.5 * vfb_dem_contact_inline(&s->law, s->law.y_star, s->law.g_star, delta, r_eff,
                                           m_eff, n, vrel, xi, s->dt, f_n, f_t);
      double rn[3] = {-ri * n[0], -ri * n[1], -ri * n[2]}, tq[3];
      cross(rn, f_t, tq);
      for (int k = 0; k < 3; k++) {
        fi[k] += f_n[k] + f_t[k];
        fcn[k] += f_n[k];
        ti[k] += tq[k];
      }
      fcs += sqrt((f_n[0] + f_t[0]) * (f_n[0] + f_t[0]) + (f_n[1] + f_t[1]) * (f_n[1] + f_t[1]) +
                  (f_n[2] + f_t[2]) * (f_n[2] + f_t[2]));
      if (slot < VFB_DEM_MAXC) {
        nid[slot] = j;
        nxi[3 * slot] = xi[0];
        nxi[3 * slot + 1] = xi[1];
        nxi[3 * slot + 2] = xi[2];
      }
      slot++;
    }
    /* walls: bottom z = 0, y = 0, y = Ly, lid z = Lz */
    static const double n_bottom[3] = {0, 0, 1}, n_y0[3] = {0, 1, 0}, n_y1[3] = {0, -1, 0},
                        n_top[3] = {0, 0, -1};
    e_el += wall_contact(s, i, VFB_DEM_WALL_BOTTOM, xi_[2], n_bottom, fi, ti, fcn, &fcs, &slot, nid,
                         nxi, wf + 0);
    e_el += wall_contact(s, i, VFB_DEM_WALL_Y0, xi_[1], n_y0, fi, ti, fcn, &fcs, &slot, nid, nxi,
                         wf + 3);
    e_el += wall_contact(s, i, VFB_DEM_WALL_Y1, s->ly - xi_[1], n_y1, fi, ti, fcn, &fcs, &slot, nid,
                         nxi, wf + 6);
    if (s->top_wall)
      e_el += wall_contact(s, i, VFB_DEM_WALL_TOP, s->lz - xi_[2], n_top, fi, ti, fcn, &fcs, &slot,
                           nid, nxi, wf + 9);
    if (slot < VFB_DEM_MAXC) nid[slot] = EMPTY_SLOT;
    if (slot > maxc) maxc = slot;
    for (int k = 0; k < 3; k++)
      s->fc[3 * i + k] = fi[k] - fg[k];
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
  s->hist_cur = nxt;
  memcpy(s->wall_force, wf, sizeof wf);
  s->e_elastic = e_el;
  s->max_contacts = maxc;
  if (maxc > VFB_DEM_MAXC)
    VFB_ERROR(VFB_ESOLVER,
              "dem: a particle has %d contacts at t = %g s, more than the %d slots; hint: "
              "overlaps are too large (dt or stiffness) or the size spread is too wide",
              maxc, s->time, VFB_DEM_MAXC);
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
  /* pair overlaps via a simple cell sort on a copy of the lists */
  vfb_dem tmp = *s;
  tmp.skin = 0;
  tmp.nbr = malloc((size_t)s->cap * 32 * sizeof(int) + 1);
  tmp.nbr_n = malloc((size_t)s->cap * sizeof(int) + 1);
  tmp.x_list = malloc(3 * (size_t)s->cap * sizeof(double) + 1);
  tmp.cell_start = NULL;
  tmp.cell_part = NULL;
  tmp.ncell_cap = 0;
  tmp.nbr_cap = 32;
  int bad = -1;
  if (tmp.nbr && tmp.nbr_n && tmp.x_list && build_lists(&tmp) == VFB_SUCCESS) {
    for (int i = 0; i < s->n && bad < 0; i++)
      for (int q = 0; q < tmp.nbr_n[i]; q++) {
        int j = tmp.nbr[(size_t)i * tmp.nbr_cap + q];
        double ddx = wrap_dx(s->x[3 * i] - s->x[3 * j], s->lx),
               ddy = s->x[3 * i + 1] - s->x[3 * j + 1], ddz = s->x[3 * i + 2] - s->x[3 * j + 2];
        double dist = sqrt(ddx * ddx + ddy * ddy + ddz * ddz);
        double delta = s->r[i] + s->r[j] - dist;
        double dmin = 2 * fmin(s->r[i], s->r[j]);
        if (delta > tol * dmin) {
          snprintf(why, nwhy,
                   "particles %d and %d overlap by %.3g %% of the smaller diameter; allowed: at "
                   "most %g %%",
                   i < j ? i : j, i < j ? j : i, 100 * delta / dmin, 100 * tol);
          bad = i > j ? i : j;
          break;
        }
      }
  }
  free(tmp.nbr);
  free(tmp.nbr_n);
  free(tmp.x_list);
  free(tmp.cell_start);
  free(tmp.cell_part);
  return bad;
}
