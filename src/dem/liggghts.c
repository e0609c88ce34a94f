/**
 * # vfb's DEM scenes on LIGGGHTS (over MPI): `vfb export liggghts`, `vfb import liggghts`
 *
 *     vfb export liggghts SCENE [--set sec.key=value]... --out DIR [--dry]
 *     (cd DIR && mpirun -np N liggghts -in in.vfb)
 *     vfb import liggghts DIR [--out RUN_DIR]
 *
 * The export writes, for a dem scene:
 * - `DIR/data.vfb`: the scene's initial particles, placed by vfb's own setup
 *   (`dem.setup` pour, lattice, file or pair: the same particles as `vfb run`),
 *   `atom_style granular` (id, type 1, diameter, density, x y z) and their
 *   velocities; `DIR/initial.csv` the same particles as a vfb particle file;
 * - `DIR/in.vfb`: units si; x periodic, y fixed (walls at 0 and the depth), z
 *   shrink-wrapped above the floor; the material as fix property/global
 *   (E, nu, e, mu, one type) and `pair_style gran model hertz tangential
 *   history`, the LIGGGHTS form that vfb implements (soft_particles yes: E
 *   below 5e6 Pa); walls as `wall/gran` primitives with the same law (floor,
 *   y walls, the lid with dem.top_wall), each storing its force on the
 *   particles; gravity g(t) = 9.81 + (2 pi f)^2 A sin(2 pi f t) as an
 *   equal-style variable (tilted in x-z by dem.tilt_deg), nve/sphere, the time
 *   step dem.dt, the Verlet skin dem.skin d_p; `processors * 1 *` (the slab is
 *   thin in y);
 * - the output that `vfb import liggghts` reads back: `dump/particles.S.dump`
 *   (id x y z vx vy vz radius and the three components of each wall's force,
 *   "%.17g") and `dump/contacts.S.dump` (pair/gran/local: the ids and the
 *   force of every contact) every output.interval; `series.txt` (t, g,
 *   kinetic energy with rotation, force of the particles on the floor and on
 *   the side walls, z) every dem.stats_interval; `window.txt` (those forces
 *   averaged over every step of the last dem.average_window); for setup =
 *   pair `pair.txt`, both particles every step;
 * - `DIR/scene.resolved`, the scene as vfb resolved it.
 *
 * What LIGGGHTS cannot express is refused with the reason (exit status 2):
 * any gas (`dem.gas` = uniform, column, coupled: the gas is CFDEMcoupling's
 * part, LIGGGHTS + OpenFOAM, not a Debian package), `dem.protocol = umf`
 * (it watches the gas), the 2D mode `dem.plane` (LIGGGHTS's 2D treats discs);
 * `--dry` exports a gas scene without its gas and says so (in.vfb and the
 * message).
 *
 * The import turns DIR into a vfb dem run folder (default DIR itself):
 * particles/NNNNN.vtp (or .vtk by output.format) with particles/index.txt
 * and particles.pvd, force_over_weight = the sum of the contact-force
 * magnitudes (pairs and walls) over m g(t) as vfb defines it; fields/ eps_s
 * (cell-volume method, grid.dx); series.dat in vfb's columns (bed height at
 * the snapshot times, nan between them); particles.csv (the last state);
 * summary.txt: particles, steps, LIGGGHTS' loop time, processes and
 * particle-steps per second (per core), and as `vfb run` gives them the
 * collision numbers (restitution_measured, contact_time_s,
 * contact_time_hertz_s), the weight balance of an unvibrated bed
 * (support_over_weight, wall_share, bed_height_m, eps_s_bulk) and the window
 * means (bed_height_mean_m, force_over_weight_mean and _max_mean, from the
 * snapshots in the window). `vfb dem-figure` and `vfb analyze` then read it.
 */
#include "closures/flow.h"
#include "core/constants.h"
#include "core/output.h"
#include "core/run.h"
#include "core/scene.h"
#include "core/stage.h"
#include "core/status.h"
#include "core/vtk_xml.h"
#include "dem/dem.h"
#include "dem/dem_scene.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------------- */
/* Export                                                                  */

typedef struct {
  FILE *f;
  const char *path;
  bool bad;
} out_file;

static void put(out_file *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void put(out_file *o, const char *fmt, ...) {
  if (o->bad) return;
  va_list ap;
  va_start(ap, fmt);
  if (vfprintf(o->f, fmt, ap) < 0) o->bad = true;
  va_end(ap);
}

static int out_open(out_file *o, const char *dir, const char *name, char *path, size_t n) {
  snprintf(path, n, "%s/%s", dir, name);
  o->path = path;
  o->bad = false;
  o->f = fopen(path, "w");
  if (!o->f) VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(errno));
  return VFB_SUCCESS;
}

static int out_close(out_file *o) {
  if (fclose(o->f) != 0) o->bad = true;
  if (o->bad) VFB_ERROR(VFB_EIO, "cannot write '%s': %s", o->path, strerror(errno ? errno : EIO));
  return VFB_SUCCESS;
}

/* Steps of an interval of simulated time, as the dem stage counts them. */
static long every(double interval, double dt) { return (long)fmax(1, floor(interval / dt + 0.5)); }

