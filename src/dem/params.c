/**
 * # Scene keys of the dem stage
 *
 * Keys of this stage: the time steps dem.dt, dem.dt_cfd and
 * dem.dt_max_rayleigh (a table of their own, where scene.resolved has always
 * listed them) and the rest of [dem]; the shared ones (material, domain,
 * vibration) are in src/core/params.c. The validator refuses a time step above the safe
 * fraction of the Rayleigh time, a box too small for the particles, and (for
 * `setup = file`) a particle file with overlapping particles or particles
 * outside the box, each with FILE:LINE and exit status 2.
 */
#include "core/scene.h"

#include "closures/closures.h"
#include "core/stage.h"
#include "stages/registry.h"
#include "core/status.h"
#include "dem/dem.h"
#include "dem/dem_scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define POS    (VFB_P_MIN_OPEN | VFB_P_NOMAX)
#define NONNEG VFB_P_NOMAX

static const vfb_param_def dem_step_defs[] = {
    /* the time steps (Table S2) */
    {"dem", "dt", VFB_P_NUM, "2e-6", 0, 0, POS, NULL, "s", "DEM time step (Table S2)"},
    {"dem", "dt_cfd", VFB_P_NUM, "1e-4", 0, 0, POS, NULL, "s", "CFD (gas) time step (Table S2)"},
    {"dem", "dt_max_rayleigh", VFB_P_NUM, "0.2", 0, 1, VFB_P_MIN_OPEN, NULL, "-",
     "largest allowed dt as a fraction of the Rayleigh time"},
    {NULL, NULL, 0, NULL, 0, 0, 0, NULL, NULL, NULL},
};

static const vfb_param_def dem_defs[] = {
    {"dem", "setup", VFB_P_CHOICE, "pour", 0, 0, 0, "pour|lattice|file|pair", "-",
     "initial state: random insertion then settling (pour), a jittered cubic lattice on the "
     "floor (lattice, settles fast), a CSV particle file, or a two-particle collision (pair)"},
    {"dem", "particles", VFB_P_INT, "0", 0, 5e7, 0, NULL, "-",
     "number of particles to pour; 0 = fill bed.height at bed.eps_s_init"},
    {"dem", "particle_file", VFB_P_STR, "", 0, 0, 0, NULL, "-",
     "CSV 'x y z vx vy vz d' for setup = file (relative to the scene's folder or the current "
     "one); a run's particles.csv reads back"},
    {"dem", "d_spread", VFB_P_NUM, "0", 0, 0.5, VFB_P_MAX_OPEN, NULL, "-",
     "size distribution: diameters uniform in d_p (1 +- d_spread); 0 = monodisperse"},
    {"dem", "insert_eps_s", VFB_P_NUM, "0.25", 0, 0.35, VFB_P_MIN_OPEN, NULL, "-",
     "solids fraction of the random-insertion region (sets its height)"},
    {"dem", "skin", VFB_P_NUM, "0.15", 0, 2, 0, NULL, "-",
     "Verlet-list skin as a fraction of d_p; 0 = rebuild the linked cells every step"},
    {"dem", "top_wall", VFB_P_BOOL, "false", 0, 0, 0, NULL, "-",
     "a lid at z = domain.height (otherwise the top is open)"},
    {"dem", "gravity", VFB_P_BOOL, "true", 0, 0, 0, NULL, "-", "gravity (and vibration) on"},
    {"dem", "tilt_deg", VFB_P_NUM, "0", -89, 89, 0, NULL, "deg",
     "tilt of gravity in the x-z plane (the bottom becomes an incline)"},
    {"dem", "max_initial_overlap", VFB_P_NUM, "0.05", 0, 1, VFB_P_MAX_OPEN, NULL, "-",
     "largest overlap allowed in a particle file, as a fraction of the smaller diameter"},
    {"dem", "impact_speed", VFB_P_NUM, "0.25", 0, 0, POS, NULL, "m/s",
     "setup = pair: relative approach speed (0.25 m/s ~ the plate speed 2 pi f A of Table S2)"},
    {"dem", "impact_offset", VFB_P_NUM, "0", 0, 1, VFB_P_MAX_OPEN, NULL, "-",
     "setup = pair: offset of the centres across the approach, b / d_p (0 = head-on)"},
    {"dem", "threads", VFB_P_INT, "0", 0, 1024, 0, NULL, "-",
     "OpenMP threads; 0 = the OpenMP default (OMP_NUM_THREADS)"},
    {"dem", "gas", VFB_P_CHOICE, "none", 0, 0, 0, "none|uniform|column|coupled", "-",
     "gas: none (pure DEM, nothing computed); uniform: prescribed gas velocity dem.gas_u_z, "
     "hydrostatic pressure; column: flux U(t) of [flow] straight up each column of grid.dx "
     "cells with its 1D momentum balance (no lateral gas flow); coupled: CFD-DEM with the "
     "tfm2d gas solver (gas2d) on grid.dx cells every dem.dt_cfd, inflow U(t) of [flow]"},
    {"dem", "gas_u_z", VFB_P_NUM, "0", 0, 0, VFB_P_NOMIN | VFB_P_NOMAX, NULL, "m/s",
     "gas = uniform: interstitial gas velocity (upwards)"},
    {"dem", "stats_interval", VFB_P_NUM, "1e-3", 0, 0, POS, NULL, "s",
     "simulated time between rows of series.dat"},
    {"dem", "average_window", VFB_P_NUM, "0.02", 0, 0, POS, NULL, "s",
     "the wall forces and the solids fraction of the summary are averaged over this last "
     "part of the run"},
    {"dem", "particle_snapshots", VFB_P_BOOL, "true", 0, 0, 0, NULL, "-",
     "write particles/NNNNN.vtk (polydata) every output.interval"},
    {"dem", "plane", VFB_P_BOOL, "false", 0, 0, 0, NULL, "-",
     "classroom 2D mode: one layer of beads at y = depth/2 moving in the x-z plane (as discs "
     "do; exact: nothing pushes them out of the plane), no side-wall contacts; eps_s is the area "
     "fraction; needs gas = none"},
    {"dem", "protocol", VFB_P_CHOICE, "run", 0, 0, 0, "run|umf", "-",
     "run: drive the bed as the scene says; umf: measure U_mf as the paper did, lowering U in "
     "dem.umf_levels steps over run.t_end from fluidized and watching the plate pressure drop "
     "(umf.dat, umf.png, summary u_mf); needs gas = coupled or column"},
    {"dem", "umf_levels", VFB_P_INT, "10", 2, 1000, 0, NULL, "-",
     "protocol = umf: number of U steps (each run.t_end / umf_levels long, averaged over its "
     "second half)"},
    {"dem", "umf_u_start_over_umf", VFB_P_NUM, "4", 0, 0, POS, NULL, "-",
     "protocol = umf: first U, in units of the scene's U_mf (flow.u_mf_model; a DEM slab 2 mm "
     "deep packs loosely and fluidizes near 1.3 U_mf of Wen-Yu, so start well above)"},
    {"dem", "umf_u_end_over_umf", VFB_P_NUM, "0.4", 0, 0, POS, NULL, "-",
     "protocol = umf: last U, in units of the scene's U_mf"},
    {NULL, NULL, 0, NULL, 0, 0, 0, NULL, NULL, NULL},
};

