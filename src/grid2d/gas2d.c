/**
 * # The gas phase given the solids (gas2d.h)
 */
#include "grid2d/gas2d.h"

#include "core/status.h"

#include <stdlib.h>
#include <string.h>

#define AT(f, i, j) (f)[vfb_grid2d_at(&G->g, (i), (j))]

vfb_gas2d *vfb_gas2d_create(const vfb_grid2d *g, double rho_g) {
  vfb_gas2d *G = calloc(1, sizeof *G);
  if (!G) return NULL;
  G->g = *g;
  G->rho_g = rho_g;
  G->ug = vfb_grid2d_alloc(g, VFB_FIELD_XFACE);
  G->wg = vfb_grid2d_alloc(g, VFB_FIELD_ZFACE);
  G->p = vfb_grid2d_alloc(g, VFB_FIELD_CELL);
  G->mg = vfb_mg_create(g->nx, g->nz);
  G->f = calloc((size_t)g->nx * g->nz, sizeof(double));
  G->x = calloc((size_t)g->nx * g->nz, sizeof(double));
  if (!G->ug || !G->wg || !G->p || !G->mg || !G->f || !G->x) {
    vfb_gas2d_free(G);
    return NULL;
  }
  return G;
}

void vfb_gas2d_free(vfb_gas2d *G) {
  if (!G) return;
  free(G->ug);
  free(G->wg);
  free(G->p);
  vfb_mg_free(G->mg);
  free(G->f);
  free(G->x);
  free(G);
}

int vfb_gas2d_step(vfb_gas2d *G, const double *eps_g_new, const double *eps_g_old,
                   const double *beta_x, const double *beta_z, const double *us, const double *ws,
                   double U, double g, double dt, double rtol) {
  int nx = G->g.nx, nz = G->g.nz;
  double h = G->g.h, rho = G->rho_g;
  size_t nc = vfb_grid2d_size(&G->g, VFB_FIELD_CELL);
  double *eg = malloc(sizeof(double) * nc);
  if (!eg) VFB_ERROR(VFB_ENOMEM, "gas2d: out of memory");
  memcpy(eg, eps_g_new, sizeof(double) * nc);
  vfb_grid2d_fill_halo(&G->g, VFB_FIELD_CELL, eg, VFB_HALO_EVEN, VFB_HALO_EVEN);
  double *tx = vfb_mg_tx(G->mg), *tz = vfb_mg_tz(G->mg), *dg = vfb_mg_diag(G->mg);
  /* u_g = uhat - K grad p at each face; flux eps_f u_g */
  double *uh = calloc(vfb_grid2d_size(&G->g, VFB_FIELD_XFACE), sizeof(double));
  double *wh = calloc(vfb_grid2d_size(&G->g, VFB_FIELD_ZFACE), sizeof(double));
  double *kx = calloc(vfb_grid2d_size(&G->g, VFB_FIELD_XFACE), sizeof(double));
  double *kz = calloc(vfb_grid2d_size(&G->g, VFB_FIELD_ZFACE), sizeof(double));
  if (!uh || !wh || !kx || !kz) {
    free(eg), free(uh), free(wh), free(kx), free(kz);
    VFB_ERROR(VFB_ENOMEM, "gas2d: out of memory");
  }
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++) {
      double e = 0.5 * (AT(eg, i - 1, j) + AT(eg, i, j)), a = e * rho / dt, b = AT(beta_x, i, j);
      AT(uh, i, j) = (a * AT(G->ug, i, j) + b * AT(us, i, j)) / (a + b);
      AT(kx, i, j) = e / (a + b);
      tx[j * nx + i] = e * AT(kx, i, j);
    }
  for (int j = 1; j <= nz; j++)
    for (int i = 0; i < nx; i++) {
      double e = j == nz ? AT(eg, i, nz - 1) : 0.5 * (AT(eg, i, j - 1) + AT(eg, i, j));
      double a = e * rho / dt, b = AT(beta_z, i, j);
      AT(wh, i, j) = (a * AT(G->wg, i, j) + b * AT(ws, i, j) - e * rho * g) / (a + b);
      AT(kz, i, j) = e / (a + b);
      tz[j * nx + i] = (j == nz ? 2.0 : 1.0) * e * AT(kz, i, j);
    }
  for (int i = 0; i < nx; i++) tz[i] = 0;
  for (int j = 0; j < nz; j++)
    for (int i = 0; i < nx; i++) {
      double ee = 0.5 * (AT(eg, i, j) + AT(eg, i + 1, j)),
             ew = 0.5 * (AT(eg, i - 1, j) + AT(eg, i, j));
      double en = j == nz - 1 ? AT(eg, i, j) : 0.5 * (AT(eg, i, j) + AT(eg, i, j + 1));
      double es = 0.5 * (AT(eg, i, j - 1) + AT(eg, i, j));
      double out = ee * AT(uh, i + 1 == nx ? 0 : i + 1, j) - ew * AT(uh, i, j) +
                   en * AT(wh, i, j + 1) - (j == 0 ? U : es * AT(wh, i, j));
      double src =
          -(eps_g_new[vfb_grid2d_at(&G->g, i, j)] - eps_g_old[vfb_grid2d_at(&G->g, i, j)]) / dt;
      dg[j * nx + i] = 0;
      G->f[j * nx + i] = -h * out + h * h * src;
      G->x[j * nx + i] = AT(G->p, i, j);
    }
  int st = vfb_mg_setup(G->mg);
  vfb_mg_report rep = {0};
  if (!st) st = vfb_mg_solve(G->mg, G->f, G->x, rtol, 0.0, 500, &rep);
  G->last_iterations = rep.iterations;
  if (!st) {
    vfb_grid2d_unpack(&G->g, VFB_FIELD_CELL, G->x, G->p);
    vfb_grid2d_fill_halo(&G->g, VFB_FIELD_CELL, G->p, VFB_HALO_EVEN, VFB_HALO_ODD);
    for (int j = 0; j < nz; j++)
      for (int i = 0; i < nx; i++)
        AT(G->ug, i, j) = AT(uh, i, j) - AT(kx, i, j) * (AT(G->p, i, j) - AT(G->p, i - 1, j)) / h;
    for (int i = 0; i < nx; i++) {
      AT(G->wg, i, 0) = U / AT(eg, i, 0);
      for (int j = 1; j <= nz; j++) {
        double dp = j == nz ? (0.0 - AT(G->p, i, nz - 1)) / (0.5 * h)
                            : (AT(G->p, i, j) - AT(G->p, i, j - 1)) / h;
        AT(G->wg, i, j) = AT(wh, i, j) - AT(kz, i, j) * dp;
      }
    }
  }
  free(eg), free(uh), free(wh), free(kx), free(kz);
  return st;
}
