/**
 * # A compact soft-sphere DEM
 *
 * Spheres with Hertz-Mindlin contacts in the LIGGGHTS form (`pair gran model
 * hertz tangential history`, docs/closures.md section 9),
 * integrated by velocity Verlet (kick-drift-kick, as LIGGGHTS' `fix
 * nve/sphere`: the contact forces see the half-step velocities).
 *
 * ## Domain
 * Periodic in x (width Lx), walls at y = 0 and y = Ly (the depth of the
 * quasi-2D slab), a wall at the bottom z = 0 and, optionally, a lid at z = Lz.
 * Gravity points down (-z) with magnitude g(t) (oscillating gravity for
 * vibration, core/flow.h); a tilt by theta in the x-z plane turns the bottom
 * into an incline.
 *
 * ## Data layout
 * Structure of arrays, index i = 0..n-1: x[3i+k] is component k of the
 * position of particle i. Pairs live in a half Verlet list (each pair once,
 * owned by its lower index), which holds the pair's tangential history
 * (carried over from list to list); the walls' histories are four slots per
 * particle. The force pass visits every pair once and applies Newton's third
 * law directly (+F on i, -F on j).
 *
 * ## Determinism with threads: chunks
 * The particles are split into a fixed number of contiguous chunks (set by
 * n alone, never by the number of threads). A chunk accumulates straight into
 * its own particles; a pair whose partner lies in a later chunk stores its
 * force in a slot, and the slots are added afterwards in a fixed order. So
 * the sums run in the same order on any number of threads, and 1 and 2
 * threads give the same bits.
 *
 * ## Locality: spatial sorting
 * With n >= VFB_DEM_SORT_MIN the particles are reordered by linked cell (x
 * slowest, so that chunks are vertical slices of the slab and few pairs cross
 * chunks) at every list build; `id` keeps each particle's original index and
 * the particle files are written in that order.
 *
 * ## Neighbours
 * Verlet lists with a skin, built from linked cells (counting sort); the list
 * is rebuilt when a particle has moved more than half the skin. skin = 0
 * rebuilds every step (plain linked cells).
 */
#ifndef VFB_DEM_H
#define VFB_DEM_H

#include "core/vtk_xml.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

enum {
  VFB_DEM_WALL_BOTTOM = -1,
  VFB_DEM_WALL_Y0 = -2,
  VFB_DEM_WALL_Y1 = -3,
  VFB_DEM_WALL_TOP = -4
};

/* Material and contact law (same material for particles and walls). */
typedef struct {
  double young;       /* Young's modulus E [Pa] */
  double poisson;     /* Poisson's ratio nu [-] */
  double restitution; /* e in (0, 1] [-] */
  double friction;    /* Coulomb friction mu, particle-particle and particle-wall [-] */
  double rho_p;       /* particle density [kg/m^3] */
  /* derived by vfb_dem_law_init */
  double y_star; /* Y* = E / (2 (1 - nu^2)) [Pa] */
  double g_star; /* G* = E / (4 (2 - nu)(1 + nu)) [Pa] */
  double beta;   /* ln e / sqrt(ln^2 e + pi^2) [-] */
  double y_star_wall,
      g_star_wall; /* walls: the same material (as a LIGGGHTS wall of the same type) */
  double damp_n,
      damp_t; /* -2 sqrt(5/6) beta sqrt(2 Y*), ... sqrt(8 G*): gamma = damp sqrt(sqrt(R* delta) m*) */
} vfb_dem_law;

void vfb_dem_law_init(vfb_dem_law *law);

/* One Hertz-Mindlin contact (LIGGGHTS hertz + tangential history).
 *   delta  overlap > 0 [m];  r_eff, m_eff  R*, m* [m], [kg]
 *   n      unit normal from the partner to this particle
 *   v_rel  velocity of this particle's contact point relative to the partner's [m/s]
 *   xi     shear displacement (in: last step's, out: this step's) [m]
 * Out: f_n (normal force on this particle, vector), f_t (tangential force);
 * returns the elastic energy stored in the normal spring (8/15) Y* sqrt(R*) delta^(5/2)
 * plus the tangential spring k_t |xi|^2 / 2 [J]. */