/* Resolve a particle file: as given (current folder), else beside the scene. */
const char *vfb_dem_particle_path(const vfb_scene *sc, char *buf, size_t n) {
  const char *p = vfb_scene_str(sc, "dem.particle_file");
  FILE *f = fopen(p, "r");
  if (f || p[0] == '/') {
    if (f) fclose(f);
    snprintf(buf, n, "%s", p);
    return buf;
  }
  const char *scene = vfb_scene_path(sc);
  const char *slash = scene ? strrchr(scene, '/') : NULL;
  if (slash)
    snprintf(buf, n, "%.*s/%s", (int)(slash - scene), scene, p);
  else
    snprintf(buf, n, "%s", p);
  return buf;
}

void vfb_dem_law_from_scene(const vfb_scene *sc, vfb_dem_law *law) {
  memset(law, 0, sizeof *law);
  law->young = vfb_scene_num(sc, "material.young_modulus");
  law->poisson = vfb_scene_num(sc, "material.poisson_ratio");
  law->restitution = vfb_scene_num(sc, "material.restitution");
  law->friction = vfb_scene_num(sc, "material.friction_coeff");
  law->rho_p = vfb_scene_num(sc, "material.rho_p");
  vfb_dem_law_init(law);
}

static int check_dt(const vfb_scene *sc, double d_min, const char *what) {
  double dt = vfb_scene_num(sc, "dem.dt");
  double t_r = vfb_dem_rayleigh_time(0.5 * d_min, vfb_scene_num(sc, "material.rho_p"),
                                     vfb_scene_num(sc, "material.young_modulus"),
                                     vfb_scene_num(sc, "material.poisson_ratio"));
  double frac = vfb_scene_num(sc, "dem.dt_max_rayleigh");
  if (dt > frac * t_r)
    return vfb_scene_fail(sc, "dem.dt",
                          "dt = %g s is %.3g of the Rayleigh time t_R = %.3g s of the smallest "
                          "particle (%s d = %g m); allowed: dt <= dem.dt_max_rayleigh t_R = %.3g s",
                          dt, dt / t_r, t_r, what, d_min, frac * t_r);
  return VFB_SUCCESS;
}

