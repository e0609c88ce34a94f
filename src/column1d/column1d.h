/**
 * # The vibrated column: a 1D two-fluid model integrated by CVODE
 *
 * A vertical column of the paper's bed (SI Table S4: 238 um glass in air),
 * resolved in height z only (upwards from the distributor plate, in the plate
 * frame), integrated as a stiff ODE system (method of lines) by SUNDIALS
 * CVODE: BDF with Newton iterations and SUNDIALS' band matrix and band direct
 * solver (difference-quotient band Jacobian).
 *
 * ## Grid and unknowns
 * N cells of height dz = L/N (L = domain.height); cell i = 0..N-1 spans
 * [i dz, (i+1) dz]; face j = 0..N sits at z = j dz. The unknowns are the
 * solids fraction eps_i in the cells and the solids velocity w_j on the
 * interior faces j = 1..N-1; w_0 = 0 (the plate) and w_N = 0 (a lid at the top
 * of the freeboard, which the bed never reaches in the scenes). They are
 * interleaved so that the Jacobian is banded:
 *
 *     y = [eps_0, w_1, eps_1, w_2, ..., w_{N-1}, eps_{N-1}],  n = 2N - 1
 *     eps_i = y[2i],  w_j = y[2j - 1]
 *
 * Every term below couples an unknown with its neighbours at most two places
 * away in y, so the half-bandwidths are mu = ml = 2 (five diagonals).
 *
 * ## Solids mass (exactly conservative)
 * $$\frac{d\varepsilon_i}{dt} = -\frac{F_{i+1} - F_i}{\Delta z},\quad
 *   F_j = w_j\,\varepsilon_{up(j)},\quad F_0 = F_N = 0$$
 * with first-order upwinding (eps of the cell the solids come from). The sum
 * of eps_i dz is a linear invariant of the ODE; BDF with Newton keeps linear
 * invariants to round-off, so the solids mass is conserved to ~1e-14.
 * Upwinding keeps eps_i >= 0 (a cell that empties decays to zero but never
 * below): the gas gap under a lifted bed and the freeboard above it are just
 * cells with eps_s ~ 0, so lift-off needs no special case.
 *
 * ## Gas: incompressible and quasi-steady
 * At rho_g = 1.2 kg/m^3 the gas inertia is 2000 times smaller than that of
 * the solids and its relaxation time is microseconds, so we drop it (and the
 * gas viscous stress): the gas is quasi-steady. Both phases incompressible in
 * 1D give the volume-flux constraint eps_g w_g + eps_s w_s = U(t) at every
 * height, so that w_g - w = (U - w)/eps_g. The gas momentum balance
 * $$0 = -\varepsilon_g\frac{\partial p_g}{\partial z} - \beta(w_g - w)
 *      - \varepsilon_g\rho_g g(t)$$
 * gives the gas pressure gradient; beta is Gidaspow's drag (closures.h) at
 * the slip |U - w|/eps_g. The gas unknowns are eliminated: the gas pressure
 * drop over the column follows by quadrature, and the gas enters the solids
 * momentum only through the local drag-plus-buoyancy term below.
 *
 * ## Solids momentum (on the faces)
 * With the buoyancy -eps_s dp_g/dz of "model A" and the gas balance inserted:
 * $$\rho_s\varepsilon_s\frac{dw}{dt} = \frac{\beta}{\varepsilon_g^2}(U - w)
 *   - \varepsilon_s(\rho_s - \rho_g)\,g(t) - \frac{\partial\sigma}{\partial z}$$
 * g(t) = 9.81 + (2 pi f)^2 A sin(2 pi f t) (the SI's oscillating gravity in the
 * plate frame). We drop the convective acceleration w dw/dz (the bed moves
 * nearly as a block: small next to the plate accelerations). On face j,
 * eps_s = (eps_{j-1} + eps_j)/2; the solids inertia uses
 * max(eps_s, column1d.eps_s_inertia_floor) so that empty faces stay regular.
 * The drag of a face is eps_s D(eps_pack) (U - w) with the coefficient per
 * unit solids volume D = beta/(eps_s eps_g^2) at the packing of the denser
 * neighbour (a smooth maximum, width VFB_COLUMN_PACK_WIDTH): the solids of a
 * partly filled surface cell sit packed as in the bed (model.c).
 *
 * sigma is the solids normal stress (compression positive) in each cell:
 * $$\sigma = p_{kin}(\varepsilon_s,\Theta) + p_f - \nu_n\,\frac{\partial w}{\partial z},\quad
 *   \nu_n = \tfrac43\mu_{kin} + \eta\mu_b + c_f\,\mu_f$$
 * p_kin, mu_kin, eta mu_b: Lun et al. (1984) with the algebraic Theta;
 * p_f, mu_f: the frictional model of the scene. The normal viscous stress is
 * tau_zz = 2 mu D_zz + lambda tr D with lambda = eta mu_b - (2/3) mu (kinetic;
 * MFiX) and lambda_f = -(2/3) mu_f (S&S, proposed: c_f = 4/3) or lambda_f = 0
 * (Schaeffer as MFiX codes it: c_f = 2). nu_n is capped at
 * column1d.nu_n_max (the stiffness of mu_f ~ p_f/zeta_min at rest).
 *
 * ## The 1D strain rate
 * For a 1D compression or dilation w(z): D = sym(grad u_s) = diag(0, 0, dw/dz),
 * tr D = dw/dz, tr(D.D) = (dw/dz)^2, and the deviatoric double-dot
 * $$\mathbf S:\mathbf S = \mathrm{tr}(D\cdot D) - \tfrac13(\mathrm{tr}D)^2
 *   = \tfrac23\Big(\frac{dw}{dz}\Big)^2,\qquad
 *   \dot\gamma = \sqrt{2\,\mathbf S:\mathbf S} = \tfrac{2}{\sqrt3}\Big|\frac{dw}{dz}\Big|$$
 * A bed at rest has S:S = 0, Theta = 0: only the packing parts of the
 * frictional pressures hold it (Schaeffer's P*, S&S's p_c, the proposed
 * model's A_pc term above eps_s,max - delta).
 *
 * ## Plate stresses and diagnostics
 * The gas pressure drop over the column (gas hydrostatics removed) is the
 * quadrature of beta (U - w)/eps_g^2 on the faces plus the two half cells at
 * the ends; the solids stress on the plate is sigma_0 plus the half cell
 * below the cell centre. In a bed at rest Delta p_g + sigma_plate equals the
 * bed weight per area W = (rho_s - rho_g) g int eps_s dz exactly.
 *
 * ## Stiffness
 * The frictional pressure makes the system stiff: a packed cell carries an
 * elastic wave of speed c = sqrt(dp_f/deps_s / rho_s); its eigenvalues
 * reach ~ c/dz, and the frictional viscosity adds ~ nu_n/(rho_s eps_s dz^2).
 * BDF is stable for them; the band LU makes each Newton step O(n).
 *
 * ## Checks while integrating
 * After every output sample: no NaN, and eps_s <= eps_s_cap (the packing at
 * which p_f of a bed at rest reaches column1d.cap_factor times W). Either ends
 * the run with the time, the cell, the variable and a hint.
 */
