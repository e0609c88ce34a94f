/**
 * # tfm2d's private state and the helpers its steps share
 *
 * The solver's struct (public code sees it only through the accessors of
 * tfm2d.h), the constants of the numerics, the inlined per-face and per-cell
 * helpers of the row kernels, and the functions of the steps, each in its
 * own file (the algorithm: tfm2d.h).
 */
#ifndef VFB_TFM2D_INTERNAL_H
#define VFB_TFM2D_INTERNAL_H

#include "tfm2d/tfm2d.h"

#include "core/constants.h"
#include "core/minmax.h"
#include "core/status.h"
#include "core/vectorize.h"

#include <math.h>
#include <omp.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

/* One row of the checks after a try (step.c, check_state): its first
 * failing cell and face (codes, 0 none) and its largest speeds. */
typedef struct {
  int cell, cell_i, face, face_i;
  double v_s, v_g;
} vfb_tfm2d_row_check;

struct vfb_tfm2d {
  vfb_tfm2d_params P;
  vfb_grid2d g;
  /* cell fields */
  double *eps, *eps_n, *p, *ps, *ps_n, *cps, *mu, *lam, *theta, *sds, *divu, *phi;
  double *beta_c, *k_theta; /* cell drag coefficient and granular conductivity (Theta PDE only) */
  double *xW, *zW; /* implicit wall-friction coefficient of the solids on the faces [kg/(m^3 s)] */
  double *wall_sn, *wall_kc; /* Johnson-Jackson walls, per cell: the frictional normal stress
                                [Pa] and the collisional coefficient (pi sqrt3 / 6) phi' rho_s
                                (eps_s / eps_s,max) g0 sqrt(Theta) [kg/(m^2 s)] */
  double *xB, *zB;   /* face drag coefficient of the step (predictor; reused by the face systems) */
  double *xVc, *zVc; /* explicit cross-derivative viscous force of u_s^n on the faces */
  double *xA, *zA;   /* the predictor's solids advection term eps_s rho_s (u.grad) u_s^n (reused
                        by the face systems) */
  /* x-face fields */
  double *us, *ug, *us_star, *jx, *ex;
  double *xs_hat, *xg_hat, *xGs, *xGg, *xHs, *xHg, *xJhat, *xK, *xL, *xF;
  /* z-face fields */
  double *ws, *wg, *ws_star, *jz, *ez;
  double *zs_hat, *zg_hat, *zGs, *zGg, *zHs, *zHg, *zJhat, *zK, *zL, *zF;
  /* saved state for a retried step (theta, where it has its own equation;
     eps and p are kept in eps_n and p_start) */
  double *save;
  size_t save_n;
  /* the other buffers of the state's velocities and fluxes (us, ug, jx, ws,
     wg, jz in that order): a try's velocities() swaps them in and writes the
     new values there, so that a rejected try swaps back instead of every
     step copying the old ones (copy_state) */
  double *vel_other[6];
  bool vel_swapped; /* this try has swapped them */
  vfb_mg *mg_p, *mg_phi, *mg_u, *mg_w;
  double *buf_f, *buf_x;          /* packed rhs / solution */
  double *buf_f2, *buf_x2;        /* the second pair (the z-momentum predictor, solved beside x) */
  double *row_scratch;            /* 3 per row: per-row reductions in a fixed order */
  double *row_pad;                /* nx + 2 per row: a row of a packed field with its x ghosts */
  double *row_sum;                /* 1 per row: vfb_tfm2d_volume_max's sums */
  vfb_tfm2d_row_check *row_check; /* nz + 1 rows: the checks after a try */
  double v_s_max, v_g_max;        /* largest |u_s| (where eps_s > 1e-6), |u_g| of the last check */
  double *p_prev,
      *p_start; /* p of the step before the last (state: checkpointed) and at this try's start */
  double *
      fr_ratio; /* p_f / p_c of the strain of u_s^n (S&S, proposed): the Newton's friction at fixed strain */
  double dt_prev; /* dt of the last accepted step (0 before the first) */
  double t, dt;
  long steps, rejected;
  long mg_iterations; /* CG iterations of the last step (all solves) */
  double
      gas_rhs_norm; /* ||h div J0||_2 of the last gas pressure solve [m^2/s]: its tolerance is mg_rtol times this */
  long mg_iterations_all; /* since start */
  double solids_volume0;  /* initial sum eps h^2 [m^2] */
  char last_note[256];    /* why the last step was retried (empty if not) */
  /* where the wall time goes (omp_get_wtime, accepted and rejected tries), in
     the order of the step: closures, predictor, face systems, solids pressure
     (Newton), gas pressure, velocities + update, Theta, checks */
  double phase_s[VFB_TFM2D_NPHASES];
  long newton_iterations_all;          /* Newton iterations of the solids pressure since start */
  long outer_extra;                    /* outer iterations beyond the first since start */
  long cg_by_phase[VFB_TFM2D_NPHASES]; /* CG iterations by phase since start */
  /* called with each back-off as it happens, e.g. two in one step (may be NULL) */
  void (*note)(void *note_ctx, const char *text);
  void *note_ctx;
  /* the scene identity a checkpoint carries and must match on reading
     (vfb_scene_identity; the caller's, NULL for none) */
  const char *identity;
};