/* Why LIGGGHTS cannot run the scene as it is (NULL: it can). */
static const char *refusal(const vfb_scene *sc, bool dry, char *buf, size_t n) {
  if (!vfb_scene_is(sc, "run.stage", "dem")) {
    snprintf(buf, n, "run.stage = %s; allowed: a dem scene", vfb_scene_str(sc, "run.stage"));
    return buf;
  }
  if (vfb_scene_is(sc, "dem.protocol", "umf")) {
    snprintf(buf, n,
             "dem.protocol = umf lowers the gas flow, and LIGGGHTS alone has no gas (the "
             "coupled case runs on CFDEMcoupling, LIGGGHTS with OpenFOAM); allowed: "
             "dem.protocol = run");
    return buf;
  }
  if (vfb_scene_bool(sc, "dem.plane")) {
    snprintf(buf, n,
             "dem.plane = true: vfb's 2D mode keeps spheres in one plane, LIGGGHTS's 2D "
             "simulates discs; allowed: dem.plane = false");
    return buf;
  }
  if (!vfb_scene_is(sc, "dem.gas", "none") && !dry) {
    snprintf(buf, n,
             "dem.gas = %s: LIGGGHTS alone has no gas; the gas-coupled case needs "
             "CFDEMcoupling (LIGGGHTS with OpenFOAM, not a Debian package); allowed: dem.gas = "
             "none, or --dry to export the bed without its gas",
             vfb_scene_str(sc, "dem.gas"));
    return buf;
  }
  return NULL;
}

static const char *const WALLS[4] = {"floor", "wy0", "wy1", "lid"};