#ifndef VFB_COLUMN1D_H
#define VFB_COLUMN1D_H

#include "closures/closures.h"
#include "closures/flow.h"
#include "core/scene.h"

#include <stdio.h>

/* Width of the smooth maximum of neighbouring packings in the face drag [-]. */
#define VFB_COLUMN_PACK_WIDTH 0.01

/* Everything the right-hand side needs. */
typedef struct {
  int n_cells;         /* N [-] */
  double length;       /* column height L [m] */
  double dz;           /* L/N [m] */
  double rho_s, rho_g; /* [kg/m^3] */
  double bed_height;   /* initial bed height [m] */
  double eps_s_init;   /* initial packing [-] */
  double eps_floor;    /* solids-inertia floor [-] */
  double nu_n_max;     /* cap of the normal viscosity [Pa s] */
  double rtol, atol;   /* CVODE tolerances */
  long max_steps;      /* CVODE steps per output interval */
  double cap_factor;   /* eps_s_cap: p_f = cap_factor W */
  double eps_s_cap;    /* [-] (1 for friction none) */
  double weight;       /* W [Pa] (from the initial state) */
  vfb_drag_model drag_model;
  vfb_drag_params drag;
  vfb_kinetic_params kin;
  vfb_friction_model fric_model;
  vfb_friction_params fric;
  double c_f; /* normal-viscosity factor of mu_f (4/3 or 2) */
  vfb_flow flow;
  vfb_vibration vib;
} vfb_column;

/* Fill `col` from a scene, flow (U_mf included) resolved by the caller. */
int vfb_column_from_scene(const vfb_scene *sc, const vfb_flow *flow, vfb_column *col);
/* Number of ODE unknowns 2N - 1. */
static inline int vfb_column_size(const vfb_column *c) { return 2 * c->n_cells - 1; }
/* Initial state: eps_s_init below bed_height (partial top cell), at rest. */
void vfb_column_initial(const vfb_column *c, double *y);
/* dy/dt at t (returns 0; non-finite input gives non-finite output). */
int vfb_column_rhs(const vfb_column *c, double t, const double *y, double *ydot);