/* loops over fewer cells than this run on one thread (the fork costs more);
   the physics loops do some 100 flops per cell, so they pay from about a
   thousand cells on (the multigrid's sweeps, a few flops per cell, only from
   20,000: multigrid.c) */
#define VFB_OMP_MIN_WORK 1024

#define EPS_FLOOR   1e-6 /* solids fraction floor in the face inertia and drag [-] */
#define C_FLOOR     1e-6 /* floor of dp_s/deps_s [Pa] */
#define EPS_NEG_TOL 1e-9 /* most negative eps_s accepted [-] */
#define GAS_CFL     0.3  /* target max |u_g| dt / h (explicit gas advection; rejected above 1.5x) */
#define EPS_DILUTE  1e-5 /* faces with less solids on both sides carry no solids momentum */

/* ------------------------------------------------------------ helpers */
#define AT(f, i, j) (f)[vfb_grid2d_at(&S->g, (i), (j))]

/* The limiters, the TVD face value and the transported face fraction are
 * written without branches (selects, the same values as the branches), so
 * that the face loops that call them vectorize; called with a constant
 * `lim`, the limiter folds to one formula. */
static inline VFB_ALWAYS_INLINE double limiter(vfb_limiter lim, double r) {
  if (lim == VFB_LIMITER_UPWIND) return 0.0;
  if (lim == VFB_LIMITER_VAN_LEER) return (r + fabs(r)) / (1.0 + fabs(r));
  double a = vfb_min(2.0 * r, 1.0), b = vfb_min(r, 2.0); /* Superbee */
  return vfb_max(0.0, vfb_max(a, b));
}

/* TVD face value from upwind-upwind, upwind, downwind cell values (u where
 * the downwind difference is below 1e-14; the division is then by 1, so
 * that the unused branch raises no floating-point exception). */
static inline VFB_ALWAYS_INLINE double tvd_face(vfb_limiter lim, double uu, double u, double d) {
  double den = d - u;
  bool flat = fabs(den) < 1e-14;
  double r = (u - uu) / (flat ? 1.0 : den);
  double v = u + 0.5 * limiter(lim, r) * den;
  return flat ? u : v;
}

/* The transported face fraction: the TVD value upwind of u; below
 * U_BLEND_M_S the two upwind values are blended linearly, so that a face at
 * rest (u = +-0 by round-off, on a symmetry axis) does not pick a side. The
 * flux e u there is below 1e-9 eps_s m/s either way. */
#define U_BLEND_M_S 1e-9
static inline VFB_ALWAYS_INLINE double face_fraction(double u, double e_from_left,
                                                     double e_from_right) {
  double w = 0.5 + 0.5 * u / U_BLEND_M_S;
  double blend = w * e_from_left + (1.0 - w) * e_from_right;
  return u >= U_BLEND_M_S ? e_from_left : u <= -U_BLEND_M_S ? e_from_right : blend;
}