static int write_input(const vfb_scene *sc, const vfb_dem *s, const char *dir, bool dry,
                       int nwalls) {
  char path[4200];
  out_file o;
  VFB_TRY(out_open(&o, dir, "in.vfb", path, sizeof path));
  double dt = vfb_scene_num(sc, "dem.dt"), d = vfb_scene_num(sc, "material.d_p");
  long n_steps = (long)ceil(vfb_scene_num(sc, "run.t_end") / dt - 1e-9);
  long out_every = every(vfb_scene_num(sc, "output.interval"), dt);
  long stats_every = every(vfb_scene_num(sc, "dem.stats_interval"), dt);
  long nwin = every(vfb_scene_num(sc, "dem.average_window"), dt);
  if (nwin > n_steps) nwin = n_steps;
  if (nwin < 1) nwin = 1;
  double skin = fmax(vfb_scene_num(sc, "dem.skin"), 0.05) * d;
  bool gravity = vfb_scene_bool(sc, "dem.gravity"), pair = vfb_scene_is(sc, "dem.setup", "pair");
  vfb_vibration vib;
  vfb_vibration_from_scene(sc, &vib);
  double tilt = vfb_scene_num(sc, "dem.tilt_deg") * M_PI / 180;

  put(&o, "# LIGGGHTS 3.8 input written by `vfb export liggghts` from %s\n", vfb_scene_path(sc));
  put(&o, "# run in this folder: mpirun -np N liggghts -in in.vfb; then vfb import liggghts .\n");
  if (dry)
    put(&o, "# --dry: the scene's gas (dem.gas = %s) is left out: LIGGGHTS alone has no gas\n",
        vfb_scene_str(sc, "dem.gas"));
  put(&o, "# %d particles, %ld steps of %.9g s (%.9g s), box %.9g x %.9g x %.9g m\n", s->n, n_steps,
      dt, n_steps * dt, s->lx, s->ly, s->lz);
  put(&o, "atom_style      granular\natom_modify     map array\n");
  put(&o, "boundary        p f %s\n", s->top_wall ? "f" : "fm");
  put(&o, "newton          off\ncommunicate     single vel yes\nunits           si\n");
  put(&o, "processors      * 1 *\n");
  put(&o, "read_data       data.vfb\n");
  put(&o, "neighbor        %.9g bin\nneigh_modify    delay 0\n", skin);
  put(&o, "soft_particles  yes\n");
  put(&o, "fix m1 all property/global youngsModulus peratomtype %.17g\n",
      vfb_scene_num(sc, "material.young_modulus"));
  put(&o, "fix m2 all property/global poissonsRatio peratomtype %.17g\n",
      vfb_scene_num(sc, "material.poisson_ratio"));
  put(&o, "fix m3 all property/global coefficientRestitution peratomtypepair 1 %.17g\n",
      vfb_scene_num(sc, "material.restitution"));
  put(&o, "fix m4 all property/global coefficientFriction peratomtypepair 1 %.17g\n",
      vfb_scene_num(sc, "material.friction_coeff"));
  put(&o, "pair_style      gran model hertz tangential history\npair_coeff      * *\n");
  put(&o, "timestep        %.17g\n", dt);
  const char *plane[4] = {"zplane 0.0", "yplane 0.0", NULL, NULL};
  char wy1[64], lid[64];
  snprintf(wy1, sizeof wy1, "yplane %.17g", s->ly);
  snprintf(lid, sizeof lid, "zplane %.17g", s->lz);
  plane[2] = wy1;
  plane[3] = lid;
  for (int w = 0; w < nwalls; w++)
    put(&o,
        "fix %s all wall/gran model hertz tangential history primitive type 1 %s store_force "
        "yes\n",
        WALLS[w], plane[w]);
  if (gravity) {
    put(&o, "# g(t) = 9.81 + (2 pi f)^2 A sin(2 pi f t), as vfb's [vibration]\n");
    put(&o, "variable        g equal 9.81+(2*PI*%.17g)^2*%.17g*sin(2*PI*%.17g*time)\n",
        vib.frequency, vib.amplitude, vib.frequency);
    put(&o, "fix grav all gravity v_g vector %.17g 0 %.17g\n", sin(tilt), -cos(tilt));
  } else {
    put(&o, "variable        g equal 0\n");
  }
  put(&o, "fix integr all nve/sphere\n");
  put(&o, "variable        t equal time\n");
  put(&o, "compute         ke all ke\ncompute         kr all erotate/sphere\n");
  put(&o, "variable        ek equal c_ke+c_kr\n");
  put(&o, "compute         ffl all reduce sum f_force_floor[3]\n");
  put(&o, "compute         fwy all reduce sum f_force_wy0[3] f_force_wy1[3]\n");
  put(&o, "# the force of the particles on the floor and on the side walls (z), as vfb's\n");
  put(&o, "variable        fb equal -c_ffl\nvariable        fw equal -(c_fwy[1]+c_fwy[2])\n");
  put(&o, "thermo_style    custom step time atoms v_ek v_fb v_fw\nthermo          %ld\n",
      n_steps / 20 > 0 ? n_steps / 20 : 1);
  put(&o,
      "fix series all print %ld \"${t} ${g} ${ek} ${fb} ${fw}\" file series.txt screen no "
      "title \"# t g E_kin F_bottom_z F_walls_y_z\"\n",
      stats_every);
  put(&o, "fix window all ave/time 1 %ld %ld v_fb v_fw file window.txt\n", nwin, n_steps);
  if (pair)
    put(&o, "variable x1 equal x[1]\nvariable y1 equal y[1]\nvariable z1 equal z[1]\n"
            "variable x2 equal x[2]\nvariable y2 equal y[2]\nvariable z2 equal z[2]\n"
            "variable u1 equal vx[1]\nvariable v1 equal vy[1]\nvariable w1 equal vz[1]\n"
            "variable u2 equal vx[2]\nvariable v2 equal vy[2]\nvariable w2 equal vz[2]\n"
            "fix pair all print 1 \"${t} ${x1} ${y1} ${z1} ${x2} ${y2} ${z2} ${u1} ${v1} ${w1} "
            "${u2} ${v2} ${w2}\" file pair.txt screen no title \"# t x1 y1 z1 x2 y2 z2 vx1 vy1 "
            "vz1 vx2 vy2 vz2\"\n");
  put(&o, "dump dp all custom %ld dump/particles.*.dump id x y z vx vy vz radius", out_every);
  for (int w = 0; w < nwalls; w++)
    put(&o, " f_force_%s[1] f_force_%s[2] f_force_%s[3]", WALLS[w], WALLS[w], WALLS[w]);
  put(&o, "\ndump_modify dp sort id format \"%%d");
  for (int k = 0; k < 7 + 3 * nwalls; k++) put(&o, " %%.17g");
  put(&o, "\"\n");
  put(&o, "compute pgl all pair/gran/local id force\n");
  put(&o,
      "dump dc all local %ld dump/contacts.*.dump c_pgl[1] c_pgl[2] c_pgl[4] c_pgl[5] "
      "c_pgl[6]\n",
      out_every);
  put(&o, "dump_modify dc format \"%%.17g %%.17g %%.17g %%.17g %%.17g\"\n");
  put(&o, "run             %ld\n", n_steps);
  return out_close(&o);
}

static int write_data(const vfb_scene *sc, const vfb_dem *s, const char *dir) {
  char path[4200];
  out_file o;
  VFB_TRY(out_open(&o, dir, "data.vfb", path, sizeof path));
  double zhi = s->lz;
  for (int i = 0; i < s->n; i++) zhi = fmax(zhi, s->x[3 * i + 2] + 2 * s->r[i]);
  put(&o, "LIGGGHTS data file written by vfb export liggghts (%s)\n\n", vfb_scene_name(sc));
  put(&o, "%d atoms\n1 atom types\n\n", s->n);
  put(&o, "0 %.17g xlo xhi\n0 %.17g ylo yhi\n0 %.17g zlo zhi\n\nAtoms\n\n", s->lx, s->ly, zhi);
  double rho = vfb_scene_num(sc, "material.rho_p");
  for (int i = 0; i < s->n; i++)
    put(&o, "%d 1 %.17g %.17g %.17g %.17g %.17g\n", s->id[i] + 1, 2 * s->r[i], rho, s->x[3 * i],
        s->x[3 * i + 1], s->x[3 * i + 2]);
  put(&o, "\nVelocities\n\n");
  for (int i = 0; i < s->n; i++)
    put(&o, "%d %.17g %.17g %.17g 0 0 0\n", s->id[i] + 1, s->v[3 * i], s->v[3 * i + 1],
        s->v[3 * i + 2]);
  return out_close(&o);
}

