/**
 * # The dem stage: `vfb run` for [run] stage = dem
 *
 * Sets the particles up (pour, file or a colliding pair), steps them to
 * run.t_end under g(t) (oscillating gravity for vibration) and writes into
 * the run folder:
 *
 *     series.dat          t, kinetic energy, bed height, forces on the walls
 *     particles/NNNNN.vtp particle snapshots (polydata; .vtk with output.format =
 *                         vtk-legacy) + particles/index.txt + particles/particles.pvd
 *     fields/NNNNN.vti    eps_s on the grid.dx grid (cell-volume method), the
 *                         same format as tfm2d, so `vfb analyze` reads it
 *     particles.csv       the final state (reads back with dem.setup = file)
 *     summary.txt         particles, steps, wall_s, particle_steps_per_s, and
 *                         per setup: the collision numbers, or the weight balance
 *
 * A scene without gas (dem.gas = none) never touches the gas code.
 */
#include "core/run.h"
#include "core/stage.h"

#include "closures/closures.h"
#include "closures/flow.h"
#include "column1d/column1d.h"
#include "core/checkpoint.h"
#include "core/constants.h"
#include "core/output.h"
#include "core/status.h"
#include "core/vtk_xml.h"
#include "dem/cfd.h"
#include "dem/dem.h"
#include "dem/dem_scene.h"
#include "dem/umf.h"

#include <math.h>
#include <stdarg.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

typedef struct {
  double t0, t1;            /* averaging window */
  double wall[4][3];        /* time integral of the wall forces */
  double eps_s, h_bed;      /* sums of bulk eps_s and bed height over the samples */
  double fow_mean, fow_max; /* sums of the mean and the largest contact force / weight */
  int samples;
  double time; /* integrated time */
} averages;

/* Checkpoint file: the envelope of core/checkpoint.h (kind "dem", version
 * CK_VERSION, the scene identity, size, checksum) around the body: CK_MAGIC,
 * the particle count, the engine state (vfb_dem_state_write), the gas
 * state, then this stage's running sums. */
static const char CK_MAGIC[8] = {'V', 'F', 'B', 'D', 'E', 'M', '0', '1'};
#define CK_VERSION 2

/* What the stage keeps across a restart besides the engine and the gas. */
typedef struct {
  averages avg;
  long avg_from; /* first step of the averaging window the sums belong to */
  double exch_max;
  int pcount;
  double t_on, t_off, n0[3], vn_before, vn_after; /* setup = pair */
} stage_state;

/* One `vfb run` of the stage: the scene, the engine, its gas, the outputs
 * and the sums, from the setup to the summary. */
typedef struct {
  const vfb_scene *sc;
  vfb_run *run;
  const vfb_run_options *opt;
  bool restart; /* --restart: the state comes from the checkpoint */
  FILE *ck;     /* the checkpoint while it is read, else NULL */
  vfb_dem_law law;
  vfb_vibration vib;
  bool gravity, pair;
  double d_p, t_rayleigh;
  vfb_dem s;
  /* gas */
  bool any_gas, column_gas, coupled_gas;
  double dt_cfd;
  vfb_dem_gas gas;
  vfb_dem_cfd cfd;
  vfb_flow flow;
  vfb_dem_umf umf_steps, *umf; /* umf: &umf_steps with dem.protocol = umf */
  /* the step grid: steps between outputs, statistics, gas steps, checkpoints */
  long n_steps, out_every, stats_every, cfd_every, avg_from, ck_every;
  /* outputs */
  vfb_progress prog;
  vfb_out_format fmt;
  bool want_fields;
  vfb_series fields;
  FILE *series_dat, *pindex, *ppvd;
  /* sums, and what the summary reads */
  stage_state X;
  double mass; /* of all the particles [kg] */
  double wall_s;
  long steps0; /* the step the loop started from (a restarted run times its own steps) */
} dem_run_ctx;

/* The run's state into checkpoint.bin (the envelope of core/checkpoint.h). */
static int write_checkpoint(const dem_run_ctx *c) {
  const vfb_dem *s = &c->s;
  const vfb_dem_gas *gas = &c->gas;
  const vfb_dem_umf *umf = c->umf;
  vfb_run *run = c->run;
  char path[4200];
  vfb_run_path(run, "checkpoint.bin", path, sizeof path);
  char *body = NULL;
  size_t body_n = 0;
  FILE *f = open_memstream(&body, &body_n);
  if (!f) VFB_ERROR(VFB_ENOMEM, "%s: out of memory writing the checkpoint", path);
  int n = s->n, st = VFB_SUCCESS;
  bool ok = fwrite(CK_MAGIC, 1, 8, f) == 8 && fwrite(&n, sizeof n, 1, f) == 1;
  if (ok) st = vfb_dem_state_write(s, f);
  if (ok && !st && c->coupled_gas) st = vfb_dem_cfd_state_write(&c->cfd, f);
  if (ok && !st && c->any_gas && !c->coupled_gas) {
    size_t nc = (size_t)gas->nx * gas->nz;
    ok = fwrite(gas->eps_s, sizeof(double), nc, f) == nc &&
         fwrite(&gas->dp_dz, sizeof(double), 1, f) == 1;
    if (c->column_gas)
      ok = ok && fwrite(gas->u_gz, sizeof(double), nc, f) == nc &&
           fwrite(gas->dpdz, sizeof(double), nc, f) == nc;
  }
  if (ok && !st) ok = fwrite(&c->X, sizeof c->X, 1, f) == 1;
  if (ok && !st && umf) {
    size_t L = (size_t)umf->levels;
    ok = fwrite(umf->dp, sizeof(double), L, f) == L &&
         fwrite(umf->eps, sizeof(double), L, f) == L && fwrite(umf->h, sizeof(double), L, f) == L &&
         fwrite(umf->n_dp, sizeof(int), L, f) == L && fwrite(umf->n_bed, sizeof(int), L, f) == L;
  }
  if (fclose(f)) ok = false;
  char *id = ok && !st ? vfb_scene_identity(c->sc) : NULL;
  if (!st && (!ok || !id)) {
    free(body);
    free(id);
    VFB_ERROR(VFB_ENOMEM, "%s: out of memory writing the checkpoint", path);
  }
  if (!st) st = vfb_checkpoint_write(path, "dem", CK_VERSION, id, body, body_n, NULL);
  free(body);
  free(id);
  return st;
}