/* |(a, b)| without hypot's overflow care (velocities are far from overflow;
   hypot costs several times more) */
static inline double fast_hypot(double a, double b) { return sqrt(a * a + b * b); }

/* ------------------------------------------------------------ closures */
/* Strain of a solids velocity field at cell i of a row: tr D, tr(D.D), S:S
 * (u, w: the row's pointers into the x- and z-face fields, s the stride;
 * bottom and top: the row is the first or the last, where du/dz is 0 on the
 * wall, free slip). Written for the closures' vectorized pass. */
static inline VFB_ALWAYS_INLINE void strain_at(const double *u, const double *w, int i, ptrdiff_t s,
                                               double h, bool bottom, bool top, double *tr,
                                               double *tr2, double *sds) {
  double dudx = (u[i + 1] - u[i]) / h;
  double dwdz = (w[i + s] - w[i]) / h;
  /* shear du/dz + dw/dx at the four corners */
  double g = 0;
  for (int a = 0; a <= 1; a++)
    for (int b = 0; b <= 1; b++) {
      const double *uc = u + i + a + b * s, *wc = w + i + a + b * s;
      double dudz = (uc[0] - uc[-s]) / h, dwdx = (wc[0] - wc[-1]) / h;
      dudz = (b == 0 && bottom) || (b == 1 && top) ? 0.0 : dudz; /* free slip */
      g += 0.25 * (dudz + dwdx);
    }
  double dxz = 0.5 * g;
  *tr = dudx + dwdz;
  *tr2 = dudx * dudx + dwdz * dwdz + 2.0 * dxz * dxz;
  *sds = vfb_max(0.0, *tr2 - (*tr) * (*tr) / 3.0);
}

/* the same at cell (i, j) */
static inline void cell_strain(const vfb_tfm2d *S, const double *u, const double *w, int i, int j,
                               double *tr, double *tr2, double *sds) {
  size_t k = vfb_grid2d_at(&S->g, 0, j);
  strain_at(u + k, w + k, i, S->g.stride, S->P.h, j == 0, j + 1 == S->P.nz, tr, tr2, sds);
}

static inline bool critical_state_model(const vfb_tfm2d_params *P) {
  return P->friction == VFB_FRICTION_SRIVASTAVA || P->friction == VFB_FRICTION_PROPOSED;
}

/* p_f/p_c of a strain part: 0 where the strain dilates past the critical
 * state (X < 0 in Eq. S2) */
static inline double cs_fr_ratio(const vfb_cs_strain *cs) { return cs->x >= 0 ? cs->ratio : 0.0; }

/* p_f/p_c of cell (i, j) for the strain tfm2d_closures() stored. tfm2d_closures()
 * computes it (a power of X, Eq. S2) only where p_c can be positive, eps_s^n
 * > eps_s,minf (below, p_c = 0 for both critical-state models), and leaves
 * NaN elsewhere: half the cells of a bubbling bed. Where a Newton iterate or
 * a check needs it there after all (a cell that crossed eps_s,minf in the
 * step), it is computed here from the same stored strain: the same number.
 * With the Theta equation tfm2d_closures() computes it everywhere, since Theta is
 * updated after the eps_s update. */
static inline double fr_ratio_at(const vfb_tfm2d *S, int i, int j) {
  double r = AT(S->fr_ratio, i, j);
  if (!isnan(r)) return r;
  vfb_cs_strain cs;
  vfb_critical_state_strain_n(&S->P.fric, 1, &AT(S->sds, i, j), &AT(S->divu, i, j),
                              &AT(S->theta, i, j), &cs);
  return cs_fr_ratio(&cs);
}