/* Diagnostics of a state. */
typedef struct {
  double u;           /* U(t) [m/s] */
  double g;           /* g(t) [m/s^2] */
  double dp_gas;      /* plate gas pressure drop, gas hydrostatics removed [Pa] */
  double sigma_plate; /* solids normal stress on the plate [Pa] */
  double mass;        /* int eps_s dz [m] (solids volume per area) */
  double surface;     /* bed surface height (eps_s falls below half its max) [m] */
  double bottom;      /* lowest height where eps_s exceeds half its max [m] */
  double eps_mean;    /* mass / (surface - bottom) [-] */
  double max_eps;     /* [-] */
  int max_cell;       /* where [-] */
  double bed_speed;   /* max |w_s| on faces inside the bed (both cells >= max_eps/2) [m/s] */
  long steps;         /* CVODE steps so far (set by the integrator) */
} vfb_column_diag;
void vfb_column_diagnose(const vfb_column *c, double t, const double *y, vfb_column_diag *d);
/* Solids normal stress sigma of cell i [Pa]. */
double vfb_column_sigma(const vfb_column *c, const double *y, int i);

/* ---- integration ---- */
typedef struct {
  long steps, rhs_evals, rhs_evals_jac, jac_evals, nonlin_iters, nonlin_fails, err_fails;
  double wall_s;
} vfb_column_stats;

/* Called at each sample time (t, state, diagnostics); nonzero stops the run. */
typedef int (*vfb_column_sample_fn)(void *user, double t, const double *y,
                                    const vfb_column_diag *d);

typedef struct {
  double t_end;                /* [s] */
  double sample_interval;      /* [s] */
  vfb_column_sample_fn sample; /* may be NULL */
  void *user;
  const double *y0; /* initial state (NULL: vfb_column_initial) */
  double t0;        /* start time [s] (0, or a checkpoint's time) */
} vfb_column_integration;

/* Integrate; on failure the message (vfb_last_error) names t, the cell or the
 * CVODE flag, and the samples delivered so far stay valid. y_end (may be NULL,
 * size 2N-1) receives the last good state. */
int vfb_column_integrate(const vfb_column *c, const vfb_column_integration *in, double *y_end,
                         vfb_column_stats *stats);

/* ---- speed against accuracy ---- */
/* Run `c` to t_end and keep eps_s(z) at the samples t0, t0 + dt, ..., t_end:
 * *profiles (malloc'ed, nsamples x N, sample-major). */
int vfb_column_window(const vfb_column *c, double t_end, double t0, double dt, double **profiles,
                      int *nsamples, vfb_column_stats *stats);
/* The space-time L1 error of eps_s of an n-cell run against a reference of
 * n_ref cells (n_ref a multiple of n; the reference is averaged onto the
 * coarse cells): mean over samples and height of |eps_s - eps_ref| [-]. */
double vfb_column_window_error(const double *a, int n, const double *ref, int n_ref, int nsamples);

/* ---- figures (figures.c) ---- */
/* column1d.gp/png in a run folder: map of the last two cycles (period > 0)
 * or of the whole run, Delta p/W and the surface under it. */
int vfb_column1d_figures(const vfb_column *c, const char *dir, double t_end, double period);
/* Runs (folders of `vfb run`) side by side: OUT/NAME.gp, NAME.png, data. */
int vfb_column1d_compare(int nrun, char *const *runs, const char *out, const char *name);

/* ---- the U_mf procedure ---- */
typedef struct {
  double u_mf;             /* measured: where the fixed-bed and fluidized branches meet [m/s] */
  double eps_s_mf;         /* mean packing of the bed there [-] */
  double weight;           /* W [Pa] */
  double slope, intercept; /* the fixed-bed line dp = intercept + slope U [Pa s/m, Pa] */
  int npoints;             /* samples of the ramp */
  double *u, *dp, *eps_mean, *speed; /* samples (owned; vfb_umf_result_free) */
  vfb_column_stats stats;
} vfb_umf_result;

/* Ramp U linearly from u_start down to 0 over ramp_time in column `c`
 * (its flow is replaced) and measure U_mf. */
int vfb_column_umf(const vfb_column *c, double u_start, double ramp_time, vfb_umf_result *r);
/* Measure U_mf from samples r->u, r->dp, r->eps_mean, r->speed (npoints) of a
 * decreasing ramp; `weight` W [Pa]. */
int vfb_umf_analyze(vfb_umf_result *r, double weight);
void vfb_umf_result_free(vfb_umf_result *r);
/* flow.u_mf_model = auto: U_mf (and the packing there) measured by slowly
 * lowering U in a coarse column of the scene's material and model. */
int vfb_umf_auto(const vfb_scene *sc, double *u_mf, double *eps_s_mf);
/* The scene's flow for any stage: U_mf measured (vfb_umf_auto) when
 * flow.u_mf_model = auto, else the closures' (vfb_flow_from_scene). */
int vfb_column1d_flow_from_scene(const vfb_scene *sc, vfb_flow *flow);

#endif
