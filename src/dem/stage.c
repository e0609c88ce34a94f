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

static int write_checkpoint(const vfb_scene *sc, vfb_run *run, const vfb_dem *s,
                            const vfb_dem_cfd *cfd, const vfb_dem_gas *gas, bool coupled,
                            bool column, bool any_gas, const stage_state *X,
                            const vfb_dem_umf *umf) {
  char path[4200];
  vfb_run_path(run, "checkpoint.bin", path, sizeof path);
  char *body = NULL;
  size_t body_n = 0;
  FILE *f = open_memstream(&body, &body_n);
  if (!f) VFB_ERROR(VFB_ENOMEM, "%s: out of memory writing the checkpoint", path);
  int n = s->n, st = VFB_SUCCESS;
  bool ok = fwrite(CK_MAGIC, 1, 8, f) == 8 && fwrite(&n, sizeof n, 1, f) == 1;
  if (ok) st = vfb_dem_state_write(s, f);
  if (ok && !st && coupled) st = vfb_dem_cfd_state_write(cfd, f);
  if (ok && !st && any_gas && !coupled) {
    size_t nc = (size_t)gas->nx * gas->nz;
    ok = fwrite(gas->eps_s, sizeof(double), nc, f) == nc &&
         fwrite(&gas->dp_dz, sizeof(double), 1, f) == 1;
    if (column)
      ok = ok && fwrite(gas->u_gz, sizeof(double), nc, f) == nc &&
           fwrite(gas->dpdz, sizeof(double), nc, f) == nc;
  }
  if (ok && !st) ok = fwrite(X, sizeof *X, 1, f) == 1;
  if (ok && !st && umf) {
    size_t L = (size_t)umf->levels;
    ok = fwrite(umf->dp, sizeof(double), L, f) == L &&
         fwrite(umf->eps, sizeof(double), L, f) == L && fwrite(umf->h, sizeof(double), L, f) == L &&
         fwrite(umf->n_dp, sizeof(int), L, f) == L && fwrite(umf->n_bed, sizeof(int), L, f) == L;
  }
  if (fclose(f)) ok = false;
  char *id = ok && !st ? vfb_scene_identity(sc) : NULL;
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
static double inflow(const vfb_flow *flow, const vfb_dem_umf *umf, double t) {
  return umf ? vfb_dem_umf_u(umf, t) : vfb_flow_u(flow, t);
}

static int write_fields(const vfb_dem *s, vfb_series *series, double dx) {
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
  int st = vfb_series_write(series, &f, "vfb dem eps_s (cell-volume method)");
  free(f.data[0]);
  return st;
}

static int write_particles(const vfb_dem *s, vfb_run *run, int *count, FILE *index,
                           const vfb_out_format *fmt, FILE *pvd) {
  char name[64], path[4200];
  const char *ext = fmt->xml ? "vtp" : "vtk";
  snprintf(name, sizeof name, "particles/%05d.%s", *count, ext);
  vfb_run_path(run, name, path, sizeof path);
  VFB_TRY(fmt->xml ? vfb_dem_write_vtp(s, path, fmt) : vfb_dem_write_vtk(s, path));
  if (fprintf(index, "%05d.%s %.9g\n", *count, ext, s->time) < 0 || fflush(index) != 0)
    VFB_ERROR(VFB_EIO, "cannot write particles/index.txt");
  if (pvd) {
    snprintf(name, sizeof name, "%05d.%s", *count, ext);
    VFB_TRY(vfb_pvd_add(pvd, name, s->time));
  }
  (*count)++;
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
static int scene_capacity(const vfb_scene *sc, long *cap) {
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

static int dem_run(const vfb_scene *sc, vfb_run *run, const vfb_run_options *opt) {
  int threads = (int)vfb_scene_int(sc, "dem.threads");
  if (threads > 0) omp_set_num_threads(threads);
  vfb_dem_law law;
  vfb_dem_law_from_scene(sc, &law);
  vfb_vibration vib;
  vfb_vibration_from_scene(sc, &vib);
  bool gravity = vfb_scene_bool(sc, "dem.gravity");
  double d = vfb_scene_num(sc, "material.d_p");
  long cap;
  VFB_TRY(scene_capacity(sc, &cap));
  /* --restart DIR: the state of DIR/checkpoint.bin replaces the setup (its
     envelope and fields were checked before the run folder was written,
     dem_restart_check; the body is read from the file from its offset) */
  FILE *ck = NULL;
  if (opt && opt->restart) {
    char ckp[4200];
    snprintf(ckp, sizeof ckp, "%s/checkpoint.bin", opt->restart);
    size_t off = 0;
    int est = ck_open(sc, ckp, cap, &off, NULL);
    ck = est ? NULL : fopen(ckp, "rb");
    char magic[8];
    int n_ck = 0;
    if (!ck || fseek(ck, (long)off, SEEK_SET) || fread(magic, 1, 8, ck) != 8 ||
        memcmp(magic, CK_MAGIC, 8) || fread(&n_ck, sizeof n_ck, 1, ck) != 1) {
      if (ck) fclose(ck);
      char why[4400];
      snprintf(why, sizeof why, "%s", est ? vfb_last_error() : "dem: the checkpoint is unreadable");
      vfb_run_fail(run, why);
      VFB_ERROR(VFB_EINVAL, "%s", why);
    }
    cap = n_ck;
  }
  vfb_dem s;
  int st = vfb_dem_init(&s, (int)cap, vfb_scene_num(sc, "domain.width"),
                        vfb_scene_num(sc, "domain.depth"), vfb_scene_num(sc, "domain.height"),
                        vfb_scene_bool(sc, "dem.top_wall"), &law, vfb_scene_num(sc, "dem.dt"),
                        vfb_scene_num(sc, "dem.skin") * d);
  if (st) {
    if (ck) fclose(ck);
    vfb_run_fail(run, vfb_last_error());
    return st;
  }
  s.tilt = vfb_scene_num(sc, "dem.tilt_deg") * M_PI / 180;
  s.plane = vfb_scene_bool(sc, "dem.plane");
  s.g = gravity ? vfb_gravity(&vib, 0) : 0.0;
  if ((st = ck ? vfb_dem_state_read(&s, ck) : setup_particles(sc, &s, run))) {
    if (ck) fclose(ck);
    vfb_run_fail(run, vfb_last_error());
    vfb_dem_free(&s);
    return st;
  }

  /* gas: only when the scene asks for it */
  vfb_dem_gas gas;
  memset(&gas, 0, sizeof gas);
  double dt_cfd = vfb_scene_num(sc, "dem.dt_cfd");
  bool column_gas = vfb_scene_is(sc, "dem.gas", "column");
  bool coupled_gas = vfb_scene_is(sc, "dem.gas", "coupled");
  vfb_dem_cfd cfd;
  memset(&cfd, 0, sizeof cfd);
  bool any_gas = !vfb_scene_is(sc, "dem.gas", "none");
  vfb_flow flow;
  memset(&flow, 0, sizeof flow);
  if ((column_gas || coupled_gas) && (st = vfb_column1d_flow_from_scene(sc, &flow))) {
    vfb_run_fail(run, vfb_last_error());
    vfb_dem_free(&s);
    return st;
  }
  /* dem.protocol = umf: U in steps from fluidized down (umf.c) */
  vfb_dem_umf umf_steps, *umf = NULL;
  memset(&umf_steps, 0, sizeof umf_steps);
  if (vfb_scene_is(sc, "dem.protocol", "umf")) {
    if ((st = vfb_dem_umf_init(&umf_steps, (int)vfb_scene_int(sc, "dem.umf_levels"),
                               vfb_scene_num(sc, "dem.umf_u_start_over_umf") * flow.u_mf,
                               vfb_scene_num(sc, "dem.umf_u_end_over_umf") * flow.u_mf,
                               vfb_scene_num(sc, "run.t_end")))) {
      vfb_run_fail(run, vfb_last_error());
      vfb_dem_free(&s);
      return st;
    }
    umf = &umf_steps;
    vfb_run_log(run,
                "U_mf protocol: %d steps of %.4g s from U = %.4g to %.4g m/s (U_mf,ref = %.4g "
                "m/s, %s)",
                umf->levels, umf->t_level, umf->u_start, umf->u_end, flow.u_mf, flow.u_mf_how);
  }
  if (!vfb_scene_is(sc, "dem.gas", "none")) {
    vfb_drag_model dm;
    vfb_drag_params dp;
    vfb_drag_from_scene(sc, &dm, &dp);
    gas.rho_g = dp.rho_g;
    gas.mu_g = dp.mu_g;
    gas.drag_model = (int)dm;
    gas.u_g[2] = vfb_scene_num(sc, "dem.gas_u_z");
    double gx = vfb_scene_num(sc, "grid.dx");
    gas.nx = (int)fmax(1, floor(s.lx / gx + 0.5));
    gas.nz = (int)fmax(1, ceil(s.lz / gx));
    gas.dx = s.lx / gas.nx;
    gas.dz = gx;
    gas.dp_dz = -gas.rho_g * s.g;
    gas.eps_s = calloc((size_t)gas.nx * gas.nz, sizeof(double));
    if (column_gas) {
      gas.u_gz = calloc((size_t)gas.nx * gas.nz, sizeof(double));
      gas.dpdz = calloc((size_t)gas.nx * gas.nz, sizeof(double));
    }
    if (!gas.eps_s || (column_gas && (!gas.u_gz || !gas.dpdz))) {
      free(gas.eps_s);
      free(gas.u_gz);
      free(gas.dpdz);
      if (umf) vfb_dem_umf_free(umf);
      vfb_dem_free(&s);
      VFB_ERROR(VFB_ENOMEM, "dem: out of memory for the gas grid");
    }
    vfb_dem_eps_s_cells(&s, gas.nx, gas.nz, gas.dx, gas.dz, gas.eps_s);
    if (coupled_gas) {
      if ((st = vfb_dem_cfd_init(&cfd, &s, gx, gas.rho_g, gas.mu_g, gas.drag_model)) ||
          (st = ck ? vfb_dem_cfd_state_read(&cfd, ck)
                   : vfb_dem_cfd_step(&cfd, &s, inflow(&flow, umf, 0), s.g, dt_cfd))) {
        if (ck) fclose(ck);
        vfb_run_fail(run, vfb_last_error());
        vfb_dem_cfd_free(&cfd);
        free(gas.eps_s);
        free(gas.u_gz); /* NULL here (dem.gas is coupled, not column); freed as elsewhere */
        free(gas.dpdz);
        if (umf) vfb_dem_umf_free(umf);
        vfb_dem_free(&s);
        return st;
      }
      vfb_run_log(run,
                  "coupled gas (gas2d): %d x %d cells of %g m, U = %.4g m/s (U_mf = %.4g m/s, %s)",
                  cfd.g.nx, cfd.g.nz, cfd.g.h, inflow(&flow, umf, 0), flow.u_mf, flow.u_mf_how);
    }
    if (column_gas && !ck) {
      vfb_dem_gas_column_update(&s, &gas, inflow(&flow, umf, 0), s.g);
      vfb_run_log(run, "column gas: U = %.4g m/s (U_mf = %.4g m/s, %s)", inflow(&flow, umf, 0),
                  flow.u_mf, flow.u_mf_how);
    }
    if (ck && !coupled_gas) {
      size_t nc = (size_t)gas.nx * gas.nz;
      bool ok = fread(gas.eps_s, sizeof(double), nc, ck) == nc &&
                fread(&gas.dp_dz, sizeof(double), 1, ck) == 1;
      if (column_gas)
        ok = ok && fread(gas.u_gz, sizeof(double), nc, ck) == nc &&
             fread(gas.dpdz, sizeof(double), nc, ck) == nc;
      if (!ok) {
        fclose(ck);
        free(gas.eps_s);
        free(gas.u_gz);
        free(gas.dpdz);
        if (umf) vfb_dem_umf_free(umf);
        vfb_dem_free(&s);
        vfb_run_fail(run, "dem: the checkpoint's gas part is truncated");
        VFB_ERROR(VFB_EIO, "dem: the checkpoint's gas part is truncated");
      }
    }
    if (!coupled_gas && !ck && (st = vfb_dem_gas_forces(&s, &gas))) {
      vfb_run_fail(run, vfb_last_error());
      free(gas.eps_s);
      free(gas.u_gz);
      free(gas.dpdz);
      if (umf) vfb_dem_umf_free(umf);
      vfb_dem_free(&s);
      return st;
    }
  }

  double t_r = vfb_dem_rayleigh_time(0.5 * d * (1 - vfb_scene_num(sc, "dem.d_spread")), law.rho_p,
                                     law.young, law.poisson);
  vfb_run_log(
      run,
      "dem: %d particles, box %g x %g x %g m, dt = %g s = %.3g t_R, %d threads, %d force "
      "chunks",
      s.n, s.lx, s.ly, s.lz, s.dt, s.dt / t_r, omp_get_max_threads(),
      s.n / VFB_DEM_CHUNK_SIZE > 1 ? s.n / VFB_DEM_CHUNK_SIZE - (s.n / VFB_DEM_CHUNK_SIZE) % 2 : 1);

  /* outputs */
  char path[4200];
  vfb_progress prog;
  memset(&prog, 0, sizeof prog);
  vfb_series fields;
  memset(&fields, 0, sizeof fields);
  FILE *pindex = NULL, *ppvd = NULL;
  vfb_out_format fmt;
  vfb_out_format_from_scene(sc, &fmt);
  FILE *series_dat = NULL;
  stage_state X;
  memset(&X, 0, sizeof X);
  X.t_on = X.t_off = -1;
  X.n0[0] = 1;
  X.vn_after = NAN;
  X.avg_from = -1;
  if (ck) {
    st = read_stage_state(ck, &X, umf);
    fclose(ck);
    ck = NULL;
    if (st) goto fail;
    vfb_run_log(run, "dem: restarted from %s/checkpoint.bin at t = %.9g s (step %ld)", opt->restart,
                s.time, s.steps);
  }
  series_dat =
      opt && opt->restart
          ? vfb_table_truncate(vfb_run_path(run, "series.dat", path, sizeof path), s.time, 0, NULL)
          : vfb_table_open(vfb_run_path(run, "series.dat", path, sizeof path),
                           "vfb dem time series (SI units); F_* = force of the particles "
                           "on the wall, z component; W = weight m g(t); W0 = m 9.81",
                           "t g E_kin h_bed F_bottom_z F_walls_y_z W dp_gas W0_per_area");
  if (!(opt && opt->restart) && (st = vfb_dem_forces(&s))) goto fail;
  bool want_fields = vfb_scene_bool(sc, "output.fields");
  bool want_particles = vfb_scene_bool(sc, "dem.particle_snapshots");
  /* snapshots kept on a restart: those before the checkpoint, and the one at
   * it if it lies on the output.interval grid (not the end-of-run extra) */
  long out_every0 = (long)fmax(1, floor(vfb_scene_num(sc, "output.interval") / s.dt + 0.5));
  double t_keep = s.steps % out_every0 == 0 ? s.time : s.time - 0.5 * s.dt;
  if (want_fields) {
    vfb_run_path(run, "fields", path, sizeof path);
    if (opt && opt->restart) {
      char idx[4300];
      snprintf(idx, sizeof idx, "%s/index.txt", path);
      FILE *fi = vfb_table_truncate(idx, t_keep, 1, NULL);
      if (fi) fclose(fi);
    }
    if ((st = vfb_series_open_format(&fields, path, opt && opt->restart, &fmt))) goto fail;
  }
  if (want_particles) {
    vfb_run_path(run, "particles", path, sizeof path);
    vfb_mkdir_p(path);
    vfb_run_path(run, "particles/index.txt", path, sizeof path);
    if (opt && opt->restart) {
      pindex = vfb_table_truncate(path, t_keep, 1, &X.pcount);
    } else {
      pindex = fopen(path, "w");
      if (pindex) fprintf(pindex, "# file time\n");
    }
    if (pindex && fmt.xml) {
      char pvd[4200];
      fflush(pindex);
      vfb_run_path(run, "particles/particles.pvd", pvd, sizeof pvd);
      if (!(ppvd = vfb_pvd_open(pvd, path, ".vtp"))) {
        st = VFB_EIO;
        goto fail;
      }
    }
  }

  double t_end = vfb_scene_num(sc, "run.t_end");
  double out_dt = vfb_scene_num(sc, "output.interval");
  double stats_dt = vfb_scene_num(sc, "dem.stats_interval");
  double avg_window = vfb_scene_num(sc, "dem.average_window");
  long n_steps = (long)ceil(t_end / s.dt - 1e-9);
  long out_every = (long)fmax(1, floor(out_dt / s.dt + 0.5));
  long stats_every = (long)fmax(1, floor(stats_dt / s.dt + 0.5));
  long cfd_every = (long)fmax(1, floor(dt_cfd / s.dt + 0.5));
  long avg_from = (long)fmax(0, n_steps - floor(avg_window / s.dt + 0.5));
  long ck_every = (long)fmax(1, floor(vfb_scene_num(sc, "run.checkpoint_interval") / s.dt + 0.5));
  /* the window's sums carry over a restart only if it is the same window */
  if (X.avg_from != avg_from) {
    if (X.avg_from >= 0 && s.steps >= avg_from)
      vfb_run_log(run, "dem: the averaging window differs from the checkpoint's; its means start "
                       "again at the restart");
    memset(&X.avg, 0, sizeof X.avg);
    X.avg_from = avg_from;
  }
  bool pair = vfb_scene_is(sc, "dem.setup", "pair");

  vfb_progress_start(&prog, s.time, t_end,
                     !(opt && opt->quiet) && vfb_scene_bool(sc, "run.progress"));
  double wall0 = vfb_wall_time();
  long steps0 = s.steps; /* a restarted run times its own steps */
  double weight = 0;
  for (int i = 0; i < s.n; i++) weight += s.m[i];
  for (long k = opt && opt->restart ? s.steps + 1 : 0; k <= n_steps; k++) {
    if (k > 0) {
      s.g = gravity ? vfb_gravity(&vib, s.time + s.dt) : 0.0;
      if (any_gas && k % cfd_every == 0) {
        if (coupled_gas) {
          if ((st = vfb_dem_cfd_step(&cfd, &s, inflow(&flow, umf, s.time), s.g, dt_cfd))) goto fail;
          if (umf) vfb_dem_umf_add_dp(umf, s.time, cfd.dp_plate);
          for (int d = 0; d < 3; d += 2) {
            double e = fabs(cfd.drag_on_particles[d] + cfd.pressure_on_particles[d] -
                            cfd.drag_on_gas[d] - cfd.pressure_on_gas[d]) /
                       (weight * VFB_G0_EARTH);
            X.exch_max = fmax(X.exch_max, e);
          }
        } else {
          if (column_gas) {
            vfb_dem_gas_column_update(&s, &gas, inflow(&flow, umf, s.time), s.g);
            if (umf) vfb_dem_umf_add_dp(umf, s.time, gas_dp(&gas));
          } else {
            vfb_dem_eps_s_cells(&s, gas.nx, gas.nz, gas.dx, gas.dz, gas.eps_s);
            gas.dp_dz = -gas.rho_g * s.g;
          }
          if ((st = vfb_dem_gas_forces(&s, &gas))) goto fail;
        }
      }
      /* the sums of contact-force magnitudes only where they are read
       * (statistics rows, snapshots), the elastic energy never: both cost */
      s.track_fc_sum = k % stats_every == 0 || k % out_every == 0 || k == n_steps;
      s.track_energy = false;
      if ((st = vfb_dem_step(&s))) goto fail;
    }
    if (pair) {
      double dx = s.x[3] - s.x[0], dy = s.x[4] - s.x[1], dz = s.x[5] - s.x[2];
      double dist = sqrt(dx * dx + dy * dy + dz * dz);
      bool touching = dist < s.r[0] + s.r[1];
      if (touching && X.t_on < 0) {
        X.t_on = s.time;
        X.n0[0] = -dx / dist;
        X.n0[1] = -dy / dist;
        X.n0[2] = -dz / dist;
        X.vn_before = vfb_scene_num(sc, "dem.impact_speed") * X.n0[0]; /* approach: < 0 */
      }
      if (!touching && X.t_on >= 0 && X.t_off < 0) {
        X.t_off = s.time;
        X.vn_after =
            (s.v[0] - s.v[3]) * X.n0[0] + (s.v[1] - s.v[4]) * X.n0[1] + (s.v[2] - s.v[5]) * X.n0[2];
      }
    }
    if (k >= avg_from && k > 0) {
      for (int w = 0; w < 4; w++)
        for (int c = 0; c < 3; c++) X.avg.wall[w][c] += s.wall_force[w][c] * s.dt;
      X.avg.time += s.dt;
    }
    if (k % stats_every == 0 && series_dat) {
      double h, eb;
      bed_stats(&s, &h, &eb);
      if (umf) vfb_dem_umf_add_bed(umf, s.time, h, eb);
      if (k >= avg_from) {
        double fm = 0, fx = 0;
        for (int i = 0; i < s.n; i++) {
          double fow = s.fc_sum[i] / (s.m[i] * VFB_G0_EARTH);
          fm += fow / s.n;
          fx = fmax(fx, fow);
        }
        X.avg.h_bed += h;
        X.avg.eps_s += eb;
        X.avg.fow_mean += fm;
        X.avg.fow_max += fx;
        X.avg.samples++;
      }
      fprintf(series_dat, "%.9g %.6g %.6g %.6g %.6g %.6g %.6g %.6g %.6g\n", s.time, s.g,
              vfb_dem_kinetic_energy(&s), h, s.wall_force[0][2],
              s.wall_force[1][2] + s.wall_force[2][2], weight * s.g,
              column_gas ? gas_dp(&gas) : (coupled_gas ? cfd.dp_plate : 0.0),
              weight * VFB_G0_EARTH / (s.lx * s.ly));
    }
    if (k % out_every == 0 || k == n_steps) {
      if (want_fields && (st = write_fields(&s, &fields, vfb_scene_num(sc, "grid.dx")))) goto fail;
      if (pindex && (st = write_particles(&s, run, &X.pcount, pindex, &fmt, ppvd))) goto fail;
      char extra[96];
      snprintf(extra, sizeof extra, "%d particles, KE %.3g J", s.n, vfb_dem_kinetic_energy(&s));
      vfb_progress_update(&prog, s.time, extra);
    }
    if (k > 0 && k < n_steps && k % ck_every == 0 &&
        (st = write_checkpoint(sc, run, &s, &cfd, &gas, coupled_gas, column_gas, any_gas, &X, umf)))
      goto fail;
    if (vfb_interrupted() && k < n_steps) { /* SIGINT/SIGTERM: keep the state, say how to go on */
      if ((st = write_checkpoint(sc, run, &s, &cfd, &gas, coupled_gas, column_gas, any_gas, &X,
                                 umf)))
        goto fail;
      char why[4400];
      snprintf(why, sizeof why,
               "interrupted by a signal at t = %.9g s (checkpoint written); resume with vfb run "
               "SCENE --restart %s",
               s.time, vfb_run_dir(run));
      vfb_run_interrupted(run, why);
      st = VFB_EINTR;
      goto fail;
    }
  }
  vfb_progress_end(&prog);
  double wall = vfb_wall_time() - wall0;

  vfb_run_summary_num(run, "particles", s.n);
  vfb_run_summary_num(run, "steps", (double)s.steps);
  vfb_run_summary_num(run, "step_wall_s", wall);
  vfb_run_summary_num(run, "particle_steps_per_s", s.n * (double)(s.steps - steps0) / wall);
  vfb_run_summary_num(run, "threads", omp_get_max_threads());
  vfb_run_summary_num(run, "list_builds", (double)s.list_builds);
  vfb_run_summary_num(run, "dt_over_rayleigh", s.dt / t_r);
  vfb_run_summary_num(run, "kinetic_energy_J", vfb_dem_kinetic_energy(&s));
  if (pair) {
    double v = vfb_scene_num(sc, "dem.impact_speed");
    vfb_run_summary_num(run, "impact_speed", v);
    if (X.t_off > 0) {
      double e = -X.vn_after / X.vn_before;
      double m = s.m[0];
      double t_h = vfb_dem_hertz_time(0.5 * m, 0.5 * s.r[0], law.y_star, -X.vn_before);
      vfb_run_summary_num(run, "restitution_measured", e);
      vfb_run_summary_num(run, "contact_time_s", X.t_off - X.t_on);
      vfb_run_summary_num(run, "contact_time_hertz_s", t_h);
      vfb_run_log(run, "collision at %g m/s: e = %.5f (scene %g), contact %.4g s (Hertz %.4g s)", v,
                  e, law.restitution, X.t_off - X.t_on, t_h);
    } else {
      vfb_run_log(run, "the particles did not separate before t_end");
      vfb_run_summary_str(run, "restitution_measured", "nan");
    }
  } else if (X.avg.samples > 0) {
    /* window means: bed height (expansion), contact force over weight */
    vfb_run_summary_num(run, "bed_height_mean_m", X.avg.h_bed / X.avg.samples);
    vfb_run_summary_num(run, "eps_s_bulk_mean", X.avg.eps_s / X.avg.samples);
    vfb_run_summary_num(run, "force_over_weight_mean", X.avg.fow_mean / X.avg.samples);
    vfb_run_summary_num(run, "force_over_weight_max_mean", X.avg.fow_max / X.avg.samples);
  }
  if (!pair && X.avg.time > 0 && gravity && vib.amplitude == 0) {
    double w = weight * vfb_gravity(&vib, s.time);
    double bottom = -X.avg.wall[0][2] / X.avg.time,
           walls = 0.0 - (X.avg.wall[1][2] + X.avg.wall[2][2]) / X.avg.time;
    double h, eb;
    bed_stats(&s, &h, &eb);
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
  if (coupled_gas) {
    vfb_run_summary_num(run, "gas_steps", cfd.steps);
    vfb_run_summary_num(run, "exchange_imbalance_max", X.exch_max);
    vfb_run_summary_num(run, "dp_plate_last_Pa", cfd.dp_plate);
  }
  /* the last state, so that a run can be extended with --restart */
  if ((st = write_checkpoint(sc, run, &s, &cfd, &gas, coupled_gas, column_gas, any_gas, &X, umf)))
    goto fail;
  if (umf) {
    vfb_umf_params up;
    vfb_umf_from_scene(sc, &up);
    double w_area = weight * VFB_G0_EARTH / (s.lx * s.ly);
    double h_grid = coupled_gas ? cfd.g.nz * cfd.g.h : gas.nz * gas.dz;
    st = vfb_dem_umf_finish(umf, &up, w_area, gas.rho_g * VFB_G0_EARTH * h_grid, flow.u_mf,
                            vfb_run_dir(run));
    if (st) goto fail;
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
    vfb_dem_umf_free(umf);
    umf = NULL;
  }
  vfb_run_path(run, "particles.csv", path, sizeof path);
  st = vfb_dem_write_csv(&s, path);
  if (series_dat) fclose(series_dat);
  if (want_fields) vfb_series_close(&fields);
  if (pindex) fclose(pindex);
  if (ppvd) vfb_pvd_close(ppvd);
  free(gas.eps_s);
  free(gas.u_gz);
  free(gas.dpdz);
  vfb_dem_cfd_free(&cfd);
  vfb_dem_free(&s);
  if (st) vfb_run_fail(run, vfb_last_error());
  return st;

fail:
  vfb_progress_end(&prog);
  if (umf) vfb_dem_umf_free(umf);
  if (series_dat) fclose(series_dat);
  if (fields.index) vfb_series_close(&fields);
  if (pindex) fclose(pindex);
  if (ppvd) vfb_pvd_close(ppvd);
  if (st != VFB_EINTR) vfb_run_fail(run, vfb_last_error());
  vfb_run_path(run, "particles.csv", path, sizeof path);
  vfb_dem_write_csv(&s, path); /* keep the last state */
  free(gas.eps_s);
  free(gas.u_gz);
  free(gas.dpdz);
  vfb_dem_cfd_free(&cfd);
  vfb_dem_free(&s);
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
  vfb_dem_law law;
  vfb_dem_law_from_scene(sc, &law);
  double d = vfb_scene_num(sc, "material.d_p");
  vfb_dem s;
  int st =
      vfb_dem_init(&s, n_ck, vfb_scene_num(sc, "domain.width"), vfb_scene_num(sc, "domain.depth"),
                   vfb_scene_num(sc, "domain.height"), vfb_scene_bool(sc, "dem.top_wall"), &law,
                   vfb_scene_num(sc, "dem.dt"), vfb_scene_num(sc, "dem.skin") * d);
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
  double t_end = vfb_scene_num(sc, "run.t_end");
  if (t > t_end * (1 + 1e-12))
    return vfb_scene_fail(sc, "run.t_end",
                          "the checkpoint %s is at t = %.9g s, after run.t_end = %g s; allowed: "
                          "run.t_end >= %.9g",
                          path, t, t_end, t);
  return VFB_SUCCESS;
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
  VFB_TRY(scene_capacity(sc, &cap));
  size_t off;
  vfb_checkpoint ck;
  VFB_TRY(ck_open(sc, ckp, cap, &off, &ck));
  int st = ck_check_body(sc, ckp, &ck, cap);
  vfb_checkpoint_free(&ck);
  return st;
}

const vfb_stage vfb_stage_dem = {"dem", dem_run, dem_check, dem_restart_check, NULL};