/* The frictional part of p_s and dp_s/deps_s of cell (i, j) at a packing
 * eps, added to the kinetic pk and dpk given (and mu_f where asked for), with
 * the strain that tfm2d_closures() stored for the cell. The critical-state models
 * take p_c and dp_c/deps_s at eps from row_critical_pressure and use the
 * stored p_f/p_c (fr_ratio): the same numbers as the whole model, without
 * its powers in the Newton loop; tfm2d_closures() passes the strain part cs it
 * computed, from which mu_f follows. The other models ignore p_c, dp_c. */
static inline void cell_friction(const vfb_tfm2d *S, int i, int j, double eps,
                                 const vfb_cs_strain *cs, double p_c, double dp_c, double pk,
                                 double dpk, double *ps, double *c, double *mu_f) {
  const vfb_tfm2d_params *P = &S->P;
  if (critical_state_model(P)) {
    double r = p_c > 0 ? fr_ratio_at(S, i, j) : 0.0; /* p_f = 0 where p_c = 0 */
    *ps = pk + p_c * r;
    *c = vfb_max(dpk + dp_c * r, C_FLOOR);
    if (mu_f) *mu_f = vfb_friction_critical_state_at(p_c, dp_c, cs).mu_f;
    return;
  }
  vfb_strain st = {AT(S->sds, i, j), AT(S->divu, i, j), AT(S->theta, i, j)};
  vfb_friction_out fo = vfb_friction(P->friction, &P->fric, eps, &st);
  *ps = pk + fo.p_f;
  *c = vfb_max(dpk + fo.dp_f_deps, C_FLOOR);
  if (mu_f) *mu_f = fo.mu_f;
}

/* the drag and the critical-state closures of a row in blocks of this many
 * values (vfb_drag_beta_n, vfb_critical_state_strain_n, vfb_p_c_proposed_n:
 * libmvec's pow and atan) */
enum { DRAG_BLOCK = 64 };
/* the gas fraction the drag sees at a face or cell of solids fraction eps_f */
static inline VFB_ALWAYS_INLINE double face_eps_g(double eps_f) {
  return 1.0 - vfb_max(eps_f, EPS_FLOOR);
}

/* corner viscosity at (x_i, z_j): mean of the four cells around it */
static inline VFB_ALWAYS_INLINE double mu_corner(const vfb_tfm2d *S, int i, int j) {
  return 0.25 *
         (AT(S->mu, i - 1, j - 1) + AT(S->mu, i, j - 1) + AT(S->mu, i - 1, j) + AT(S->mu, i, j));
}
/* normal-stress coefficient 2 mu + lambda' = 4/3 mu + lambda_b at a cell */
static inline VFB_ALWAYS_INLINE double k_normal(const vfb_tfm2d *S, int i, int j) {
  return 4.0 / 3.0 * AT(S->mu, i, j) + AT(S->lam, i, j);
}
static inline VFB_ALWAYS_INLINE double lam_prime(const vfb_tfm2d *S, int i, int j) {
  return AT(S->lam, i, j) - 2.0 / 3.0 * AT(S->mu, i, j);
}

/* Solids viscous force per volume on x-face (i, j) and z-face (i, j) of (u, w):
 * div of tau = 2 mu D + (lambda_b - 2/3 mu) tr D I, all derivatives of (u,
 * w) (the explicit form, tfm2d.implicit_viscous = false). The implicit form
 * splits it: the predictor's row kernels take the cross derivatives of u_s^n
 * (pred_x_row, pred_z_row), the face systems' the normal and shear
 * derivatives of the face's own component of u_s* (face_x_row, face_z_row). */