/* Make the engine of the scene's box with the scene's initial particles. */
static int scene_particles(const vfb_scene *sc, vfb_dem *s) {
  long cap;
  VFB_TRY(vfb_dem_scene_capacity(sc, &cap));
  VFB_TRY(vfb_dem_init_for_scene(sc, s, (int)cap));
  int st = vfb_dem_setup_from_scene(sc, s);
  if (st) vfb_dem_free(s);
  return st;
}

static int export_liggghts(const vfb_scene *sc, const char *dir, bool dry) {
  char why[1024];
  if (refusal(sc, dry, why, sizeof why))
    VFB_ERROR(VFB_EINVAL, "%s: LIGGGHTS cannot run this scene: %s", vfb_scene_path(sc), why);
  vfb_dem s;
  VFB_TRY(scene_particles(sc, &s));
  char sub[4200], path[4200];
  snprintf(sub, sizeof sub, "%s/dump", dir);
  int st = vfb_mkdir_p(sub);
  int nwalls = vfb_scene_bool(sc, "dem.top_wall") ? 4 : 3;
  if (!st) st = write_data(sc, &s, dir);
  if (!st) st = write_input(sc, &s, dir, dry, nwalls);
  if (!st) {
    snprintf(path, sizeof path, "%s/initial.csv", dir);
    st = vfb_dem_write_csv(&s, path);
  }
  if (!st) {
    out_file o;
    st = out_open(&o, dir, "scene.resolved", path, sizeof path);
    if (!st) {
      vfb_scene_write(sc, o.f, NULL);
      st = out_close(&o);
    }
  }
  if (!st)
    printf("wrote %s/in.vfb, data.vfb (%d particles), initial.csv, scene.resolved%s\n"
           "run: cd %s && mpirun -np N liggghts -in in.vfb; then: vfb import liggghts %s\n",
           dir, s.n, dry ? "; --dry: the gas is left out" : "", dir, dir);
  vfb_dem_free(&s);
  return st;
}

/* ---------------------------------------------------------------------- */
/* Import                                                                  */

typedef struct {
  long step;
  char name[256];
} dump_name;

static int cmp_dump(const void *a, const void *b) {
  long x = ((const dump_name *)a)->step, y = ((const dump_name *)b)->step;
  return (x > y) - (x < y);
}

/* dump/particles.S.dump in step order. */
static int list_dumps(const char *dir, dump_name **out, int *n) {
  char path[4200];
  snprintf(path, sizeof path, "%s/dump", dir);
  DIR *d = opendir(path);
  if (!d)
    VFB_ERROR(VFB_EINVAL,
              "%s: no dump folder: %s; allowed: a folder of `vfb export liggghts` "
              "after LIGGGHTS ran in it",
              path, strerror(errno));
  int cap = 64;
  *n = 0;
  dump_name *list = malloc((size_t)cap * sizeof *list);
  if (!list) {
    closedir(d);
    VFB_ERROR(VFB_ENOMEM, "out of memory");
  }
  struct dirent *e;
  bool full = false;
  while (!full && (e = readdir(d))) {
    long step;
    char tail[8];
    if (sscanf(e->d_name, "particles.%ld.%7s", &step, tail) != 2 || strcmp(tail, "dump")) continue;
    if (*n == cap) {
      dump_name *p = realloc(list, (size_t)cap * 2 * sizeof *p);
      if (!p) {
        full = true;
        break;
      }
      list = p;
      cap *= 2;
    }
    list[*n].step = step;
    snprintf(list[*n].name, sizeof list[*n].name, "%s", e->d_name);
    (*n)++;
  }
  closedir(d);
  if (full || *n == 0) {
    free(list);
    *out = NULL;
    if (full) VFB_ERROR(VFB_ENOMEM, "out of memory");
    VFB_ERROR(VFB_EINVAL, "%s: no particles.*.dump files; allowed: the folder after LIGGGHTS ran",
              path);
  }
  qsort(list, (size_t)*n, sizeof *list, cmp_dump);
  *out = list;
  return VFB_SUCCESS;
}

/* The atom count of a dump (-1 if none). */
static long dump_count(const char *path) {
  FILE *f = fopen(path, "r");
  char line[1024];
  long n = -1;
  while (f && fgets(line, sizeof line, f))
    if (!strncmp(line, "ITEM: NUMBER OF ATOMS", 21)) {
      if (!fgets(line, sizeof line, f) || sscanf(line, "%ld", &n) != 1) n = -1;
      break;
    }
  if (f) fclose(f);
  return n;
}

/* One particle dump into s (emptied first; particles in id order), the wall
 * forces' magnitudes into s->fc_sum. */