double vfb_dem_contact(const vfb_dem_law *law, double y_star, double g_star, double delta,
                       double r_eff, double m_eff, const double n[3], const double v_rel[3],
                       double xi[3], double dt, double f_n[3], double f_t[3]);

/* Rayleigh time t_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu))
 * (LIGGGHTS fix check/timestep/gran) [s]. */
double vfb_dem_rayleigh_time(double radius, double rho_p, double young, double poisson);
/* Hertz contact duration of a head-on elastic impact at relative speed v:
 * t_H = 2.87 (m*^2 / (R* Y*^2 v))^(1/5) (Johnson 1985, Eq. 11.24) [s]. */
double vfb_dem_hertz_time(double m_eff, double r_eff, double y_star, double v);

/* Gas seen by the particles (NULL: no gas, nothing is computed). */
typedef struct {
  double rho_g, mu_g; /* [kg/m^3], [Pa s] */
  int drag_model;     /* vfb_drag_model */
  double u_g[3];      /* uniform interstitial gas velocity [m/s] */
  double dp_dz;       /* gas pressure gradient dp/dz (hydrostatic: -rho_g g) [Pa/m] */
  /* eps_s on an nx-by-nz grid over the slab (cell-volume method) */
  int nx, nz;
  double dx, dz;
  double *eps_s; /* nx*nz, x fastest */
  /* column gas (NULL for a uniform gas): per-cell vertical interstitial
   * velocity and pressure gradient, from vfb_dem_gas_column_update */
  double *u_gz, *dpdz; /* nx*nz each */
} vfb_dem_gas;

/* Sort particles by cell (for locality) from this many particles on. */
#ifndef VFB_DEM_SORT_MIN
#define VFB_DEM_SORT_MIN 1024
#endif
/* Particles per force chunk (the number of chunks is n / this, 1 .. VFB_DEM_MAX_CHUNKS). */
#ifndef VFB_DEM_CHUNK_SIZE
#define VFB_DEM_CHUNK_SIZE 2048
#endif
/* Below this many particles every loop runs on one thread: an OpenMP region
 * costs more than it saves, and the idle thread's spinning slows a loaded
 * machine several-fold (measured: 600 beads, 2 threads, load 4: 5x slower). */
#define VFB_DEM_PARALLEL_MIN 4096
/* Neighbour entries tested at a time in the force loop. */
#define VFB_DEM_BLOCK 32
/* Largest number of force chunks (see the header comment). */
#define VFB_DEM_MAX_CHUNKS 64

/* Members by size (pointers and doubles, then the counts, then the flags):
 * no padding between them. The struct is never written whole to a file (the
 * checkpoint, vfb_dem_state_write, writes member by member). */
