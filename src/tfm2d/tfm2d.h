/**
 * # The two-fluid (Euler-Euler) solver of the vibrated bed, 2D
 *
 * Two interpenetrating incompressible phases on a staggered (MAC) grid
 * (grid2d.h): eps_s and the pressures at cell centres, velocities on the
 * faces. Periodic in x; at z = 0 the distributor (gas in at U(t), a wall for
 * the solids); at the top an outlet at p = p_atm (gauge 0) that the solids
 * cannot cross, where gas flowing back in enters at the total pressure
 * p_atm - rho_g w^2/2 (tfm2d.outlet_backflow). Walls are free-slip for both
 * phases. Vibration enters as the oscillating gravity g(t) of the plate
 * frame (closures/flow.h).
 *
 * ## One time step (algorithm; notebooks-c/04-two-fluid.c explains why)
 *
 * Each step has its file in src/tfm2d/ (named in brackets); state.c holds
 * the state and its copies for a retry, step.c the tries, their checks and
 * the dt control, diagnostics.c and checkpoint.c the rest.
 * 1. [cell_closures.c] Cell closures from eps_s^n and the strain of u_s^n: algebraic Theta,
 *    Lun et al. pressure and viscosities, the scene's frictional model;
 *    p_s = p_kin + p_f, c = dp_s/deps_s at fixed strain; mu_s capped at
 *    tfm2d.mu_s_max.
 * 2. [predictor.c] Solids momentum predictor u_s*: implicit in the viscous stress (the
 *    normal and the shear derivative of each component implicit, the cross
 *    derivatives explicit, as MFiX), implicit in drag against u_g^n, old
 *    pressures. Two multigrid solves (x and z components).
 * 3. [faces.c] Per face, the 2 x 2 momentum system of both phases with the drag
 *    implicit (partial elimination), viscous force of u_s*, gravity,
 *    upwind advection:  u_k = uhat_k - G_k grad p - H_k grad phi, where
 *    phi = p_s^{n+1} - p_s^n.
 * 4. [solids_pressure.c] The solids continuity with the solids pressure implicit through
 *    dp_s/deps_s (phi = c (eps^{n+1} - eps^n), Newton iterations): with the
 *    mixture flux J held at its latest value, the gas pressure is eliminated
 *    face by face, which gives the drag-limited solids mobility
 *    E = e (1-e) eps_g / (det A K) ~ eps_s eps_g^2 / beta. One multigrid
 *    solve (Helmholtz) per Newton iteration.
 * 5. [gas_pressure.c] The pressure equation: div(eps_s u_s + eps_g u_g) = 0 with the face
 *    fractions of the transport, a variable-coefficient Poisson equation
 *    (multigrid), Neumann (flux U) at the distributor, Dirichlet at the top.
 * 6. [transport.c] Velocities, fluxes F = e u_s with e the TVD (van Leer or Superbee) face
 *    value of eps_s^n upwind of u_s*, and the conservative update
 *    eps^{n+1} = eps^n - dt div F (solids mass exact to round-off).
 * Steps 4-6 repeat `tfm2d.outer_iterations` times with J updated.
 * The front and back walls (tfm2d.wall_friction; the SI's runs were D = 2 mm
 * deep between them), depth-averaged, in steps 2 and 3, implicit as a
 * coefficient k_w u_s^{n+1} on the diagonal, so that they brake but never
 * reverse a velocity. `coulomb`: the stress tan(phi_w) p_s of both walls,
 * k_w = 2 tan(phi_w) p_s^n / (D max(|u_s^n|, tfm2d.wall_slip_velocity)).
 * `johnson_jackson` (the paper scenes'): MFiX's partial slip, the same
 * frictional part with sigma_f the model's p_c (Schaeffer: p_f) plus the
 * collisional 2 F2 / D, F2 = (pi sqrt3 / 6) phi' rho_s (eps_s / eps_s,max)
 * g0 sqrt(Theta) (cell_closures.c, jj_wall_row), with the walls' slip work
 * and dissipation in step 7. Optionally the gas: the plane Poiseuille
 * stress of a gap D, -eps_g 12 mu_g u_g / D^2, implicit in the same way.
 * 7. [theta.c] Only with kinetic.theta = pde: the granular-temperature equation
 *      (3/2)[d(eps_s rho_s Theta)/dt + div(eps_s rho_s u_s Theta)]
 *        = (-p_kin I + tau_kin):grad u_s + div(k_s grad Theta) - gamma - 3 beta Theta
 *    (Lun et al. as MFiX LUN_1984, docs/closures.md section 5; friction produces
 *    nothing; no slip production) with eps_s^{n+1}, u_s^{n+1} and the step's
 *    fluxes: upwind advection with the outflow implicit and the inflow of
 *    Theta^n explicit (conservative and positive), conduction implicit
 *    (multigrid), the dissipation linearized by Newton about Theta^n
 *    (gamma ~ 1.5 gamma^n Theta / Theta^n - 0.5 gamma^n), the drag damping
 *    and the expansion work implicit, the shear production and the
 *    compression work explicit. All explicit parts are >= 0 and the matrix
 *    is an M-matrix, so Theta stays >= 0; it is capped at tfm2d.theta_max.
 *    Steps 1-6 then use this Theta (no algebraic Theta).
 * [step.c] The step is rejected and retried with dt/2 (logged) when a solve fails, a
 * value is not finite, eps_s leaves [-1e-9, eps_cap], a cell without
 * frictional support closes more than tfm2d.compaction_reject of its gap to
 * eps_cap, or the CFL number exceeds its bound; below dt_min the run stops
 * with time, cell, variable, and a hint.
 */