static int dem_validate(const vfb_scene *sc) {
  if (!vfb_scene_is(sc, "run.stage", "dem")) return VFB_SUCCESS;
  /* outputs at step ends: none more often than every step */
  static const char *const every[] = {"output.interval", "dem.stats_interval",
                                      "run.checkpoint_interval"};
  for (int k = 0; k < 3; k++)
    if (vfb_scene_num(sc, every[k]) < vfb_scene_num(sc, "dem.dt"))
      return vfb_scene_fail(sc, every[k],
                            "%s = %g s is below the time step dem.dt = %g s; allowed: "
                            "%s >= dem.dt",
                            every[k], vfb_scene_num(sc, every[k]), vfb_scene_num(sc, "dem.dt"),
                            every[k]);
  if (vfb_scene_bool(sc, "dem.plane") && !vfb_scene_is(sc, "dem.gas", "none"))
    return vfb_scene_fail(sc, "dem.plane",
                          "the 2D (plane) mode has no gas coupling (its eps_s is an area "
                          "fraction), but dem.gas = %s; allowed: dem.gas = none",
                          vfb_scene_str(sc, "dem.gas"));
  if (vfb_scene_is(sc, "dem.protocol", "umf")) {
    if (!vfb_scene_is(sc, "dem.gas", "coupled") && !vfb_scene_is(sc, "dem.gas", "column"))
      return vfb_scene_fail(sc, "dem.protocol",
                            "protocol = umf watches the gas pressure drop, but dem.gas = %s; "
                            "allowed: dem.gas = coupled or column",
                            vfb_scene_str(sc, "dem.gas"));
    if (!(vfb_scene_num(sc, "dem.umf_u_end_over_umf") <
          vfb_scene_num(sc, "dem.umf_u_start_over_umf")))
      return vfb_scene_fail(sc, "dem.umf_u_end_over_umf",
                            "the last U (%g U_mf) is not below the first (%g U_mf); allowed: "
                            "umf_u_end_over_umf < umf_u_start_over_umf",
                            vfb_scene_num(sc, "dem.umf_u_end_over_umf"),
                            vfb_scene_num(sc, "dem.umf_u_start_over_umf"));
  }
  double d = vfb_scene_num(sc, "material.d_p"), spread = vfb_scene_num(sc, "dem.d_spread");
  double ly = vfb_scene_num(sc, "domain.depth"), lx = vfb_scene_num(sc, "domain.width");
  if (vfb_scene_is(sc, "dem.setup", "file")) {
    if (!vfb_scene_str(sc, "dem.particle_file")[0])
      return vfb_scene_fail(sc, "dem.particle_file",
                            "setup = file needs a particle file; allowed: a CSV path");
    char path[4096];
    vfb_dem_particle_path(sc, path, sizeof path);
    double *rows = NULL;
    int n = 0;
    VFB_TRY(vfb_dem_read_csv(path, &rows, &n));
    if (n == 0) {
      free(rows);
      VFB_ERROR(VFB_EINVAL, "%s: no particles; allowed: at least one particle line", path);
    }
    double d_min = INFINITY;
    for (int i = 0; i < n; i++) d_min = fmin(d_min, rows[7 * i + 6]);
    int st = check_dt(sc, d_min, "from the particle file,");
    if (st) {
      free(rows);
      return st;
    }
    vfb_dem_law law;
    vfb_dem_law_from_scene(sc, &law);
    vfb_dem s;
    st = vfb_dem_init(&s, n, lx, ly, vfb_scene_num(sc, "domain.height"),
                      vfb_scene_bool(sc, "dem.top_wall"), &law, 1e-6, 0);
    if (st) {
      free(rows);
      return st;
    }
    for (int i = 0; i < n; i++) vfb_dem_add(&s, rows + 7 * i, rows + 7 * i + 3, rows[7 * i + 6]);
    free(rows);
    char why[512];
    int bad =
        vfb_dem_check_state(&s, vfb_scene_num(sc, "dem.max_initial_overlap"), why, sizeof why);
    vfb_dem_free(&s);
    /* the data line of particle `bad` (header and comments counted) */
    if (bad >= 0) {
      FILE *f = fopen(path, "r");
      int line = 0, seen = -2;
      char buf[1024];
      while (f && fgets(buf, sizeof buf, f)) {
        line++;
        char *p = buf;
        while (*p == ' ' || *p == '\t') p++;
        if (*p == '#' || *p == '\n' || *p == '\r' || !*p) continue;
        if (++seen == bad) break;
      }
      if (f) fclose(f);
      VFB_ERROR(VFB_EINVAL, "%s:%d: %s", path, line, why);
    }
    return VFB_SUCCESS;
  }
  double d_max = d * (1 + spread), d_min = d * (1 - spread);
  VFB_TRY(check_dt(sc, d_min, "material.d_p (1 - dem.d_spread),"));
  if (ly < 1.5 * d_max)
    return vfb_scene_fail(sc, "domain.depth",
                          "the depth %g m is less than 1.5 largest diameters (%g m); allowed: "
                          "depth >= 1.5 d_max",
                          ly, 1.5 * d_max);
  if (lx < 3 * d_max)
    return vfb_scene_fail(sc, "domain.width",
                          "the width %g m is less than 3 largest diameters (%g m); allowed: "
                          "width >= 3 d_max (periodic x)",
                          lx, 3 * d_max);
  if (vfb_scene_is(sc, "dem.setup", "lattice") && vfb_scene_bool(sc, "dem.top_wall")) {
    double n = (double)vfb_dem_particle_count(sc), a = d_max * 1.02;
    double layers = ceil(n / (floor(lx / a) * fmax(1, floor(ly / a))));
    if (layers * a > vfb_scene_num(sc, "domain.height"))
      return vfb_scene_fail(sc, "dem.particles",
                            "%.0f particles need a lattice %g m high, above the lid at "
                            "domain.height = %g m; allowed: fewer particles or a higher lid",
                            n, layers * a, vfb_scene_num(sc, "domain.height"));
  }
  if (vfb_scene_is(sc, "dem.setup", "pour") && vfb_scene_bool(sc, "dem.top_wall")) {
    double n = (double)vfb_dem_particle_count(sc);
    double h = n * M_PI / 6 * d * d * d / (lx * ly * vfb_scene_num(sc, "dem.insert_eps_s"));
    if (h > vfb_scene_num(sc, "domain.height"))
      return vfb_scene_fail(sc, "dem.particles",
                            "%.0f particles need an insertion region %g m high, above the lid at "
                            "domain.height = %g m; allowed: fewer particles, a higher lid or a "
                            "larger dem.insert_eps_s",
                            n, h, vfb_scene_num(sc, "domain.height"));
  }
  if (vfb_scene_is(sc, "dem.setup", "pair") && lx < 6 * d_max)
    return vfb_scene_fail(sc, "domain.width",
                          "a collision needs a width of 6 diameters; allowed: width >= %g m",
                          6 * d_max);
  return VFB_SUCCESS;
}