typedef struct {
  /* particles (their count n and capacity cap are with the counts below) */
  double *x, *v, *w;       /* position, velocity, angular velocity (3n each) */
  double *acc;             /* per particle 8 slots: force (3), sum |F_contact| (1), torque (3), - */
  double *r, *m, *inertia; /* radius, mass, moment of inertia (n) */
  double *fc;              /* total contact force (3n) */
  double *fc_n;            /* normal part of the contact force (3n), only when track_fc_n */
  double *fc_sum;  /* sum of contact-force magnitudes (n) [N]; walls only without track_fc_sum */
  double *x_list;  /* positions at the last list build (3n) */
  double *wall_xi; /* shear displacement of each particle at each of the 4 walls (12n) */
  unsigned char *wall_on; /* bit w set: particle touches wall w (its history is live) */
  int *id;                /* original index of each particle (sorting reorders them) */
  /* domain */
  double lx, ly, lz; /* [m]; lz is the lid height when top_wall */
  /* driving */
  double g;    /* gravity magnitude now [m/s^2] */
  double tilt; /* tilt of gravity in the x-z plane [rad] */
  double dt, time;
  long steps;
  vfb_dem_law law;
  double *f_gas; /* gas force on each particle (3n), NULL without gas */
  /* neighbours */
  double skin; /* [m] */
  /* half Verlet list (CSR): particle i's partners j > i are nbr[nbr_start[i] ..
   * nbr_start[i+1]-1], sorted; each entry e holds that pair's shear history
   * pair_xi[3e] and contact flag pair_active[e]. n_list (below): particles
   * when built; nbr_cap: entries nbr holds. */
  int *nbr, *nbr_start;
  double *pair_xi;
  unsigned char *pair_active;
  /* chunks and cross-chunk slots (see the header comment): chunk c holds
   * particles chunk_lo[c] .. chunk_lo[c+1]-1; an entry whose partner is in a
   * later chunk writes slot cross_slot[e] (else -1); the slots of target
   * cross_tgt[g] are cross_gstart[g] .. cross_gstart[g+1]-1, in source order;
   * cross_f holds 10 doubles a slot: F (3), n x F_t (3), |F|, F_n (3);
   * cross_e[q]: the entry of slot q (its contact flag says if q is live).
   * Their counts nchunk, n_cross, n_cross_groups are below. */
  int *chunk_lo;
  int *cross_slot, *cross_tgt, *cross_gstart, *cross_e;
  double *cross_f;
  int *cell_start, *cell_part; /* linked cells: ncx x ncy x ncz (below) */
  double cell_size;
  long list_builds;
  /* diagnostics of the last force evaluation */
  double wall_force[4][3]; /* force the particles exert on each wall [N] */
  double e_elastic;        /* elastic energy in contacts [J] */
  /* counts */
  int n, cap; /* particles */
  int nbr_cap, n_list;
  int nchunk, n_cross, n_cross_groups;
  int ncx, ncy, ncz, ncell_cap;
  /* flags */
  bool track_fc_n;   /* compute fc_n (off by default: it costs a little) */
  bool track_fc_sum; /* compute fc_sum (on by default; a run turns it on only where read) */
  bool track_energy; /* compute e_elastic (on by default; likewise) */
  bool top_wall;     /* a lid at z = lz */
  /* plane: classroom 2D mode, one layer at y = ly/2 moving in x-z (discs'
   * motion; the insertions place the beads so; eps_s is then an area fraction) */
  bool plane;
  bool sort;       /* reorder by cell at list builds (default: n >= VFB_DEM_SORT_MIN) */
  bool need_build; /* set when particles were added */
  bool mono;       /* all radii and masses equal (constant R*, m*) */
} vfb_dem;

int vfb_dem_init(vfb_dem *s, int cap, double lx, double ly, double lz, bool top_wall,
                 const vfb_dem_law *law, double dt, double skin);
void vfb_dem_free(vfb_dem *s);
/* Append a particle (returns its index or -1 when full). */
int vfb_dem_add(vfb_dem *s, const double x[3], const double v[3], double d);
/* Compute forces for the current positions (call once before the first step). */
int vfb_dem_forces(vfb_dem *s);
/* One velocity-Verlet step. VFB_ESOLVER on a NaN or an overflow (message set). */
int vfb_dem_step(vfb_dem *s);
/* Energies [J]: translational + rotational kinetic, gravitational (z), elastic. */
double vfb_dem_kinetic_energy(const vfb_dem *s);
double vfb_dem_potential_energy(const vfb_dem *s);
/* Largest speed [m/s]. */
double vfb_dem_max_speed(const vfb_dem *s);
/* The sum of each particle's contact-force magnitudes over its weight
 * m 9.81 (fc_sum / (m g0)): its mean and largest over the particles. */
void vfb_dem_force_over_weight(const vfb_dem *s, double *mean, double *max);

/* Random insertion without overlap into [0,lx] x [0,ly] x [z0, z1] (GSL mt19937).
 * Returns the number inserted (may be fewer than n when the region is full). */
int vfb_dem_insert_random(vfb_dem *s, int n, double d, double d_spread, double z0, double z1,
                          unsigned long seed, double gap);