#ifndef VFB_TFM2D_H
#define VFB_TFM2D_H

#include "closures/closures.h"
#include "closures/flow.h"
#include "core/scene.h"
#include "grid2d/grid2d.h"
#include "grid2d/multigrid.h"

#include <stdbool.h>
#include <stdio.h>

enum { VFB_TFM2D_NPHASES = 8 };
/* the phase names, in the order of vfb_tfm2d.phase_s */
extern const char *const vfb_tfm2d_phase_names[VFB_TFM2D_NPHASES];

typedef enum { VFB_LIMITER_UPWIND, VFB_LIMITER_VAN_LEER, VFB_LIMITER_SUPERBEE } vfb_limiter;

typedef struct {
  int nx, nz;
  double h;             /* cell size [m] */
  double width, height; /* domain [m] */
  double rho_s, rho_g, mu_g;
  vfb_drag_model drag;
  vfb_drag_params dragp;
  vfb_kinetic_params kin;
  vfb_friction_model friction;
  vfb_friction_params fric;
  vfb_flow flow;
  vfb_vibration vib;
  double bed_height, eps_s_init;
  double dt_max, dt_min, dt_init; /* [s] */
  double cfl;                     /* max |u_s| dt / h */
  double dt_compaction;     /* fraction of a cell's gap to eps_s_cap a step may close (0: off) */
  double compaction_reject; /* retry a step in which a cell without friction closed more than
                               this fraction of its gap to eps_s_cap (0: off) */
  int outer_iterations, newton_iterations;
  double mg_rtol;            /* gas pressure and Theta solves */
  double mg_rtol_inner;      /* predictor solves */
  double newton_linear_rtol; /* the linear solve of each Newton iteration (inexact Newton) */
  double newton_tol;         /* Newton converged: p_s mismatch below this fraction of W */
  int mg_max_iter;
  int mg_cycle;   /* gas-pressure preconditioner: 1 V-cycle, 2 W-cycle (tfm2d.gas_cycle) */
  int mg_w_depth; /* coarse levels its W-cycle visits twice, 0 all (tfm2d.gas_w_depth) */
  bool outlet_total_pressure; /* backflow enters at p_atm - rho_g w^2/2 (tfm2d.outlet_backflow) */
  double mu_s_max;            /* cap of the solids shear viscosity [Pa s] */
  double theta_max;           /* cap of the algebraic Theta [m^2/s^2] */
  double init_noise;          /* relative random perturbation of the initial eps_s */
  unsigned long seed;         /* its seed (run.seed) */
  double eps_s_cap;           /* overpacking bound (computed) */
  vfb_limiter limiter;
  bool implicit_solids_pressure; /* false: p_s explicit (for the lesson) */
  bool implicit_viscous;         /* false: solids viscous stress explicit (lesson) */
  double weight_per_area;        /* (rho_s - rho_g) g0 eps_s H [Pa] */
  bool theta_pde;                /* kinetic.theta = pde: the transport equation of Theta */
  double theta_init;             /* its initial value [m^2/s^2] (kinetic.theta_init) */
  bool wall_friction;            /* tfm2d.wall_friction != none: depth-averaged front/back walls */
  bool wall_jj;                  /* ... = johnson_jackson (else coulomb) */
  bool wall_gas_friction;        /* and the gas no-slip term 12 mu_g / D^2 */
  double specularity;            /* Johnson-Jackson specularity phi' (tfm2d.wall_specularity) */
  double e_wall;                 /* particle-wall restitution e_w (tfm2d.wall_restitution) */
  double tan_phi_w;              /* tan(material.phi_w_deg) */
  double depth;                  /* domain.depth D [m] */
  double wall_slip;              /* tfm2d.wall_slip_velocity: Coulomb regularization [m/s] */
} vfb_tfm2d_params;

/* The solver (its state is private to the stage: tfm2d_internal.h; the
 * accessors below give what tests, lessons and the run driver need). */