static int read_dump(const char *path, vfb_dem *s, int nwalls) {
  FILE *f = fopen(path, "r");
  if (!f) VFB_ERROR(VFB_EINVAL, "%s: cannot open: %s", path, strerror(errno));
  char line[2048];
  long n = -1;
  int st = VFB_SUCCESS;
  while (fgets(line, sizeof line, f)) {
    if (!strncmp(line, "ITEM: NUMBER OF ATOMS", 21)) {
      if (!fgets(line, sizeof line, f) || sscanf(line, "%ld", &n) != 1 || n < 0 || n > s->cap) {
        st = VFB_EINVAL;
        break;
      }
    } else if (!strncmp(line, "ITEM: ATOMS", 11)) {
      break;
    }
  }
  if (st || n < 0) {
    fclose(f);
    VFB_ERROR(VFB_EINVAL,
              "%s: no atom count (or more atoms than the scene's %d); allowed: a dump "
              "written by the exported in.vfb",
              path, s->cap);
  }
  s->n = 0;
  for (long k = 0; k < n; k++) {
    double v[7 + 12];
    int id;
    if (fscanf(f, "%d", &id) != 1) {
      st = VFB_EINVAL;
      break;
    }
    for (int c = 0; c < 7 + 3 * nwalls && !st; c++)
      if (fscanf(f, "%lf", &v[c]) != 1) st = VFB_EINVAL;
    if (st || id != k + 1) {
      st = VFB_EINVAL;
      break;
    }
    int i = vfb_dem_add(s, v, v + 3, 2 * v[6]);
    s->fc_sum[i] = 0;
    for (int w = 0; w < nwalls; w++) {
      const double *fw = v + 7 + 3 * w;
      s->fc_sum[i] += sqrt(fw[0] * fw[0] + fw[1] * fw[1] + fw[2] * fw[2]);
    }
  }
  fclose(f);
  if (st)
    VFB_ERROR(VFB_EINVAL,
              "%s: a particle line is short or out of id order; allowed: the "
              "exported dump (id x y z vx vy vz radius wall forces, sorted by id)",
              path);
  return VFB_SUCCESS;
}

/* Add the pair contacts of dump/contacts.S.dump to s->fc_sum (a missing file
 * adds nothing: no contacts were dumped). */
static int read_contacts(const char *dir, long step, vfb_dem *s) {
  char path[4200], line[1024];
  snprintf(path, sizeof path, "%s/dump/contacts.%ld.dump", dir, step);
  FILE *f = fopen(path, "r");
  if (!f) return VFB_SUCCESS;
  bool data = false;
  int st = VFB_SUCCESS;
  while (fgets(line, sizeof line, f)) {
    if (!strncmp(line, "ITEM: ENTRIES", 13)) {
      data = true;
      continue;
    }
    if (!data || !strncmp(line, "ITEM:", 5)) continue;
    double a, b, fx, fy, fz;
    if (sscanf(line, "%lf %lf %lf %lf %lf", &a, &b, &fx, &fy, &fz) != 5) {
      st = VFB_EINVAL;
      break;
    }
    int i = (int)a - 1, j = (int)b - 1;
    if (i < 0 || j < 0 || i >= s->n || j >= s->n) {
      st = VFB_EINVAL;
      break;
    }
    double m = sqrt(fx * fx + fy * fy + fz * fz);
    s->fc_sum[i] += m;
    s->fc_sum[j] += m;
  }
  fclose(f);
  if (st)
    VFB_ERROR(VFB_EINVAL, "%s: a bad contact line; allowed: id1 id2 fx fy fz per contact", path);
  return VFB_SUCCESS;
}

/* Numbers of a line of a LIGGGHTS text output (not a comment). */
static int read_row(FILE *f, double *v, int want) {
  char line[2048];
  while (fgets(line, sizeof line, f)) {
    if (line[0] == '#' || line[0] == '\n') continue;
    char *p = line, *e;
    int k = 0;
    for (; k < want; k++, p = e) {
      v[k] = strtod(p, &e);
      if (e == p) break;
    }
    return k;
  }
  return -1;
}

/* "Loop time of T on P procs for S steps with N atoms" of log.liggghts. */
static bool loop_time(const char *dir, double *t, int *procs, long *steps) {
  char path[4200], line[1024];
  snprintf(path, sizeof path, "%s/log.liggghts", dir);
  FILE *f = fopen(path, "r");
  bool found = false;
  while (f && fgets(line, sizeof line, f))
    if (sscanf(line, "Loop time of %lf on %d procs for %ld steps", t, procs, steps) == 3)
      found = true;
  if (f) fclose(f);
  return found;
}

typedef struct {
  double t, g, ek, fb, fw;
} series_row;