static inline VFB_ALWAYS_INLINE double visc_x(const vfb_tfm2d *S, const double *u, const double *w,
                                              int i, int j) {
  double h = S->P.h;
  double txx[2], txz[2];
  for (int a = 0; a < 2; a++) {
    int c = i - 1 + a;
    double dudx = (AT(u, c + 1, j) - AT(u, c, j)) / h, dwdz = (AT(w, c, j + 1) - AT(w, c, j)) / h;
    txx[a] = k_normal(S, c, j) * dudx + lam_prime(S, c, j) * dwdz;
  }
  for (int b = 0; b < 2; b++) {
    int cj = j + b;
    if (cj == 0 || cj == S->P.nz) {
      txz[b] = 0.0;
      continue;
    }
    double dudz = (AT(u, i, cj) - AT(u, i, cj - 1)) / h,
           dwdx = (AT(w, i, cj) - AT(w, i - 1, cj)) / h;
    txz[b] = mu_corner(S, i, cj) * (dudz + dwdx);
  }
  return (txx[1] - txx[0]) / h + (txz[1] - txz[0]) / h;
}
static inline VFB_ALWAYS_INLINE double visc_z(const vfb_tfm2d *S, const double *u, const double *w,
                                              int i, int j) {
  double h = S->P.h;
  double tzz[2], txz[2];
  for (int b = 0; b < 2; b++) {
    int c = j - 1 + b;
    double dudx = (AT(u, i + 1, c) - AT(u, i, c)) / h, dwdz = (AT(w, i, c + 1) - AT(w, i, c)) / h;
    tzz[b] = k_normal(S, i, c) * dwdz + lam_prime(S, i, c) * dudx;
  }
  for (int a = 0; a < 2; a++) {
    int ci = i + a;
    double dudz = (AT(u, ci, j) - AT(u, ci, j - 1)) / h,
           dwdx = (AT(w, ci, j) - AT(w, ci - 1, j)) / h;
    txz[a] = mu_corner(S, ci, j) * (dudz + dwdx);
  }
  return (tzz[1] - tzz[0]) / h + (txz[1] - txz[0]) / h;
}

/* face drag coefficient from the face packing and the slip (the outlet
 * faces; the rows of faces and cells take vfb_drag_beta_n, face_eps_g) */
static inline double face_beta(const vfb_tfm2d *S, double eps_f, double slip) {
  return vfb_drag_beta(S->P.drag, &S->P.dragp, face_eps_g(eps_f), slip);
}

/* Depth-averaged Coulomb friction of the front/back walls (tfm2d.h): the
 * implicit coefficient k_w = 2 tan(phi_w) p_s / (D max(|u_s|, u_reg)) of a
 * face with normal solids stress ps_face and solids speed `speed`. */
static inline double wall_coef(const vfb_tfm2d_params *P, double ps_face, double speed) {
  return 2.0 * P->tan_phi_w * vfb_max(ps_face, 0.0) / (P->depth * vfb_max(speed, P->wall_slip));
}
/* Johnson-Jackson's (jj_wall_row): 2 (F2 + tan(phi_w) sigma_f / max(|u_s|,
 * u_reg)) / D, with F2 and sigma_f the means of the face's two cells */
static inline double wall_coef_jj(const vfb_tfm2d_params *P, double kc_face, double sn_face,
                                  double speed) {
  return wall_coef(P, sn_face, speed) + 2.0 * kc_face / P->depth;
}
/* the gas's: plane Poiseuille flow in a gap D, eps_g 12 mu_g / D^2 (`on`:
 * tfm2d.wall_gas_friction; the face rows pass scalars read before their
 * loops, which then vectorize) */
static inline double wall_coef_gas_of(bool on, double mu_g, double depth, double eps_g) {
  return on ? eps_g * 12.0 * mu_g / (depth * depth) : 0.0;
}
static inline double wall_coef_gas(const vfb_tfm2d_params *P, double eps_g) {
  return wall_coef_gas_of(P->wall_gas_friction, P->mu_g, P->depth, eps_g);
}

static inline void fill_velocity_halos(vfb_tfm2d *S) {
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_XFACE, S->us, VFB_HALO_EVEN, VFB_HALO_EVEN);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_XFACE, S->ug, VFB_HALO_EVEN, VFB_HALO_EVEN);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_ZFACE, S->ws, VFB_HALO_WALL, VFB_HALO_WALL);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_ZFACE, S->wg, VFB_HALO_WALL, VFB_HALO_WALL);
}

/* ------------------------------------------------------------ one try */
typedef struct {
  double g, U, dt;
  int fail_i, fail_j;
  const char *fail_var;
} step_ctx;