typedef struct vfb_tfm2d vfb_tfm2d;

/* ---- accessors (tests, lessons, the run driver) */
const vfb_tfm2d_params *vfb_tfm2d_params_of(const vfb_tfm2d *S);
/* The parameters, to change a bound or a switch between steps (tests,
 * lessons); what vfb_tfm2d_create derived from them is not recomputed. */
vfb_tfm2d_params *vfb_tfm2d_params_edit(vfb_tfm2d *S);
const vfb_grid2d *vfb_tfm2d_grid(const vfb_tfm2d *S);
double vfb_tfm2d_time(const vfb_tfm2d *S); /* [s] */
/* The fields a test or a lesson reads or sets (grid2d layout; cells, x- or
 * z-faces as named). The velocities and fluxes are double-buffered: a
 * pointer holds until the next step. */
typedef enum {
  VFB_TFM2D_EPS_S,       /* eps_s (cells) */
  VFB_TFM2D_EPS_S_OLD,   /* eps_s^n of the step (cells) */
  VFB_TFM2D_P_G,         /* gas pressure, gauge [Pa] (cells) */
  VFB_TFM2D_P_S,         /* solids pressure [Pa] (cells) */
  VFB_TFM2D_THETA,       /* granular temperature [m^2/s^2] (cells) */
  VFB_TFM2D_FR_RATIO,    /* p_f / p_c of the lagged strain (cells; NaN where not computed) */
  VFB_TFM2D_BETA_CELL,   /* cell drag coefficient [kg/(m^3 s)] (Theta PDE) */
  VFB_TFM2D_WALL_SN,     /* Johnson-Jackson frictional normal stress [Pa] (cells) */
  VFB_TFM2D_WALL_KC,     /* Johnson-Jackson collisional coefficient [kg/(m^2 s)] (cells) */
  VFB_TFM2D_U_S_X,       /* solids velocity (x-faces) [m/s] */
  VFB_TFM2D_U_G_X,       /* gas velocity (x-faces) [m/s] */
  VFB_TFM2D_U_S_Z,       /* solids velocity (z-faces) [m/s] */
  VFB_TFM2D_U_G_Z,       /* gas velocity (z-faces) [m/s] */
  VFB_TFM2D_FLUX_S_X,    /* solids volume flux eps_s u_s of the step (x-faces) [m/s] */
  VFB_TFM2D_FLUX_S_Z,    /* the same on the z-faces */
  VFB_TFM2D_WALL_COEF_X, /* implicit wall coefficient of the solids (x-faces) [kg/(m^3 s)] */
  VFB_TFM2D_WALL_COEF_Z  /* the same on the z-faces */
} vfb_tfm2d_field_id;
double *vfb_tfm2d_field(vfb_tfm2d *S, vfb_tfm2d_field_id id);
const double *vfb_tfm2d_field_const(const vfb_tfm2d *S, vfb_tfm2d_field_id id);
/* The counters of a run. */
typedef struct {
  double t, dt, dt_prev;  /* time, the next try's dt and the last accepted one [s] */
  long steps, rejected;   /* accepted steps, retried tries */
  long mg_iterations;     /* CG iterations of the last step (all solves) */
  long mg_iterations_all; /* since start */
  long newton_iterations_all, outer_extra;
  double gas_rhs_norm;               /* ||h div J0||_2 of the last gas pressure solve [m^2/s] */
  double solids_volume0;             /* initial sum eps_s h^2 [m^2] */
  double phase_s[VFB_TFM2D_NPHASES]; /* wall time by phase (vfb_tfm2d_phase_names) [s] */
  long cg_by_phase[VFB_TFM2D_NPHASES];
} vfb_tfm2d_counters;
vfb_tfm2d_counters vfb_tfm2d_counters_of(const vfb_tfm2d *S);
/* Called with each back-off as it happens (NULL: none). */
void vfb_tfm2d_set_note(vfb_tfm2d *S, void (*note)(void *note_ctx, const char *text),
                        void *note_ctx);
/* The scene identity a checkpoint carries and must match on reading
 * (vfb_scene_identity; NULL for none); the string must outlive S. */
void vfb_tfm2d_set_identity(vfb_tfm2d *S, const char *identity);

/* Parameters from a scene (VFB_EINVAL with a message when something does not fit). */
int vfb_tfm2d_params_from_scene(const vfb_scene *sc, vfb_tfm2d_params *P);
/* A solver with the bed of the parameters at rest (uniform eps_s_init below
 * bed_height, gas at its inflow velocity). NULL when out of memory. */
vfb_tfm2d *vfb_tfm2d_create(const vfb_tfm2d_params *P);
void vfb_tfm2d_free(vfb_tfm2d *S);
/* Advance by one accepted step of at most t_stop - t (adaptive dt, retries).
 * On failure: VFB_ESOLVER with time, cell, variable and a hint
 * (vfb_last_error()), the state is that of the last accepted step. */