static int import_liggghts(const char *dir, const char *out) {
  char path[4400];
  snprintf(path, sizeof path, "%s/scene.resolved", dir);
  vfb_scene *sc = NULL;
  VFB_TRY(vfb_scene_load(path, NULL, 0, &sc));
  if (!vfb_scene_is(sc, "run.stage", "dem")) {
    vfb_scene_free(sc);
    VFB_ERROR(VFB_EINVAL, "%s: not a dem scene; allowed: the folder of `vfb export liggghts`",
              path);
  }
  dump_name *dumps = NULL;
  int nd = 0;
  vfb_dem s;
  memset(&s, 0, sizeof s);
  vfb_run *run = NULL;
  int st = list_dumps(dir, &dumps, &nd);
  long n0 = -1;
  if (!st) {
    snprintf(path, sizeof path, "%s/dump/%s", dir, dumps[0].name);
    n0 = dump_count(path);
    if (n0 < 0) {
      vfb_error_set("%s: no atom count; allowed: a dump written by the exported in.vfb", path);
      st = VFB_EINVAL;
    }
  }
  if (!st) { /* the scene's box and law; the particles come from the dumps */
    vfb_dem_law law;
    vfb_dem_law_from_scene(sc, &law);
    st = vfb_dem_init(&s, (int)(n0 > 0 ? n0 : 1), vfb_scene_num(sc, "domain.width"),
                      vfb_scene_num(sc, "domain.depth"), vfb_scene_num(sc, "domain.height"),
                      vfb_scene_bool(sc, "dem.top_wall"), &law, vfb_scene_num(sc, "dem.dt"),
                      vfb_scene_num(sc, "dem.skin") * vfb_scene_num(sc, "material.d_p"));
  }
  if (st) {
    free(dumps);
    vfb_scene_free(sc);
    return st;
  }
  if ((st = vfb_run_open(out, sc, &run))) {
    free(dumps);
    vfb_dem_free(&s);
    vfb_scene_free(sc);
    return st;
  }
  vfb_run_set_quiet(run, 1);
  vfb_vibration vib;
  vfb_vibration_from_scene(sc, &vib);
  bool gravity = vfb_scene_bool(sc, "dem.gravity"), pair = vfb_scene_is(sc, "dem.setup", "pair");
  double dt = vfb_scene_num(sc, "dem.dt"), t_end = vfb_scene_num(sc, "run.t_end");
  long n_steps = (long)ceil(t_end / dt - 1e-9);
  double t_win = n_steps * dt - every(vfb_scene_num(sc, "dem.average_window"), dt) * dt;
  int nwalls = vfb_scene_bool(sc, "dem.top_wall") ? 4 : 3;
  vfb_out_format fmt;
  vfb_out_format_from_scene(sc, &fmt);
  double weight = 0, h_last = NAN, eb_last = NAN;

  /* snapshots */
  vfb_series fields;
  memset(&fields, 0, sizeof fields);
  bool want_fields = vfb_scene_bool(sc, "output.fields");
  FILE *pindex = NULL, *ppvd = NULL;
  /* the folder's name shorter than the paths made from it (no truncation) */
  char pdir[4096], idx[4200];
  vfb_run_path(run, "particles", pdir, sizeof pdir);
  st = vfb_mkdir_p(pdir);
  snprintf(idx, sizeof idx, "%s/index.txt", pdir);
  if (!st && !(pindex = fopen(idx, "w"))) {
    vfb_error_set("cannot write '%s': %s", idx, strerror(errno));
    st = VFB_EIO;
  }
  if (!st && (fprintf(pindex, "# file time\n") < 0 || fflush(pindex))) st = VFB_EIO;
  if (!st && fmt.xml) {
    snprintf(path, sizeof path, "%s/particles.pvd", pdir);
    if (!(ppvd = vfb_pvd_open(path, NULL, ".vtp"))) st = VFB_EIO;
  }
  if (!st && want_fields) {
    vfb_run_path(run, "fields", path, sizeof path);
    st = vfb_series_open_format(&fields, path, false, &fmt);
  }
  double *h_at = calloc((size_t)nd, sizeof(double)), *t_at = calloc((size_t)nd, sizeof(double));
  double win_h = 0, win_fm = 0, win_fx = 0;
  int win_n = 0;
  if (!h_at || !t_at) {
    vfb_error_set("out of memory");
    st = VFB_ENOMEM;
  }
  for (int k = 0; k < nd && !st; k++) {
    snprintf(path, sizeof path, "%s/dump/%s", dir, dumps[k].name);
    if ((st = read_dump(path, &s, nwalls)) || (st = read_contacts(dir, dumps[k].step, &s))) break;
    if (k == 0)
      for (int i = 0; i < s.n; i++) weight += s.m[i];
    s.time = dumps[k].step * dt;
    s.g = gravity ? vfb_gravity(&vib, s.time) : 0.0;
    if ((st = vfb_dem_write_snapshot(&s, run, k, pindex, &fmt, ppvd))) break;
    if (want_fields && (st = vfb_dem_write_eps_s(&s, &fields, vfb_scene_num(sc, "grid.dx"),
                                                 "LIGGGHTS eps_s (cell-volume method)")))
      break;
    vfb_dem_bed_stats(&s, &h_last, &eb_last);
    h_at[k] = h_last;
    t_at[k] = s.time;
    if (s.time >= t_win - 1e-12 * t_end) {
      double fm, fx;
      vfb_dem_force_over_weight(&s, &fm, &fx);
      win_h += h_last;
      win_fm += fm;
      win_fx += fx;
      win_n++;
    }
  }
  if (!st) {
    vfb_run_path(run, "particles.csv", path, sizeof path);
    st = vfb_dem_write_csv(&s, path);
  }
  /* series.dat from series.txt; the bed height where a snapshot is */
  if (!st) {
    snprintf(path, sizeof path, "%s/series.txt", dir);
    FILE *in = fopen(path, "r");
    vfb_run_path(run, "series.dat", idx, sizeof idx);
    FILE *o = in ? vfb_table_open(idx,
                                  "LIGGGHTS run imported by vfb import liggghts (SI units); F_* = "
                                  "force of the particles on the wall, z component; W = weight m "
                                  "g(t); W0 = m 9.81; h_bed at the snapshot times (nan between)",
                                  "t g E_kin h_bed F_bottom_z F_walls_y_z W dp_gas W0_per_area")
                 : NULL;
    if (!in || !o) {
      vfb_error_set("%s: %s", in ? idx : path, strerror(errno));
      st = in ? VFB_EIO : VFB_EINVAL;
    }
    double v[5];
    int kd = 0, bad = 0;
    while (!st && read_row(in, v, 5) == 5) {
      while (kd < nd && t_at[kd] < v[0] - 0.5 * dt) kd++;
      double h = kd < nd && fabs(t_at[kd] - v[0]) < 0.5 * dt ? h_at[kd] : NAN;
      if (fprintf(o, "%.9g %.6g %.6g %.6g %.6g %.6g %.6g %.6g %.6g\n", v[0], v[1], v[2], h, v[3],
                  v[4], weight * v[1], 0.0, weight * VFB_G0_EARTH / (s.lx * s.ly)) < 0)
        bad = 1;
    }
    if (in) fclose(in);
    if (o && (fclose(o) || bad) && !st) {
      vfb_error_set("cannot write '%s'", idx);
      st = VFB_EIO;
    }
  }
  /* summary: as `vfb run` gives it */
  if (!st) {
    vfb_run_summary_str(run, "engine", "LIGGGHTS");
    vfb_run_summary_num(run, "particles", s.n);
    vfb_run_summary_num(run, "snapshots", nd);
    double lt;
    int procs;
    long steps;
    if (loop_time(dir, &lt, &procs, &steps)) {
      vfb_run_summary_num(run, "steps", (double)steps);
      vfb_run_summary_num(run, "liggghts_loop_s", lt);
      vfb_run_summary_num(run, "liggghts_procs", procs);
      vfb_run_summary_num(run, "particle_steps_per_s", lt > 0 ? s.n * (double)steps / lt : 0);
      vfb_run_summary_num(run, "particle_steps_per_s_per_core",
                          lt > 0 ? s.n * (double)steps / lt / procs : 0);
    }
    if (win_n > 0 && !pair) {
      vfb_run_summary_num(run, "bed_height_mean_m", win_h / win_n);
      vfb_run_summary_num(run, "force_over_weight_mean", win_fm / win_n);
      vfb_run_summary_num(run, "force_over_weight_max_mean", win_fx / win_n);
    }
  }
  if (!st && pair) {
    /* the collision as the dem stage measures it: contact from the first
     * step the spheres overlap to the first they do not */
    snprintf(path, sizeof path, "%s/pair.txt", dir);
    FILE *in = fopen(path, "r");
    double v[13], t_on = -1, t_off = -1, n0[3] = {0, 0, 0}, vn_before = 0, vn_after = NAN;
    double vimp = vfb_scene_num(sc, "dem.impact_speed"), rsum = s.r[0] + s.r[1];
    while (in && read_row(in, v, 13) == 13) {
      double dx = v[4] - v[1], dy = v[5] - v[2], dz = v[6] - v[3];
      double dist = sqrt(dx * dx + dy * dy + dz * dz);
      bool touching = dist < rsum;
      if (touching && t_on < 0) {
        t_on = v[0];
        n0[0] = -dx / dist;
        n0[1] = -dy / dist;
        n0[2] = -dz / dist;
        vn_before = vimp * n0[0];
      }
      if (!touching && t_on >= 0 && t_off < 0) {
        t_off = v[0];
        vn_after = (v[7] - v[10]) * n0[0] + (v[8] - v[11]) * n0[1] + (v[9] - v[12]) * n0[2];
      }
    }
    if (in) fclose(in);
    vfb_run_summary_num(run, "impact_speed", vimp);
    if (t_off > 0) {
      vfb_dem_law law;
      vfb_dem_law_from_scene(sc, &law);
      vfb_run_summary_num(run, "restitution_measured", -vn_after / vn_before);
      vfb_run_summary_num(run, "contact_time_s", t_off - t_on);
      vfb_run_summary_num(run, "contact_time_hertz_s",
                          vfb_dem_hertz_time(0.5 * s.m[0], 0.5 * s.r[0], law.y_star, -vn_before));
    } else {
      vfb_run_summary_str(run, "restitution_measured", "nan");
    }
  }
  if (!st && !pair && gravity && vib.amplitude == 0) {
    snprintf(path, sizeof path, "%s/window.txt", dir);
    FILE *in = fopen(path, "r");
    double v[3];
    if (in && read_row(in, v, 3) == 3) {
      double w = weight * vfb_gravity(&vib, n_steps * dt);
      vfb_run_summary_num(run, "weight_N", w);
      vfb_run_summary_num(run, "bottom_force_N", -v[1]);
      vfb_run_summary_num(run, "wall_force_N", -v[2]);
      vfb_run_summary_num(run, "support_over_weight", (-v[1] - v[2]) / w);
      vfb_run_summary_num(run, "wall_share", -v[2] / w);
    }
    if (in) fclose(in);
    vfb_run_summary_num(run, "bed_height_m", h_last);
    vfb_run_summary_num(run, "eps_s_bulk", eb_last);
  }
  if (!st)
    vfb_run_log(run, "imported %d LIGGGHTS snapshots of %d particles from %s", nd, s.n, dir);
  else
    vfb_run_fail(run, vfb_last_error());
  if (fields.index) vfb_series_close(&fields);
  if (pindex) fclose(pindex);
  if (ppvd && vfb_pvd_close(ppvd) && !st) st = VFB_EIO;
  free(h_at);
  free(t_at);
  free(dumps);
  vfb_dem_free(&s);
  int cst = vfb_run_close(run);
  vfb_scene_free(sc);
  return st ? st : cst;
}