/* Schur flux F0 and mobility E at an x-face / z-face (fixed mixture flux J*). */
static inline VFB_ALWAYS_INLINE void schur(double e, double sh, double Gs, double Hs, double Jhat,
                                           double K, double L, double Jstar, double *F0,
                                           double *E) {
  /* without branches (K = 0 on gas-free faces: the division is then by 1, unused) */
  bool coupled = K > 0;
  double Kd = coupled ? K : 1.0;
  double f = e * sh - e * Gs * (Jhat - Jstar) / Kd;
  double m = vfb_max(0.0, e * (Hs - Gs * L / Kd));
  *F0 = coupled ? f : e * sh;
  *E = coupled ? m : 0.0;
}

/* the Schur fluxes and mobilities of a row of faces (row pointers: the loop vectorizes) */
static inline VFB_ALWAYS_INLINE void schur_row(int nx, const double *e, const double *sh,
                                               const double *Gs, const double *Hs,
                                               const double *Jhat, const double *K, const double *L,
                                               const double *Jstar, double *F0, double *E) {
  VFB_SIMD
  for (int i = 0; i < nx; i++)
    schur(e[i], sh[i], Gs[i], Hs[i], Jhat[i], K[i], L[i], Jstar[i], &F0[i], &E[i]);
}

/* the number of state fields: theta is state only when it has its own equation */
#define NSTATE_ALL (S->P.theta_pde ? 9 : 8)
/* state fields 2 .. 7: the velocities and fluxes, double-buffered (vel_other) */
#define NVEL 6

/* one instance of a row kernel per combination of the scene's flags */
#define VFB_FLAG_DISPATCH(call, implicit, wall)                                                    \
  do {                                                                                             \
    if ((implicit) && !(wall))                                                                     \
      call(true, false);                                                                           \
    else if (implicit)                                                                             \
      call(true, true);                                                                            \
    else if (!(wall))                                                                              \
      call(false, false);                                                                          \
    else                                                                                           \
      call(false, true);                                                                           \
  } while (0)

/* ---- the steps, one file each (the algorithm: tfm2d.h) */
/* state.c */
double **tfm2d_state_field(vfb_tfm2d *S, int k, vfb_field_kind *kind);
void tfm2d_swap_velocities(vfb_tfm2d *S);
void tfm2d_copy_velocities_to_other(vfb_tfm2d *S);
void tfm2d_save_state(vfb_tfm2d *S);
void tfm2d_restore_state(vfb_tfm2d *S);
/* cell_closures.c (step 1) */
void tfm2d_row_critical_pressure(const vfb_tfm2d *S, int j, int i0, int n, const double *eps,
                                 double *pc, double *dpc);
void tfm2d_closures(vfb_tfm2d *S);
/* linear_solves.c */
int tfm2d_mg_solve_setup(const vfb_tfm2d *S, vfb_mg *mg, const char *what, const double *f,
                         double *x, double rtol, long *iterations, double *fnorm, bool diag_only);
int tfm2d_mg_solve_f(const vfb_tfm2d *S, vfb_mg *mg, const char *what, const double *f, double *x,
                     double rtol, long *iterations, double *fnorm);
int tfm2d_mg_solve(vfb_tfm2d *S, vfb_mg *mg, const char *what, double *x, double rtol);
/* predictor.c (step 2), faces.c (step 3), solids_pressure.c (step 4),
   gas_pressure.c (step 5), transport.c (step 6) */
int tfm2d_predictor(vfb_tfm2d *S, const step_ctx *C);
void tfm2d_face_systems(vfb_tfm2d *S, const step_ctx *C);
int tfm2d_solids_pressure_solve(vfb_tfm2d *S, const step_ctx *C);
int tfm2d_gas_pressure_solve(vfb_tfm2d *S, const step_ctx *C);
void tfm2d_velocities(vfb_tfm2d *S, const step_ctx *C);
void tfm2d_update_eps(vfb_tfm2d *S, double dt);

#endif