int vfb_tfm2d_step(vfb_tfm2d *S, double t_stop);
/* The granular-temperature equation over one step dt (kinetic.theta = pde),
 * called by the step after the eps_s update: from theta^n, eps_n -> eps, the
 * solids face fluxes xF/zF, the velocities us/ws and the cell drag
 * coefficient beta_c of the step, the new theta (implicit; >= 0). Public for
 * the tests. VFB_ESOLVER when a solve fails or a value is not finite. */
int vfb_tfm2d_theta_solve(vfb_tfm2d *S, double dt);
/* The predictive dt limit by compaction after an accepted step of size dt
 * (tfm2d.dt_compaction; INFINITY when off): eps holds the new state, eps_n
 * the old one. Uses the scratch buffer buf_f2 (free between steps). */
double vfb_tfm2d_compaction_dt(const vfb_tfm2d *S, double dt);
/* tfm2d.compaction_reject: did cell (i, j), without frictional support in
 * the try just made, close more than that fraction of its gap eps_s_cap -
 * eps_s^n (eps holds the try's state, eps_n eps^n)? Such a try is retried
 * with dt/2. */
bool vfb_tfm2d_compacted_unsupported(const vfb_tfm2d *S, int i, int j);
/* Advance to t_end (calls vfb_tfm2d_step). */
int vfb_tfm2d_advance(vfb_tfm2d *S, double t_end);

/* Diagnostics. */
double vfb_tfm2d_solids_volume(const vfb_tfm2d *S); /* sum eps h^2 [m^2 per m depth] */
double vfb_tfm2d_max_eps(const vfb_tfm2d *S, int *ci, int *cj);
/* both in one pass in parallel (the run loop's diagnostics; the volume's
 * sum in another order than vfb_tfm2d_solids_volume's: not to the last bit) */
void vfb_tfm2d_volume_max(const vfb_tfm2d *S, double *volume, double *max_eps);
double vfb_tfm2d_min_eps(const vfb_tfm2d *S);
double vfb_tfm2d_max_us(const vfb_tfm2d *S); /* max |u_s| over solid-laden faces [m/s] */
/* Gas pressure drop from the plate to the outlet minus the gas column
 * rho_g g(t) L_z [Pa], averaged over the width. */
/* ||h div J||_2 over the cells [m^2/s], J = eps_s u_s + eps_g u_g the
 * mixture volume flux of the faces: the gas volume balance, 0 up to the gas
 * pressure solve's tolerance (tfm2d.mg_rtol times gas_rhs_norm). */
double vfb_tfm2d_mixture_imbalance(const vfb_tfm2d *S);
double vfb_tfm2d_plate_dp(const vfb_tfm2d *S);
/* Plate stress: plate_dp + the solids normal stress on the plate [Pa]. */
double vfb_tfm2d_plate_stress(const vfb_tfm2d *S);
/* Vertical force of the front/back walls on the solids in the last step, per
 * plate area [Pa] (upward positive; 0 without wall friction). */
double vfb_tfm2d_wall_force(const vfb_tfm2d *S);
/* Bed weight per area from the solids inventory: (rho_s - rho_g) g0 V / L_x [Pa]. */
double vfb_tfm2d_weight(const vfb_tfm2d *S);
/* Bed height: where the width-averaged eps_s falls below 0.5 eps_s_init [m]. */
double vfb_tfm2d_bed_height(const vfb_tfm2d *S);
/* Cell-centred value of a named field into out (nx*nz, x fastest): eps_s,
 * p_s, theta, u_s_x, u_s_z, u_g_x, u_g_z, p_g. 0 on success. */
int vfb_tfm2d_cell_field(const vfb_tfm2d *S, const char *name, double *out);

/* Checkpoints: the whole state, bit for bit, with the format version, the
 * scene identity (S->identity, and its hash), the file size and a checksum;
 * written to PATH.tmp and renamed when complete. Reading checks them all,
 * then every state field (finite; eps_s and the face fractions in [0, 1],
 * Theta >= 0) and the clock: VFB_EINVAL with what differs, S unchanged
 * until everything has passed. */
int vfb_tfm2d_checkpoint_write(const vfb_tfm2d *S, const char *path, const void *extra,
                               size_t extra_n);
int vfb_tfm2d_checkpoint_read(vfb_tfm2d *S, const char *path, void *extra, size_t extra_n);
/* The checks of reading without a solver (before a run folder is touched):
 * the grid, Theta's equation, the identity and the caller's extra bytes;
 * *t (may be NULL) the checkpoint's time. */
int vfb_tfm2d_checkpoint_verify(const char *path, int nx, int nz, bool theta_pde,
                                const char *identity, size_t extra_n, double *t);

#endif