long vfb_dem_particle_count(const vfb_scene *sc) {
  long n = vfb_scene_int(sc, "dem.particles");
  if (n > 0) return n;
  double d = vfb_scene_num(sc, "material.d_p");
  double v = vfb_scene_num(sc, "domain.width") * vfb_scene_num(sc, "domain.depth") *
             vfb_scene_num(sc, "bed.height") * vfb_scene_num(sc, "bed.eps_s_init");
  return (long)floor(v / (M_PI / 6 * d * d * d));
}

/* A restart may change the threads and what and how often the run writes. */
static const char *const dem_restart_keys[] = {
    "dem.threads", "dem.stats_interval", "dem.average_window", "dem.particle_snapshots", NULL};

const vfb_param_table vfb_params_dem_steps = {"dem_steps", dem_step_defs, NULL, NULL};
const vfb_param_table vfb_params_dem = {"dem", dem_defs, dem_validate, dem_restart_keys};

/* `vfb check` of a dem scene: the closures' numbers, the particles' time
 * scales, the switches and the stage's lines. */
static void dem_check_scene(const vfb_scene *sc, FILE *out) {
  vfb_closures_print_derived(sc, out);
  double r = 0.5 * vfb_scene_num(sc, "material.d_p"), rho = vfb_scene_num(sc, "material.rho_p");
  double t_r = vfb_dem_rayleigh_time(r, rho, vfb_scene_num(sc, "material.young_modulus"),
                                     vfb_scene_num(sc, "material.poisson_ratio"));
  fprintf(out, "  %-34s %12.6g  %s\n", "Rayleigh time t_R", t_r, "s");
  fprintf(out, "  %-34s %12.6g  %s\n", "dt / t_R", vfb_scene_num(sc, "dem.dt") / t_r, "-");
  fprintf(out, "  %-34s %12.6g  %s\n", "particle mass", rho * 4.0 / 3.0 * M_PI * r * r * r, "kg");
  vfb_closures_print_switches(sc, out);
  vfb_stage_dem.check(sc, out);
}

static const char *const dem_sections[] = {"run",  "material",  "gas",  "drag",   "bed", "domain",
                                           "grid", "vibration", "flow", "output", "dem", NULL};

const vfb_stage_entry vfb_stage_entry_dem = {"dem",        &vfb_stage_dem,  vfb_dem_commands,
                                             dem_sections, dem_check_scene, true};