static int read_stage_state(FILE *ck, stage_state *X, vfb_dem_umf *umf) {
  bool ok = fread(X, sizeof *X, 1, ck) == 1;
  if (ok && umf) {
    size_t L = (size_t)umf->levels;
    ok = fread(umf->dp, sizeof(double), L, ck) == L &&
         fread(umf->eps, sizeof(double), L, ck) == L && fread(umf->h, sizeof(double), L, ck) == L &&
         fread(umf->n_dp, sizeof(int), L, ck) == L && fread(umf->n_bed, sizeof(int), L, ck) == L;
  }
  if (!ok) VFB_ERROR(VFB_EIO, "dem: the checkpoint's run sums are truncated");
  return VFB_SUCCESS;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Bed height: the height below which 99 % of the particle volume lies; bulk
 * solids fraction between 1.5 d above the floor and 1.5 d below that height. */
static void bed_stats(const vfb_dem *s, double *h_bed, double *eps_bulk) {
  int n = s->n;
  if (n == 0) {
    *h_bed = 0;
    *eps_bulk = 0;
    return;
  }
  double *z = malloc((size_t)n * sizeof(double));
  double dmean = 0;
  for (int i = 0; i < n; i++) {
    z[i] = s->x[3 * i + 2];
    dmean += 2 * s->r[i] / n;
  }
  qsort(z, (size_t)n, sizeof(double), cmp_double);
  double h = z[(int)floor(0.99 * (n - 1))] + 0.5 * dmean;
  free(z);
  double lo = 1.5 * dmean, hi = h - 1.5 * dmean, vol = 0;
  for (int i = 0; i < n; i++) {
    double zi = s->x[3 * i + 2];
    if (zi >= lo && zi < hi)
      vol += s->plane ? M_PI * s->r[i] * s->r[i] : 4.0 / 3.0 * M_PI * s->r[i] * s->r[i] * s->r[i];
  }
  *h_bed = h;
  /* plane mode: the area fraction of the layer */
  *eps_bulk = hi > lo ? vol / (s->lx * (s->plane ? 1.0 : s->ly) * (hi - lo)) : NAN;
}

/* Gas pressure drop from the floor to the top of the grid, averaged over x [Pa]. */
static double gas_dp(const vfb_dem_gas *gas) {
  double dp = 0;
  for (int c = 0; c < gas->nx * gas->nz; c++) dp -= gas->dpdz[c] * gas->dz;
  return dp / gas->nx;
}

/* The inflow now: the scene's U(t), or the steps of dem.protocol = umf. */
static double inflow(const dem_run_ctx *c, double t) {
  return c->umf ? vfb_dem_umf_u(c->umf, t) : vfb_flow_u(&c->flow, t);
}

int vfb_dem_write_eps_s(const vfb_dem *s, vfb_series *series, double dx, const char *title) {
  int nx = (int)floor(s->lx / dx + 0.5), nz = (int)ceil(s->lz / dx);
  if (nx < 1) nx = 1;
  if (nz < 1) nz = 1;
  vfb_field2d f;
  memset(&f, 0, sizeof f);
  f.nx = nx;
  f.nz = nz;
  f.dx = s->lx / nx;
  f.dz = dx;
  f.time = s->time;
  f.nfields = 1;
  snprintf(f.names[0], sizeof f.names[0], "eps_s");
  f.data[0] = malloc((size_t)nx * nz * sizeof(double));
  if (!f.data[0]) VFB_ERROR(VFB_ENOMEM, "dem: out of memory for the eps_s field");
  vfb_dem_eps_s_cells(s, nx, nz, f.dx, f.dz, f.data[0]);
  int st = vfb_series_write(series, &f, title);
  free(f.data[0]);
  return st;
}

int vfb_dem_write_snapshot(const vfb_dem *s, vfb_run *run, int k, FILE *index,
                           const vfb_out_format *fmt, FILE *pvd) {
  char name[64], path[4200];
  const char *ext = fmt->xml ? "vtp" : "vtk";
  snprintf(name, sizeof name, "particles/%05d.%s", k, ext);
  vfb_run_path(run, name, path, sizeof path);
  VFB_TRY(fmt->xml ? vfb_dem_write_vtp(s, path, fmt) : vfb_dem_write_vtk(s, path));
  if (fprintf(index, "%05d.%s %.9g\n", k, ext, s->time) < 0 || fflush(index) != 0)
    VFB_ERROR(VFB_EIO, "cannot write particles/index.txt");
  if (pvd) {
    snprintf(name, sizeof name, "%05d.%s", k, ext);
    VFB_TRY(vfb_pvd_add(pvd, name, s->time));
  }
  return VFB_SUCCESS;
}

/* the log line of the setup (none when run is NULL: vfb export liggghts) */
#define SETUP_LOG(run, ...)                                                                        \
  do {                                                                                             \
    if (run) vfb_run_log(run, __VA_ARGS__);                                                        \
  } while (0)

static int setup_particles(const vfb_scene *sc, vfb_dem *s, vfb_run *run) {
  double d = vfb_scene_num(sc, "material.d_p");
  if (vfb_scene_is(sc, "dem.setup", "pair")) {
    double v = vfb_scene_num(sc, "dem.impact_speed"), b = vfb_scene_num(sc, "dem.impact_offset");
    double xc = 0.5 * s->lx, yc = 0.5 * s->ly, zc = fmin(0.5 * s->lz, 0.5 * s->lx);
    double gap = 0.05 * d;
    double xa[3] = {xc - 0.5 * d - gap, yc, zc}, xb[3] = {xc + 0.5 * d + gap, yc, zc + b * d};
    double va[3] = {0.5 * v, 0, 0}, vb[3] = {-0.5 * v, 0, 0};
    vfb_dem_add(s, xa, va, d);
    vfb_dem_add(s, xb, vb, d);
    return VFB_SUCCESS;
  }
  if (vfb_scene_is(sc, "dem.setup", "file")) {
    char path[4096];
    vfb_dem_particle_path(sc, path, sizeof path);
    double *rows;
    int n;
    VFB_TRY(vfb_dem_read_csv(path, &rows, &n));
    for (int i = 0; i < n; i++) vfb_dem_add(s, rows + 7 * i, rows + 7 * i + 3, rows[7 * i + 6]);
    free(rows);
    SETUP_LOG(run, "read %d particles from %s", n, path);
    return VFB_SUCCESS;
  }
  long n = vfb_dem_particle_count(sc);
  if (vfb_scene_is(sc, "dem.setup", "lattice")) {
    int got = vfb_dem_insert_lattice(s, (int)n, d, vfb_scene_num(sc, "dem.d_spread"),
                                     (unsigned long)vfb_scene_int(sc, "run.seed"), 0.02);
    SETUP_LOG(run, "placed %d particles on a jittered cubic lattice", got);
    if (got < n)
      VFB_ERROR(VFB_EINVAL, "%s: only %d of %ld particles fit below the lid; allowed: fewer",
                vfb_scene_path(sc), got, n);
    return VFB_SUCCESS;
  }
  /* the insertion region's height from its solids fraction (area fraction
   * of the layer in plane mode) */
  double h =
      s->plane ? n * M_PI / 4 * d * d / (s->lx * vfb_scene_num(sc, "dem.insert_eps_s"))
               : n * M_PI / 6 * d * d * d / (s->lx * s->ly * vfb_scene_num(sc, "dem.insert_eps_s"));
  int got = vfb_dem_insert_random(s, (int)n, d, vfb_scene_num(sc, "dem.d_spread"), 0, h,
                                  (unsigned long)vfb_scene_int(sc, "run.seed"), 0.02 * d);
  SETUP_LOG(run, "poured %d particles into 0 < z < %.4g m (insertion eps_s %.2f)", got, h,
            vfb_scene_num(sc, "dem.insert_eps_s"));
  if (got < n)
    VFB_ERROR(VFB_EINVAL,
              "%s: only %d of %ld particles fit into the insertion region; allowed: "
              "a smaller dem.insert_eps_s",
              vfb_scene_path(sc), got, n);
  return VFB_SUCCESS;
}

/* The particles a run of the scene holds (the setup's count). */
int vfb_dem_scene_capacity(const vfb_scene *sc, long *cap) {
  *cap = vfb_dem_particle_count(sc);
  if (vfb_scene_is(sc, "dem.setup", "pair")) *cap = 2;
  if (vfb_scene_is(sc, "dem.setup", "file")) {
    char path[4096];
    double *rows;
    int n;
    vfb_dem_particle_path(sc, path, sizeof path);
    VFB_TRY(vfb_dem_read_csv(path, &rows, &n));
    free(rows);
    *cap = n;
  }
  return VFB_SUCCESS;
}

int vfb_dem_init_for_scene(const vfb_scene *sc, vfb_dem *s, int cap) {
  vfb_dem_law law;
  vfb_dem_law_from_scene(sc, &law);
  double d = vfb_scene_num(sc, "material.d_p");
  return vfb_dem_init(s, cap, vfb_scene_num(sc, "domain.width"), vfb_scene_num(sc, "domain.depth"),
                      vfb_scene_num(sc, "domain.height"), vfb_scene_bool(sc, "dem.top_wall"), &law,
                      vfb_scene_num(sc, "dem.dt"), vfb_scene_num(sc, "dem.skin") * d);
}

/* Read the checkpoint at path and check its envelope against the scene
 * (version, identity, size, checksum): the body's offset in *off, and the
 * file in *out when not NULL (free it). A checkpoint is at most 4 kB a
 * particle (the engine state with some 100 neighbours each), 64 bytes a
 * gas cell and 1 MB more. */
static int ck_open(const vfb_scene *sc, const char *path, long cap, size_t *off,
                   vfb_checkpoint *out) {
  double gx = vfb_scene_num(sc, "grid.dx");
  double cells = ceil(vfb_scene_num(sc, "domain.width") / gx + 3) *
                 ceil(vfb_scene_num(sc, "domain.height") / gx + 3);
  double max = 4096.0 * ((double)cap + 2) + 64 * 2 * cells + (1 << 20);
  char *id = vfb_scene_identity(sc);
  if (!id) VFB_ERROR(VFB_ENOMEM, "dem: out of memory");
  vfb_checkpoint ck;
  int st = vfb_checkpoint_read(path, "dem", CK_VERSION, id, max < 1e15 ? (size_t)max : (size_t)1e15,
                               &ck);
  free(id);
  if (st) return st;
  *off = ck.body_off;
  if (out)
    *out = ck;
  else
    vfb_checkpoint_free(&ck);
  return VFB_SUCCESS;
}

/* --restart DIR: open DIR/checkpoint.bin at the engine state (its envelope
 * and fields were checked before the run folder was written,
 * dem_restart_check); *cap becomes its particle count. */
static int restart_open(dem_run_ctx *c, long *cap) {
  char ckp[4200];
  snprintf(ckp, sizeof ckp, "%s/checkpoint.bin", c->opt->restart);
  size_t off = 0;
  VFB_TRY(ck_open(c->sc, ckp, *cap, &off, NULL));
  c->ck = fopen(ckp, "rb");
  char magic[8];
  int n_ck = 0;
  if (!c->ck || fseek(c->ck, (long)off, SEEK_SET) || fread(magic, 1, 8, c->ck) != 8 ||
      memcmp(magic, CK_MAGIC, 8) || fread(&n_ck, sizeof n_ck, 1, c->ck) != 1)
    VFB_ERROR(VFB_EINVAL, "dem: the checkpoint is unreadable");
  *cap = n_ck;
  return VFB_SUCCESS;
}

/* The engine of the scene's box with the setup's particles, or the
 * checkpoint's state. */
static int setup_engine(dem_run_ctx *c) {
  const vfb_scene *sc = c->sc;
  long cap;
  VFB_TRY(vfb_dem_scene_capacity(sc, &cap));
  if (c->restart && restart_open(c, &cap) != VFB_SUCCESS) return VFB_EINVAL;
  VFB_TRY(vfb_dem_init_for_scene(sc, &c->s, (int)cap));
  c->s.tilt = vfb_scene_num(sc, "dem.tilt_deg") * M_PI / 180;
  c->s.plane = vfb_scene_bool(sc, "dem.plane");
  c->s.g = c->gravity ? vfb_gravity(&c->vib, 0) : 0.0;
  return c->ck ? vfb_dem_state_read(&c->s, c->ck) : setup_particles(sc, &c->s, c->run);
}

/* The inflow U(t) of [flow] and, with dem.protocol = umf, its steps from
 * fluidized down (umf.c). */
static int setup_flow(dem_run_ctx *c) {
  const vfb_scene *sc = c->sc;
  if (c->column_gas || c->coupled_gas) VFB_TRY(vfb_column1d_flow_from_scene(sc, &c->flow));
  if (!vfb_scene_is(sc, "dem.protocol", "umf")) return VFB_SUCCESS;
  VFB_TRY(vfb_dem_umf_init(&c->umf_steps, (int)vfb_scene_int(sc, "dem.umf_levels"),
                           vfb_scene_num(sc, "dem.umf_u_start_over_umf") * c->flow.u_mf,
                           vfb_scene_num(sc, "dem.umf_u_end_over_umf") * c->flow.u_mf,
                           vfb_scene_num(sc, "run.t_end")));
  c->umf = &c->umf_steps;
  vfb_run_log(c->run,
              "U_mf protocol: %d steps of %.4g s from U = %.4g to %.4g m/s (U_mf,ref = %.4g "
              "m/s, %s)",
              c->umf->levels, c->umf->t_level, c->umf->u_start, c->umf->u_end, c->flow.u_mf,
              c->flow.u_mf_how);
  return VFB_SUCCESS;
}

/* The gas of dem.gas (none: nothing): the cell grid, the coupled gas2d
 * solver or the column gas, their state from the checkpoint or their first
 * step, and the first gas forces. */
static int setup_gas(dem_run_ctx *c) {
  const vfb_scene *sc = c->sc;
  vfb_dem *s = &c->s;
  vfb_dem_gas *gas = &c->gas;
  if (!c->any_gas) return VFB_SUCCESS;
  vfb_drag_model dm;
  vfb_drag_params dp;
  vfb_drag_from_scene(sc, &dm, &dp);
  gas->rho_g = dp.rho_g;
  gas->mu_g = dp.mu_g;
  gas->drag_model = (int)dm;
  gas->u_g[2] = vfb_scene_num(sc, "dem.gas_u_z");
  double gx = vfb_scene_num(sc, "grid.dx");
  gas->nx = (int)fmax(1, floor(s->lx / gx + 0.5));
  gas->nz = (int)fmax(1, ceil(s->lz / gx));
  gas->dx = s->lx / gas->nx;
  gas->dz = gx;
  gas->dp_dz = -gas->rho_g * s->g;
  size_t nc = (size_t)gas->nx * gas->nz;
  gas->eps_s = calloc(nc, sizeof(double));
  if (c->column_gas) {
    gas->u_gz = calloc(nc, sizeof(double));
    gas->dpdz = calloc(nc, sizeof(double));
  }
  if (!gas->eps_s || (c->column_gas && (!gas->u_gz || !gas->dpdz)))
    VFB_ERROR(VFB_ENOMEM, "dem: out of memory for the gas grid");
  vfb_dem_eps_s_cells(s, gas->nx, gas->nz, gas->dx, gas->dz, gas->eps_s);
  if (c->coupled_gas) {
    VFB_TRY(vfb_dem_cfd_init(&c->cfd, s, gx, gas->rho_g, gas->mu_g, gas->drag_model));
    VFB_TRY(c->ck ? vfb_dem_cfd_state_read(&c->cfd, c->ck)
                  : vfb_dem_cfd_step(&c->cfd, s, inflow(c, 0), s->g, c->dt_cfd));
    vfb_run_log(c->run,
                "coupled gas (gas2d): %d x %d cells of %g m, U = %.4g m/s (U_mf = %.4g m/s, %s)",
                c->cfd.g.nx, c->cfd.g.nz, c->cfd.g.h, inflow(c, 0), c->flow.u_mf, c->flow.u_mf_how);
  }
  if (c->column_gas && !c->ck) {
    vfb_dem_gas_column_update(s, gas, inflow(c, 0), s->g);
    vfb_run_log(c->run, "column gas: U = %.4g m/s (U_mf = %.4g m/s, %s)", inflow(c, 0),
                c->flow.u_mf, c->flow.u_mf_how);
  }
  if (c->ck && !c->coupled_gas) {
    bool ok = fread(gas->eps_s, sizeof(double), nc, c->ck) == nc &&
              fread(&gas->dp_dz, sizeof(double), 1, c->ck) == 1;
    if (c->column_gas)
      ok = ok && fread(gas->u_gz, sizeof(double), nc, c->ck) == nc &&
           fread(gas->dpdz, sizeof(double), nc, c->ck) == nc;
    if (!ok) VFB_ERROR(VFB_EIO, "dem: the checkpoint's gas part is truncated");
  }
  if (!c->coupled_gas && !c->ck) VFB_TRY(vfb_dem_gas_forces(s, gas));
  return VFB_SUCCESS;
}

/* Steps to run.t_end, and every how many steps the run writes, samples,
 * steps the gas and checkpoints; the averaging window's first step. */
static void setup_step_grid(dem_run_ctx *c) {
  const vfb_scene *sc = c->sc;
  double dt = c->s.dt;
  double t_end = vfb_scene_num(sc, "run.t_end");
  double out_dt = vfb_scene_num(sc, "output.interval");
  double stats_dt = vfb_scene_num(sc, "dem.stats_interval");
  double avg_window = vfb_scene_num(sc, "dem.average_window");
  c->n_steps = (long)ceil(t_end / dt - 1e-9);
  c->out_every = (long)fmax(1, floor(out_dt / dt + 0.5));
  c->stats_every = (long)fmax(1, floor(stats_dt / dt + 0.5));
  c->cfd_every = (long)fmax(1, floor(c->dt_cfd / dt + 0.5));
  c->avg_from = (long)fmax(0, c->n_steps - floor(avg_window / dt + 0.5));
  c->ck_every = (long)fmax(1, floor(vfb_scene_num(sc, "run.checkpoint_interval") / dt + 0.5));
  /* the window's sums carry over a restart only if it is the same window */
  if (c->X.avg_from != c->avg_from) {
    if (c->X.avg_from >= 0 && c->s.steps >= c->avg_from)
      vfb_run_log(c->run, "dem: the averaging window differs from the checkpoint's; its means "
                          "start again at the restart");
    memset(&c->X.avg, 0, sizeof c->X.avg);
    c->X.avg_from = c->avg_from;
  }
}

/* Everything before the first step: the engine with its particles (or the
 * checkpoint's state), the inflow, the gas, the stage's sums and the step
 * grid. The checkpoint is read to its end and closed. */
static int setup_run(dem_run_ctx *c) {
  const vfb_scene *sc = c->sc;
  int threads = (int)vfb_scene_int(sc, "dem.threads");
  if (threads > 0) omp_set_num_threads(threads);
  vfb_dem_law_from_scene(sc, &c->law);
  vfb_vibration_from_scene(sc, &c->vib);
  c->gravity = vfb_scene_bool(sc, "dem.gravity");
  c->pair = vfb_scene_is(sc, "dem.setup", "pair");
  c->d_p = vfb_scene_num(sc, "material.d_p");
  c->restart = c->opt && c->opt->restart;
  VFB_TRY(setup_engine(c));
  c->dt_cfd = vfb_scene_num(sc, "dem.dt_cfd");
  c->column_gas = vfb_scene_is(sc, "dem.gas", "column");
  c->coupled_gas = vfb_scene_is(sc, "dem.gas", "coupled");
  c->any_gas = !vfb_scene_is(sc, "dem.gas", "none");
  VFB_TRY(setup_flow(c));
  VFB_TRY(setup_gas(c));

  vfb_dem *s = &c->s;
  c->t_rayleigh = vfb_dem_rayleigh_time(0.5 * c->d_p * (1 - vfb_scene_num(sc, "dem.d_spread")),
                                        c->law.rho_p, c->law.young, c->law.poisson);
  vfb_run_log(c->run,
              "dem: %d particles, box %g x %g x %g m, dt = %g s = %.3g t_R, %d threads, %d force "
              "chunks",
              s->n, s->lx, s->ly, s->lz, s->dt, s->dt / c->t_rayleigh, omp_get_max_threads(),
              s->n / VFB_DEM_CHUNK_SIZE > 1
                  ? s->n / VFB_DEM_CHUNK_SIZE - (s->n / VFB_DEM_CHUNK_SIZE) % 2
                  : 1);
  c->X.t_on = c->X.t_off = -1;
  c->X.n0[0] = 1;
  c->X.vn_after = NAN;
  c->X.avg_from = -1;
  if (c->ck) {
    VFB_TRY(read_stage_state(c->ck, &c->X, c->umf));
    fclose(c->ck);
    c->ck = NULL;
    vfb_run_log(c->run, "dem: restarted from %s/checkpoint.bin at t = %.9g s (step %ld)",
                c->opt->restart, s->time, s->steps);
  }
  setup_step_grid(c);
  return VFB_SUCCESS;
}

/* series.dat, fields/ and particles/ (new, or cut back to the checkpoint's
 * time on a restart), and the first forces of a new run. */
static int open_outputs(dem_run_ctx *c) {
  const vfb_scene *sc = c->sc;
  vfb_run *run = c->run;
  vfb_dem *s = &c->s;
  char path[4200];
  vfb_out_format_from_scene(sc, &c->fmt);
  c->series_dat =
      c->restart
          ? vfb_table_truncate(vfb_run_path(run, "series.dat", path, sizeof path), s->time, 0, NULL)
          : vfb_table_open(vfb_run_path(run, "series.dat", path, sizeof path),
                           "vfb dem time series (SI units); F_* = force of the particles "
                           "on the wall, z component; W = weight m g(t); W0 = m 9.81",
                           "t g E_kin h_bed F_bottom_z F_walls_y_z W dp_gas W0_per_area");
  if (!c->restart) VFB_TRY(vfb_dem_forces(s));
  c->want_fields = vfb_scene_bool(sc, "output.fields");
  /* snapshots kept on a restart: those before the checkpoint, and the one at
   * it if it lies on the output.interval grid (not the end-of-run extra) */
  double t_keep = s->steps % c->out_every == 0 ? s->time : s->time - 0.5 * s->dt;
  if (c->want_fields) {
    vfb_run_path(run, "fields", path, sizeof path);
    if (c->restart) {
      char idx[4300];
      snprintf(idx, sizeof idx, "%s/index.txt", path);
      FILE *fi = vfb_table_truncate(idx, t_keep, 1, NULL);
      if (fi) fclose(fi);
    }
    VFB_TRY(vfb_series_open_format(&c->fields, path, c->restart, &c->fmt));
  }
  if (!vfb_scene_bool(sc, "dem.particle_snapshots")) return VFB_SUCCESS;
  vfb_run_path(run, "particles", path, sizeof path);
  vfb_mkdir_p(path);
  vfb_run_path(run, "particles/index.txt", path, sizeof path);
  if (c->restart) {
    c->pindex = vfb_table_truncate(path, t_keep, 1, &c->X.pcount);
  } else {
    c->pindex = fopen(path, "w");
    if (c->pindex) fprintf(c->pindex, "# file time\n");
  }
  if (c->pindex && c->fmt.xml) {
    char pvd[4200];
    fflush(c->pindex);
    vfb_run_path(run, "particles/particles.pvd", pvd, sizeof pvd);
    if (!(c->ppvd = vfb_pvd_open(pvd, path, ".vtp"))) return VFB_EIO;
  }
  return VFB_SUCCESS;
}

/* A gas step (every dem.dt_cfd): the coupled gas2d step with the exchange
 * balance, or the column or uniform gas; the gas forces held until the
 * next. */
static int gas_step(dem_run_ctx *c) {
  vfb_dem *s = &c->s;
  vfb_dem_gas *gas = &c->gas;
  if (c->coupled_gas) {
    vfb_dem_cfd *cfd = &c->cfd;
    VFB_TRY(vfb_dem_cfd_step(cfd, s, inflow(c, s->time), s->g, c->dt_cfd));
    if (c->umf) vfb_dem_umf_add_dp(c->umf, s->time, cfd->dp_plate);
    for (int d = 0; d < 3; d += 2) {
      double e = fabs(cfd->drag_on_particles[d] + cfd->pressure_on_particles[d] -
                      cfd->drag_on_gas[d] - cfd->pressure_on_gas[d]) /
                 (c->mass * VFB_G0_EARTH);
      c->X.exch_max = fmax(c->X.exch_max, e);
    }
    return VFB_SUCCESS;
  }
  if (c->column_gas) {
    vfb_dem_gas_column_update(s, gas, inflow(c, s->time), s->g);
    if (c->umf) vfb_dem_umf_add_dp(c->umf, s->time, gas_dp(gas));
  } else {
    vfb_dem_eps_s_cells(s, gas->nx, gas->nz, gas->dx, gas->dz, gas->eps_s);
    gas->dp_dz = -gas->rho_g * s->g;
  }
  return vfb_dem_gas_forces(s, gas);
}

/* Step k (> 0): g(t) at the step's end, the gas step when due, then the
 * engine's velocity-Verlet step. */
static int advance(dem_run_ctx *c, long k) {
  vfb_dem *s = &c->s;
  s->g = c->gravity ? vfb_gravity(&c->vib, s->time + s->dt) : 0.0;
  if (c->any_gas && k % c->cfd_every == 0) VFB_TRY(gas_step(c));
  /* the sums of contact-force magnitudes only where they are read
   * (statistics rows, snapshots), the elastic energy never: both cost */
  s->track_fc_sum = k % c->stats_every == 0 || k % c->out_every == 0 || k == c->n_steps;
  s->track_energy = false;
  return vfb_dem_step(s);
}

/* setup = pair: the times the beads touch and part, the normal at the
 * touch and the normal velocities before and after. */
static void watch_collision(dem_run_ctx *c) {
  const vfb_dem *s = &c->s;
  stage_state *X = &c->X;
  double dx = s->x[3] - s->x[0], dy = s->x[4] - s->x[1], dz = s->x[5] - s->x[2];
  double dist = sqrt(dx * dx + dy * dy + dz * dz);
  bool touching = dist < s->r[0] + s->r[1];
  if (touching && X->t_on < 0) {
    X->t_on = s->time;
    X->n0[0] = -dx / dist;
    X->n0[1] = -dy / dist;
    X->n0[2] = -dz / dist;
    X->vn_before = vfb_scene_num(c->sc, "dem.impact_speed") * X->n0[0]; /* approach: < 0 */
  }
  if (!touching && X->t_on >= 0 && X->t_off < 0) {
    X->t_off = s->time;
    X->vn_after = (s->v[0] - s->v[3]) * X->n0[0] + (s->v[1] - s->v[4]) * X->n0[1] +
                  (s->v[2] - s->v[5]) * X->n0[2];
  }
}

/* A row of series.dat; in the averaging window, the sample of the bed
 * height, bulk eps_s and contact force over weight for the means. */
static void write_series_row(dem_run_ctx *c, long k) {
  const vfb_dem *s = &c->s;
  averages *avg = &c->X.avg;
  double h, eb;
  bed_stats(s, &h, &eb);
  if (c->umf) vfb_dem_umf_add_bed(c->umf, s->time, h, eb);
  if (k >= c->avg_from) {
    double fm, fx;
    vfb_dem_force_over_weight(s, &fm, &fx);
    avg->h_bed += h;
    avg->eps_s += eb;
    avg->fow_mean += fm;
    avg->fow_max += fx;
    avg->samples++;
  }
  fprintf(c->series_dat, "%.9g %.6g %.6g %.6g %.6g %.6g %.6g %.6g %.6g\n", s->time, s->g,
          vfb_dem_kinetic_energy(s), h, s->wall_force[0][2],
          s->wall_force[1][2] + s->wall_force[2][2], c->mass * s->g,
          c->column_gas ? gas_dp(&c->gas) : (c->coupled_gas ? c->cfd.dp_plate : 0.0),
          c->mass * VFB_G0_EARTH / (s->lx * s->ly));
}

/* The snapshots of an output step (fields, particles) and the progress line. */
static int write_snapshots(dem_run_ctx *c) {
  const vfb_dem *s = &c->s;
  if (c->want_fields)
    VFB_TRY(vfb_dem_write_eps_s(s, &c->fields, vfb_scene_num(c->sc, "grid.dx"),
                                "vfb dem eps_s (cell-volume method)"));
  if (c->pindex) {
    VFB_TRY(vfb_dem_write_snapshot(s, c->run, c->X.pcount, c->pindex, &c->fmt, c->ppvd));
    c->X.pcount++;
  }
  char extra[96];
  snprintf(extra, sizeof extra, "%d particles, KE %.3g J", s->n, vfb_dem_kinetic_energy(s));
  vfb_progress_update(&c->prog, s->time, extra);
  return VFB_SUCCESS;
}

/* SIGINT/SIGTERM: keep the state in a checkpoint, say how to go on (VFB_EINTR). */
static int stop_on_signal(dem_run_ctx *c) {
  VFB_TRY(write_checkpoint(c));
  char why[4400];
  snprintf(why, sizeof why,
           "interrupted by a signal at t = %.9g s (checkpoint written); resume with vfb run "
           "SCENE --restart %s",
           c->s.time, vfb_run_dir(c->run));
  vfb_run_interrupted(c->run, why);
  return VFB_EINTR;
}

/* The time loop: step 0 (a new run's initial state) or the step after the
 * checkpoint's, to run.t_end; the wall time of the loop in c->wall_s. */
static int run_steps(dem_run_ctx *c) {
  vfb_dem *s = &c->s;
  vfb_progress_start(&c->prog, s->time, vfb_scene_num(c->sc, "run.t_end"),
                     !(c->opt && c->opt->quiet) && vfb_scene_bool(c->sc, "run.progress"));
  double wall0 = vfb_wall_time();
  c->steps0 = s->steps;
  c->mass = 0;
  for (int i = 0; i < s->n; i++) c->mass += s->m[i];
  for (long k = c->restart ? s->steps + 1 : 0; k <= c->n_steps; k++) {
    if (k > 0) VFB_TRY(advance(c, k));
    if (c->pair) watch_collision(c);
    if (k >= c->avg_from && k > 0) {
      for (int w = 0; w < 4; w++)
        for (int d = 0; d < 3; d++) c->X.avg.wall[w][d] += s->wall_force[w][d] * s->dt;
      c->X.avg.time += s->dt;
    }
    if (k % c->stats_every == 0 && c->series_dat) write_series_row(c, k);
    if (k % c->out_every == 0 || k == c->n_steps) VFB_TRY(write_snapshots(c));
    if (k > 0 && k < c->n_steps && k % c->ck_every == 0) VFB_TRY(write_checkpoint(c));
    if (vfb_interrupted() && k < c->n_steps) return stop_on_signal(c);
  }
  vfb_progress_end(&c->prog);
  c->wall_s = vfb_wall_time() - wall0;
  return VFB_SUCCESS;
}

/* Summary: the engine's counts and speed. */
static void summary_engine(dem_run_ctx *c) {
  const vfb_dem *s = &c->s;
  vfb_run *run = c->run;
  vfb_run_summary_num(run, "particles", s->n);
  vfb_run_summary_num(run, "steps", (double)s->steps);
  vfb_run_summary_num(run, "step_wall_s", c->wall_s);
  vfb_run_summary_num(run, "particle_steps_per_s",
                      s->n * (double)(s->steps - c->steps0) / c->wall_s);
  vfb_run_summary_num(run, "threads", omp_get_max_threads());
  vfb_run_summary_num(run, "list_builds", (double)s->list_builds);
  vfb_run_summary_num(run, "dt_over_rayleigh", s->dt / c->t_rayleigh);
  vfb_run_summary_num(run, "kinetic_energy_J", vfb_dem_kinetic_energy(s));
}

/* Summary, setup = pair: the measured restitution and contact time beside Hertz's. */
static void summary_collision(dem_run_ctx *c) {
  const vfb_dem *s = &c->s;
  const stage_state *X = &c->X;
  vfb_run *run = c->run;
  double v = vfb_scene_num(c->sc, "dem.impact_speed");
  vfb_run_summary_num(run, "impact_speed", v);
  if (X->t_off > 0) {
    double e = -X->vn_after / X->vn_before;
    double m = s->m[0];
    double t_h = vfb_dem_hertz_time(0.5 * m, 0.5 * s->r[0], c->law.y_star, -X->vn_before);
    vfb_run_summary_num(run, "restitution_measured", e);
    vfb_run_summary_num(run, "contact_time_s", X->t_off - X->t_on);
    vfb_run_summary_num(run, "contact_time_hertz_s", t_h);
    vfb_run_log(run, "collision at %g m/s: e = %.5f (scene %g), contact %.4g s (Hertz %.4g s)", v,
                e, c->law.restitution, X->t_off - X->t_on, t_h);
  } else {
    vfb_run_log(run, "the particles did not separate before t_end");
    vfb_run_summary_str(run, "restitution_measured", "nan");
  }
}

/* Summary: the averaging window's means (bed height, contact force over weight). */
static void summary_window(dem_run_ctx *c) {
  const averages *avg = &c->X.avg;
  vfb_run_summary_num(c->run, "bed_height_mean_m", avg->h_bed / avg->samples);
  vfb_run_summary_num(c->run, "eps_s_bulk_mean", avg->eps_s / avg->samples);
  vfb_run_summary_num(c->run, "force_over_weight_mean", avg->fow_mean / avg->samples);
  vfb_run_summary_num(c->run, "force_over_weight_max_mean", avg->fow_max / avg->samples);
}

/* Summary without vibration: the weight carried by the floor and the side
 * walls over the window, and the final bed. */
static void summary_support(dem_run_ctx *c) {
  const averages *avg = &c->X.avg;
  vfb_run *run = c->run;
  double w = c->mass * vfb_gravity(&c->vib, c->s.time);
  double bottom = -avg->wall[0][2] / avg->time,
         walls = 0.0 - (avg->wall[1][2] + avg->wall[2][2]) / avg->time;
  double h, eb;
  bed_stats(&c->s, &h, &eb);
  vfb_run_summary_num(run, "weight_N", w);
  vfb_run_summary_num(run, "bottom_force_N", bottom);
  vfb_run_summary_num(run, "wall_force_N", walls);
  vfb_run_summary_num(run, "support_over_weight", (bottom + walls) / w);
  vfb_run_summary_num(run, "wall_share", walls / w);
  vfb_run_summary_num(run, "bed_height_m", h);
  vfb_run_summary_num(run, "eps_s_bulk", eb);
  vfb_run_log(run,
              "support: bottom %.4g N + walls %.4g N = %.5f x weight; wall share %.3f; "
              "bed %.4g m, eps_s %.3f",
              bottom, walls, (bottom + walls) / w, walls / w, h, eb);
}

/* dem.protocol = umf: U_mf from the steps (umf.dat, umf.gp, umf.png) into
 * the summary. */
static int finish_umf(dem_run_ctx *c) {
  vfb_dem_umf *umf = c->umf;
  vfb_run *run = c->run;
  vfb_umf_params up;
  vfb_umf_from_scene(c->sc, &up);
  double w_area = c->mass * VFB_G0_EARTH / (c->s.lx * c->s.ly);
  double h_grid = c->coupled_gas ? c->cfd.g.nz * c->cfd.g.h : c->gas.nz * c->gas.dz;
  VFB_TRY(vfb_dem_umf_finish(umf, &up, w_area, c->gas.rho_g * VFB_G0_EARTH * h_grid, c->flow.u_mf,
                             vfb_run_dir(run)));
  vfb_run_summary_num(run, "u_mf", umf->u_mf);
  vfb_run_summary_num(run, "u_mf_wen_yu", umf->u_mf_wen_yu);
  vfb_run_summary_num(run, "u_mf_ergun_at_packing", umf->u_mf_ergun);
  vfb_run_summary_num(run, "eps_s_packed", umf->eps_packed);
  vfb_run_summary_num(run, "dp_plateau_over_weight", umf->plateau);
  vfb_run_summary_num(run, "umf_fixed_bed_steps", umf->fixed_steps);
  vfb_run_log(run,
              "U_mf = %.4g m/s from the knee (plateau dp/W = %.4f, %d fixed-bed steps); "
              "Wen-Yu %.4g m/s, Ergun at the measured eps_s = %.3f: %.4g m/s",
              umf->u_mf, umf->plateau, umf->fixed_steps, umf->u_mf_wen_yu, umf->eps_packed,
              umf->u_mf_ergun);
  if (!isfinite(umf->u_mf))
    vfb_run_log(run, "no knee found: no step fell below the plateau; hint: a lower "
                     "dem.umf_u_end_over_umf or longer steps (run.t_end)");
  if (vfb_gnuplot_available() && vfb_gnuplot(vfb_run_dir(run), "umf.gp"))
    vfb_run_log(run, "gnuplot failed on umf.gp (umf.dat is written)");
  return VFB_SUCCESS;
}

/* After the loop: the summary, the last checkpoint (so that a run can be
 * extended with --restart) and the U_mf protocol's result. */
static int write_summary(dem_run_ctx *c) {
  summary_engine(c);
  if (c->pair)
    summary_collision(c);
  else if (c->X.avg.samples > 0)
    summary_window(c);
  if (!c->pair && c->X.avg.time > 0 && c->gravity && c->vib.amplitude == 0) summary_support(c);
  if (c->coupled_gas) {
    vfb_run_summary_num(c->run, "gas_steps", c->cfd.steps);
    vfb_run_summary_num(c->run, "exchange_imbalance_max", c->X.exch_max);
    vfb_run_summary_num(c->run, "dp_plate_last_Pa", c->cfd.dp_plate);
  }
  VFB_TRY(write_checkpoint(c));
  return c->umf ? finish_umf(c) : VFB_SUCCESS;
}

/* The final state in particles.csv. */
static int write_final_particles(dem_run_ctx *c) {
  char path[4200];
  vfb_run_path(c->run, "particles.csv", path, sizeof path);
  return vfb_dem_write_csv(&c->s, path);
}

static void close_outputs(dem_run_ctx *c) {
  if (c->series_dat) fclose(c->series_dat);
  if (c->fields.index) vfb_series_close(&c->fields);
  if (c->pindex) fclose(c->pindex);
  if (c->ppvd) vfb_pvd_close(c->ppvd);
  c->series_dat = c->pindex = c->ppvd = NULL;
}

static void free_run(dem_run_ctx *c) {
  if (c->ck) fclose(c->ck);
  c->ck = NULL;
  if (c->umf) vfb_dem_umf_free(c->umf);
  c->umf = NULL;
  free(c->gas.eps_s);
  free(c->gas.u_gz);
  free(c->gas.dpdz);
  vfb_dem_cfd_free(&c->cfd);
  vfb_dem_free(&c->s);
}

static int dem_run(const vfb_scene *sc, vfb_run *run, const vfb_run_options *opt) {
  dem_run_ctx c;
  memset(&c, 0, sizeof c);
  c.sc = sc;
  c.run = run;
  c.opt = opt;
  int st = setup_run(&c);
  if (st) {
    vfb_run_fail(run, vfb_last_error());
    free_run(&c);
    return st;
  }
  st = open_outputs(&c);
  if (!st) st = run_steps(&c);
  if (!st) st = write_summary(&c);
  if (!st) {
    st = write_final_particles(&c);
    close_outputs(&c);
    free_run(&c);
    if (st) vfb_run_fail(run, vfb_last_error());
    return st;
  }
  vfb_progress_end(&c.prog);
  close_outputs(&c);
  if (st != VFB_EINTR) vfb_run_fail(run, vfb_last_error());
  write_final_particles(&c); /* keep the last state */
  free_run(&c);
  return st;
}

static void dem_check(const vfb_scene *sc, FILE *out) {
  long n = vfb_dem_particle_count(sc);
  fprintf(out, "  %-34s %12ld  %s\n", "DEM particles (pour)", n, "-");
  double d = vfb_scene_num(sc, "material.d_p");
  vfb_dem_law law;
  vfb_dem_law_from_scene(sc, &law);
  double m = law.rho_p * M_PI / 6 * d * d * d;
  fprintf(out, "  %-34s %12.6g  %s\n", "Hertz contact time at 0.25 m/s",
          vfb_dem_hertz_time(0.5 * m, 0.25 * d, law.y_star, 0.25), "s");
}

int vfb_dem_setup_from_scene(const vfb_scene *sc, vfb_dem *s) {
  return setup_particles(sc, s, NULL);
}

void vfb_dem_bed_stats(const vfb_dem *s, double *h_bed, double *eps_bulk) {
  bed_stats(s, h_bed, eps_bulk);
}

/* Record a refusal of a checkpoint: VFB_EINVAL. */
static int ck_bad(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int ck_bad(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vfb_error_vset(fmt, ap);
  va_end(ap);
  return VFB_EINVAL;
}

/* n doubles from f into a fresh array (*out, free it); false if short. */
static bool ck_doubles(FILE *f, size_t n, double **out) {
  *out = malloc((n ? n : 1) * sizeof(double));
  // cppcheck-suppress IOWithoutPositioning
  return *out && fread(*out, sizeof(double), n, f) == n;
}

/* Every value of a checkpoint's field (n values, `per` a particle or cell)
 * finite and in [lo, hi]. */
static int ck_field(const char *path, const char *name, const char *unit, const double *v, size_t n,
                    int per, double lo, double hi) {
  if (n && !v) VFB_ERROR(VFB_EINVAL, "%s: the checkpoint's %s was not read", path, name);
  for (size_t i = 0; i < n; i++)
    if (!isfinite(v[i]) || v[i] < lo || v[i] > hi)
      VFB_ERROR(VFB_EINVAL,
                "%s: the checkpoint's %s = %g of %s %zu is %s; allowed: a checkpoint of a "
                "healthy run",
                path, name, v[i], unit, i / (size_t)per,
                isfinite(v[i]) ? "out of range" : "not finite");
  return VFB_SUCCESS;
}

/* The interior values of a gas2d field of the checkpoint finite and in
 * [lo, hi] (the halos are filled again before they are read). */
static int ck_grid(const char *path, const char *name, const vfb_grid2d *g, vfb_field_kind k,
                   const double *f, double lo, double hi) {
  if (!f) VFB_ERROR(VFB_EINVAL, "%s: the checkpoint's %s was not read", path, name);
  for (int j = 0; j < vfb_grid2d_rows(g, k); j++)
    for (int i = 0; i < g->nx; i++) {
      double v = f[vfb_grid2d_at(g, i, j)];
      if (!isfinite(v) || v < lo || v > hi)
        VFB_ERROR(VFB_EINVAL,
                  "%s: the checkpoint's %s = %g at cell (%d, %d) is %s; allowed: a checkpoint "
                  "of a healthy run",
                  path, name, v, i, j, isfinite(v) ? "out of range" : "not finite");
    }
  return VFB_SUCCESS;
}

/* The body of a dem checkpoint: the engine state (its clock, every
 * particle's position, velocities, radius, mass), the gas state and the
 * stage's sums, checked field by field; exactly the bytes the scene's run
 * reads. */
static int ck_check_body(const vfb_scene *sc, const char *path, const vfb_checkpoint *ck,
                         long cap) {
  FILE *f = fmemopen((void *)ck->body, ck->body_n, "rb");
  if (!f) VFB_ERROR(VFB_ENOMEM, "dem: out of memory");
  char magic[8];
  int n_ck = -1;
  // cppcheck-suppress IOWithoutPositioning
  if (fread(magic, 1, 8, f) != 8 || memcmp(magic, CK_MAGIC, 8) ||
      fread(&n_ck, sizeof n_ck, 1, f) != 1 || n_ck < 0 || n_ck > cap) {
    fclose(f);
    VFB_ERROR(VFB_EINVAL,
              "%s: the checkpoint holds %d particles, the scene %ld; allowed: a checkpoint of the "
              "same scene",
              path, n_ck, cap);
  }
  vfb_dem s;
  int st = vfb_dem_init_for_scene(sc, &s, n_ck);
  if (st) {
    fclose(f);
    return st;
  }
  if ((st = vfb_dem_state_read(&s, f))) vfb_error_set("%s: %s", path, vfb_last_error());
  size_t n = (size_t)s.n, n3 = 3 * n;
  if (!st && (!isfinite(s.time) || s.time < 0 || s.time > 1e9))
    st = ck_bad("%s: the checkpoint's time %g s is not a time of a run; allowed: a finite time "
                ">= 0",
                path, s.time);
  if (!st && (s.steps < 0 || s.list_builds < 0 || !isfinite(s.g)))
    st = ck_bad("%s: the checkpoint's step count or gravity is not of a run", path);
  if (!st) st = ck_field(path, "position", "particle", s.x, n3, 3, -1e9, 1e9);
  if (!st) st = ck_field(path, "velocity", "particle", s.v, n3, 3, -INFINITY, INFINITY);
  if (!st) st = ck_field(path, "angular velocity", "particle", s.w, n3, 3, -INFINITY, INFINITY);
  if (!st) st = ck_field(path, "radius", "particle", s.r, n, 1, 1e-300, 1e9);
  if (!st) st = ck_field(path, "mass", "particle", s.m, n, 1, 1e-300, INFINITY);
  if (!st) st = ck_field(path, "moment of inertia", "particle", s.inertia, n, 1, 1e-300, INFINITY);
  if (!st) st = ck_field(path, "contact force", "particle", s.fc, n3, 3, -INFINITY, INFINITY);
  if (!st && s.f_gas)
    st = ck_field(path, "gas force", "particle", s.f_gas, n3, 3, -INFINITY, INFINITY);
  double t = s.time;
  vfb_dem_free(&s);
  /* the gas */
  bool coupled = vfb_scene_is(sc, "dem.gas", "coupled"),
       column = vfb_scene_is(sc, "dem.gas", "column");
  double *a = NULL, *b = NULL, *c = NULL, *e = NULL;
  if (!st && coupled) {
    int dims[2];
    // cppcheck-suppress IOWithoutPositioning
    bool ok = fread(dims, sizeof(int), 2, f) == 2 && dims[0] > 0 && dims[1] > 0 &&
              (double)dims[0] * dims[1] < 1e12;
    vfb_grid2d g = {ok ? dims[0] : 1, ok ? dims[1] : 1, 0, (ok ? dims[0] : 1) + 2 * VFB_HALO};
    size_t nc = vfb_grid2d_size(&g, VFB_FIELD_CELL), nxf = vfb_grid2d_size(&g, VFB_FIELD_XFACE),
           nzf = vfb_grid2d_size(&g, VFB_FIELD_ZFACE);
    ok = ok && (double)(nc + nxf + nzf) * 8 <= (double)ck->body_n && ck_doubles(f, nxf, &a) &&
         ck_doubles(f, nzf, &b) && ck_doubles(f, nc, &c) && ck_doubles(f, nc, &e);
    int steps = 0;
    double diag[13];
    // cppcheck-suppress IOWithoutPositioning
    ok = ok && fread(&steps, sizeof steps, 1, f) == 1 && fread(diag, sizeof(double), 13, f) == 13;
    if (!ok)
      st = ck_bad("%s: the checkpoint's gas part is truncated; allowed: a checkpoint of the "
                  "same scene",
                  path);
    if (!st) st = ck_grid(path, "gas velocity u_g", &g, VFB_FIELD_XFACE, a, -INFINITY, INFINITY);
    if (!st) st = ck_grid(path, "gas velocity w_g", &g, VFB_FIELD_ZFACE, b, -INFINITY, INFINITY);
    if (!st) st = ck_grid(path, "gas pressure", &g, VFB_FIELD_CELL, c, -INFINITY, INFINITY);
    if (!st) st = ck_grid(path, "gas fraction", &g, VFB_FIELD_CELL, e, -1e-9, 1 + 1e-9);
    if (!st) st = ck_field(path, "gas diagnostics", "value", diag, 13, 1, -INFINITY, INFINITY);
  } else if (!st && !vfb_scene_is(sc, "dem.gas", "none")) {
    double gx = vfb_scene_num(sc, "grid.dx");
    size_t nx = (size_t)fmax(1, floor(vfb_scene_num(sc, "domain.width") / gx + 0.5)),
           nz = (size_t)fmax(1, ceil(vfb_scene_num(sc, "domain.height") / gx)), nc = nx * nz;
    bool ok = ck_doubles(f, nc, &a) && ck_doubles(f, 1, &b);
    if (column) ok = ok && ck_doubles(f, nc, &c) && ck_doubles(f, nc, &e);
    if (!ok)
      st = ck_bad("%s: the checkpoint's gas part is truncated; allowed: a checkpoint of the "
                  "same scene",
                  path);
    if (!st) st = ck_field(path, "eps_s", "gas cell", a, nc, 1, -1e-9, 1);
    if (!st) st = ck_field(path, "gas pressure gradient", "value", b, 1, 1, -INFINITY, INFINITY);
    if (!st && column)
      st = ck_field(path, "gas velocity", "gas cell", c, nc, 1, -INFINITY, INFINITY);
    if (!st && column)
      st = ck_field(path, "gas pressure gradient", "gas cell", e, nc, 1, -INFINITY, INFINITY);
  }
  free(a);
  free(b);
  free(c);
  free(e);
  /* the stage's sums and the U_mf protocol's levels: the rest, to the byte */
  size_t rest = sizeof(stage_state);
  if (vfb_scene_is(sc, "dem.protocol", "umf"))
    rest += (size_t)vfb_scene_int(sc, "dem.umf_levels") * (3 * sizeof(double) + 2 * sizeof(int));
  long pos = ftell(f);
  fclose(f);
  if (!st && (pos < 0 || (size_t)pos + rest != ck->body_n))
    VFB_ERROR(VFB_EINVAL,
              "%s: the checkpoint's state has %zu bytes, a run of this scene %zu; allowed: a "
              "checkpoint of the same scene",
              path, ck->body_n, (size_t)(pos < 0 ? 0 : pos) + rest);
  if (st) return st;
  return vfb_checkpoint_check_t_end(sc, path, t);
}

/* --restart DIR: DIR's dem checkpoint is of this scene (version, identity,
 * size, checksum), with finite fields in range and its time not after
 * run.t_end; checked before anything is written. */
static int dem_restart_check(const vfb_scene *sc, const char *dir) {
  char ckp[4200];
  snprintf(ckp, sizeof ckp, "%s/checkpoint.bin", dir);
  struct stat sb;
  if (stat(ckp, &sb) != 0)
    VFB_ERROR(VFB_EINVAL,
              "%s: no dem checkpoint to restart from; allowed: the folder of a dem run (it "
              "writes checkpoint.bin at run.checkpoint_interval and at the end)",
              ckp);
  long cap;
  VFB_TRY(vfb_dem_scene_capacity(sc, &cap));
  size_t off;
  vfb_checkpoint ck;
  VFB_TRY(ck_open(sc, ckp, cap, &off, &ck));
  int st = ck_check_body(sc, ckp, &ck, cap);
  vfb_checkpoint_free(&ck);
  return st;
}

const vfb_stage vfb_stage_dem = {"dem", dem_run, dem_check, dem_restart_check, NULL};