/* ---------------------------------------------------------------------- */
/* Commands                                                                */

static int usage_export(FILE *f) {
  fprintf(f, "usage: vfb export liggghts SCENE [--set sec.key=value]... --out DIR [--dry]\n"
             "  Write a LIGGGHTS input (DIR/in.vfb) and data file (DIR/data.vfb) for a dem scene:\n"
             "  the same particles, material, Hertz-Mindlin law, time step, box, walls and\n"
             "  vibration; run it with `cd DIR && mpirun -np N liggghts -in in.vfb`, then\n"
             "  `vfb import liggghts DIR`. Refuses (exit 2) what LIGGGHTS cannot express: a gas,\n"
             "  dem.protocol = umf, dem.plane; --dry exports a gas scene without its gas.\n");
  return f == stdout ? 0 : 2;
}

int vfb_dem_export_main(int argc, char **argv) {
  if (argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")))
    return usage_export(stdout);
  if (argc < 3 || strcmp(argv[1], "liggghts")) {
    fprintf(stderr, "vfb export: %s; allowed: vfb export liggghts SCENE ... --out DIR\n",
            argc < 2 ? "no engine named" : "unknown engine");
    return usage_export(stderr);
  }
  const char *scene = NULL, *out = NULL;
  bool dry = false;
  const char **sets = malloc(sizeof *sets * (size_t)argc);
  int nset = 0;
  for (int i = 2; i < argc; i++) {
    if (!strcmp(argv[i], "--set") && i + 1 < argc)
      sets[nset++] = argv[++i];
    else if (!strcmp(argv[i], "--out") && i + 1 < argc)
      out = argv[++i];
    else if (!strcmp(argv[i], "--dry"))
      dry = true;
    else if (argv[i][0] != '-' && !scene)
      scene = argv[i];
    else {
      fprintf(stderr,
              "vfb export liggghts: unknown argument '%s'; allowed: SCENE --set K=V "
              "--out DIR --dry\n",
              argv[i]);
      free(sets);
      return 2;
    }
  }
  if (!scene || !out) {
    fprintf(stderr, "vfb export liggghts: %s; allowed: vfb export liggghts SCENE --out DIR\n",
            scene ? "no --out DIR" : "no SCENE");
    free(sets);
    return 2;
  }
  vfb_scene *sc = NULL;
  int st = vfb_scene_load(scene, sets, nset, &sc);
  free(sets);
  if (st) {
    fprintf(stderr, "%s\n", vfb_last_error());
    return 2;
  }
  st = export_liggghts(sc, out, dry);
  vfb_scene_free(sc);
  if (st) {
    fprintf(stderr, "vfb export liggghts: %s\n", vfb_last_error());
    return st == VFB_EINVAL ? 2 : st;
  }
  return 0;
}

int vfb_dem_import_main(int argc, char **argv) {
  if (argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
    printf("usage: vfb import liggghts DIR [--out RUN_DIR]\n"
           "  Read the LIGGGHTS run of `vfb export liggghts` in DIR (dumps, series.txt,\n"
           "  window.txt, pair.txt, log.liggghts) into a vfb dem run folder (default DIR):\n"
           "  particles/ (.vtp), fields/ (eps_s), series.dat, particles.csv, summary.txt,\n"
           "  so that vfb dem-figure and vfb analyze read it.\n");
    return 0;
  }
  if (argc < 3 || strcmp(argv[1], "liggghts")) {
    fprintf(stderr, "vfb import: %s; allowed: vfb import liggghts DIR [--out RUN_DIR]\n",
            argc < 2 ? "no engine named" : "unknown engine");
    return 2;
  }
  const char *dir = NULL, *out = NULL;
  for (int i = 2; i < argc; i++) {
    if (!strcmp(argv[i], "--out") && i + 1 < argc)
      out = argv[++i];
    else if (argv[i][0] != '-' && !dir)
      dir = argv[i];
    else {
      fprintf(stderr, "vfb import liggghts: unknown argument '%s'; allowed: DIR --out RUN_DIR\n",
              argv[i]);
      return 2;
    }
  }
  if (!dir) {
    fprintf(stderr, "vfb import liggghts: no DIR; allowed: vfb import liggghts DIR\n");
    return 2;
  }
  int st = import_liggghts(dir, out ? out : dir);
  if (st) {
    fprintf(stderr, "vfb import liggghts: %s\n", vfb_last_error());
    return st;
  }
  printf("imported the LIGGGHTS run of %s into %s\n", dir, out ? out : dir);
  return 0;
}