/* A jittered simple-cubic lattice from the floor up (spacing d_max (1 + gap);
 * solids fraction about 0.5): a dense start that settles in a few ms. */
int vfb_dem_insert_lattice(vfb_dem *s, int n, double d, double d_spread, unsigned long seed,
                           double gap);
/* Check a set of particles: overlaps beyond tol x the smaller diameter and
 * particles outside the box. Returns -1 if fine, else the index of the first
 * offending particle, with `why` filled. */
int vfb_dem_check_state(const vfb_dem *s, double tol, char *why, size_t n);

/* ---- gas coupling pieces (separate so that a coupled solver can reuse them) ---- */
/* eps_s by the cell-volume method: each particle's whole volume goes to the
 * cell holding its centre; eps_s = sum V_p / (dx dz Ly). */
void vfb_dem_eps_s_cells(const vfb_dem *s, int nx, int nz, double dx, double dz, double *eps_s);
/* Drag on one particle from the continuum coefficient beta (Gidaspow):
 * F = beta V_p (u_g - v_p) / eps_s, with beta = vfb_drag_beta(eps_g, |u_g - v_p|) of the cell.
 * For eps_s -> 0 beta/eps_s has a finite limit (Wen-Yu); eps_s is floored at VFB_EPS_S_TINY. */
void vfb_dem_drag_force(int drag_model, double rho_g, double mu_g, double d_p, double eps_s,
                        const double u_g[3], const double v_p[3], double f[3]);

/* The gas force on every particle, F = drag + (-V_p dp/dz) with the gas of
 * `gas` (uniform, or per cell for a column gas), into s->f_gas (allocated on
 * the first call). Called once per gas step: the DEM sub-steps hold it, as
 * CFD-DEM codes do. VFB_ENOMEM when the array cannot be allocated. */
int vfb_dem_gas_forces(vfb_dem *s, const vfb_dem_gas *gas);

/* Column gas: each column of cells carries the superficial flux U straight
 * up, u_g,z = U / eps_g per cell; the gas momentum balance without inertia,
 * 0 = -eps_g dp/dz - f_d - eps_g rho_g g, with f_d the drag per unit volume on
 * the particles of the cell, gives the pressure gradient each particle feels
 * (-V_p dp/dz). No lateral gas flow: a stand-in until the tfm2d gas solver is
 * coupled. Updates gas->eps_s, u_gz, dpdz (call every dt_cfd). */
void vfb_dem_gas_column_update(const vfb_dem *s, vfb_dem_gas *gas, double u_superficial, double g);

/* Checkpoint: the whole engine state (particles, the Verlet list with its
 * tangential history, the forces of the last evaluation, the gas force held),
 * so that a run read back continues bit for bit. Binary, this machine's
 * byte order. Read into an engine made by vfb_dem_init with the same scene
 * (cap >= the particles saved). VFB_EIO / VFB_EINVAL with a message. */
int vfb_dem_state_write(const vfb_dem *s, FILE *f);
int vfb_dem_state_read(vfb_dem *s, FILE *f);

/* Particle CSV: header "x y z vx vy vz d" (commas or spaces), one particle a line. */
int vfb_dem_read_csv(const char *path, double **rows, int *n);
int vfb_dem_write_csv(const vfb_dem *s, const char *path);
/* Legacy VTK polydata: points with velocity, radius, contact force over weight. */
int vfb_dem_write_vtk(const vfb_dem *s, const char *path);
/* The same as VTK XML polydata (.vtp, src/core/vtk_xml.h; fmt: a
 * vfb_out_format): Points, PointData velocity, radius, force_over_weight. */
int vfb_dem_write_vtp(const vfb_dem *s, const char *path, const vfb_out_format *fmt);
/* Read one back (legacy .vtk, or .vtp by its name): 4 values a particle
 * (x, z, radius, force_over_weight). */
int vfb_dem_read_vtk(const char *path, double **xzrf, int *n, double *time);

#endif
