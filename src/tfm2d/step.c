/**
 * # tfm2d: One accepted step: the tries, their checks, the retries and the dt control
 * (the algorithm: tfm2d.h)
 */
#include "tfm2d/tfm2d_internal.h"

#include "core/run.h"

#include <stdio.h>
#include <string.h>

/* Whether eps_F = eps^n - dt div F of the present solids fluxes overpacks a
 * cell (above eps_s_cap) or differs from the Newton's eps_N (kept in eps, its
 * slope in cps) by an estimated p_s mismatch c |eps_F - eps_N| above tol. */
static bool flux_inconsistent(vfb_tfm2d *S, double dt, double tol) {
  int nx = S->P.nx, nz = S->P.nz;
  double h = S->P.h, cap = S->P.eps_s_cap;
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 0; j < nz; j++) {
    double bad = 0;
    for (int i = 0; i < nx; i++) {
      double out = AT(S->xF, i + 1, j) - AT(S->xF, i, j) + AT(S->zF, i, j + 1) - AT(S->zF, i, j);
      double ef = AT(S->eps_n, i, j) - dt * out / h;
      if (ef > cap || !(AT(S->cps, i, j) * fabs(ef - AT(S->eps, i, j)) <= tol)) bad = 1;
    }
    S->row_scratch[3 * j] = bad;
  }
  for (int j = 0; j < nz; j++)
    if (S->row_scratch[3 * j] != 0) return true;
  return false;
}

/* One try of a step of size dt; on failure the reason in S->last_note. */
const char *const vfb_tfm2d_phase_names[VFB_TFM2D_NPHASES] = {
    "closures",     "predictor", "face_systems", "solids_pressure",
    "gas_pressure", "update",    "theta",        "checks"};

/* charge the time since *t0 (and the CG iterations since *it0) to phase k */
static void phase_end(vfb_tfm2d *S, int k, double *t0, long *it0) {
  double t1 = vfb_wall_time();
  S->phase_s[k] += t1 - *t0;
  S->cg_by_phase[k] += S->mg_iterations - *it0;
  *t0 = t1;
  *it0 = S->mg_iterations;
}

static int step_try(vfb_tfm2d *S, double dt, step_ctx *C) {
  const vfb_tfm2d_params *P = &S->P;
  double t0 = vfb_wall_time();
  long it0 = 0;
  C->dt = dt;
  C->g = vfb_gravity(&P->vib, S->t + dt);
  C->U = vfb_flow_u(&P->flow, S->t + dt);
  C->fail_var = NULL;
  S->mg_iterations = 0;
  /* eps_n and p_start hold eps^n and p^n (save_state, restore_state) */
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->eps, VFB_HALO_EVEN, VFB_HALO_EVEN);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->eps_n, VFB_HALO_EVEN, VFB_HALO_EVEN);
  vfb_grid2d_fill_halo(&S->g, VFB_FIELD_CELL, S->p, VFB_HALO_EVEN, VFB_HALO_ODD);
  fill_velocity_halos(S);
  tfm2d_closures(S);
  phase_end(S, 0, &t0, &it0);
  int st = tfm2d_predictor(S, C);
  phase_end(S, 1, &t0, &it0);
  if (st) return st;
  tfm2d_face_systems(S, C);
  phase_end(S, 2, &t0, &it0);
  vfb_grid2d_zero(&S->g, VFB_FIELD_CELL, S->phi);
  /* eps holds eps^n here; later outer iterations go on from the Newton
     iterate (ps and cps hold p_s and dp_s/deps_s there) */
  for (int outer = 0; outer < P->outer_iterations; outer++) {
    st = tfm2d_solids_pressure_solve(S, C);
    phase_end(S, 3, &t0, &it0);
    if (st) return st;
    st = tfm2d_gas_pressure_solve(S, C);
    phase_end(S, 4, &t0, &it0);
    if (st) return st;
    tfm2d_velocities(S, C);
    /* the halos of the buffers just written (else they would hold those of
       two steps before until the next try fills them; a checkpoint holds
       them) */
    fill_velocity_halos(S);
    vfb_grid2d_fill_halo(&S->g, VFB_FIELD_XFACE, S->jx, VFB_HALO_EVEN, VFB_HALO_EVEN);
    vfb_grid2d_fill_halo(&S->g, VFB_FIELD_XFACE, S->xF, VFB_HALO_EVEN, VFB_HALO_EVEN);
    phase_end(S, 5, &t0, &it0);
    /* another pass only where the solids fluxes after the gas pressure (the
       Newton held the old mixture flux) would overpack a cell or miss the
       Newton's p_s by more than ten times its tolerance */
    if (outer + 1 < P->outer_iterations) {
      if (!flux_inconsistent(S, dt, 10.0 * P->newton_tol * P->weight_per_area)) break;
      S->outer_extra++;
    }
  }
  tfm2d_update_eps(S, dt);
  phase_end(S, 5, &t0, &it0);
  if (P->theta_pde) {
    st = vfb_tfm2d_theta_solve(S, dt);
    phase_end(S, 6, &t0, &it0);
  }
  return st;
}

/* Checks after a try: finite, bounded, CFL. Returns 0 when accepted.
 * Rows in parallel; each row keeps its first failure and its largest
 * speeds, and the rows are then read in order: the cell reported is the
 * first in row-major order, as a serial scan finds it, on any number of
 * threads. The largest speeds are kept for cfl_dt (S->v_s_max, v_g_max). */
enum {
  CHK_OK,
  CHK_EPS_NAN,
  CHK_P_NAN,
  CHK_OVERPACK,
  CHK_NEGATIVE,
  CHK_UNSUPPORTED,
  CHK_W_NAN,
  CHK_WG_NAN,
  CHK_U_NAN,
  CHK_UG_NAN
};

/* A cell without frictional support in this step (p_f/p_c < 1/2 from the
 * lagged strain; for Schaeffer, whose p_f has no strain part, any cell): the
 * cells that tfm2d.dt_compaction and tfm2d.compaction_reject watch. */
static inline bool unsupported(const vfb_tfm2d *S, bool strain_part, int i, int j) {
  return !strain_part || fr_ratio_at(S, i, j) < 0.5;
}

/* tfm2d.compaction_reject: did cell (i, j), without frictional support,
 * close more than the fraction P->compaction_reject of its gap to eps_s_cap
 * in this try? Such a cell turned from dilating (no friction: the strain is
 * that of u^n) to compacting within the step; the momentum its compaction
 * gathers unresisted is what, in the next steps, packs it past eps_s_cap at
 * any dt (measured at 1 mm: run.seed 2 stopped so at t = 9.228 s,
 * src/tfm2d/README.md). */
static inline bool compacted_unsupported(const vfb_tfm2d *S, bool strain_part, int i, int j) {
  const vfb_tfm2d_params *P = &S->P;
  double e = AT(S->eps, i, j), en = AT(S->eps_n, i, j), gap = P->eps_s_cap - en;
  return P->compaction_reject > 0 && e > en && gap > 0 && e - en > P->compaction_reject * gap &&
         unsupported(S, strain_part, i, j);
}

static int check_state(vfb_tfm2d *S, const step_ctx *C, char *why, size_t n, int *ci, int *cj,
                       const char **var) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx, nz = P->nz;
  double h = P->h;
  vfb_tfm2d_row_check *rc = S->row_check;
  bool strain_part = critical_state_model(P);
  *ci = *cj = -1;
  *var = NULL;
  const double cap = P->eps_s_cap, reject = P->compaction_reject;
#pragma omp parallel for schedule(static) if ((nz) * (nx) > VFB_OMP_MIN_WORK)
  for (int j = 0; j <= nz; j++) {
    vfb_tfm2d_row_check r = {CHK_OK, -1, CHK_OK, -1, 0.0, 0.0};
    const size_t k = vfb_grid2d_at(&S->g, 0, j);
    /* a vector pass first: a row with no cell that can fail (not finite,
       out of bounds, or compacting past compaction_reject of its gap, the
       friction test aside) skips the cell-by-cell scan below */
    int suspect = 0;
    if (j < nz) {
      const double *eps = S->eps + k, *eps_n = S->eps_n + k, *p = S->p + k;
#pragma omp simd reduction(| : suspect)
      for (int i = 0; i < nx; i++) {
        double e = eps[i], en = eps_n[i], gap = cap - en;
        int bad = !isfinite(e) | !isfinite(p[i]) | (e > cap) | (e < -EPS_NEG_TOL) |
                  ((reject > 0) & (e > en) & (gap > 0) & (e - en > reject * gap));
        suspect |= bad;
      }
    }
    if (suspect)
      for (int i = 0; i < nx && r.cell == CHK_OK; i++) {
        double e = AT(S->eps, i, j), p = AT(S->p, i, j);
        r.cell = !isfinite(e)                                  ? CHK_EPS_NAN
                 : !isfinite(p)                                ? CHK_P_NAN
                 : e > P->eps_s_cap                            ? CHK_OVERPACK
                 : e < -EPS_NEG_TOL                            ? CHK_NEGATIVE
                 : compacted_unsupported(S, strain_part, i, j) ? CHK_UNSUPPORTED
                                                               : CHK_OK;
        r.cell_i = i;
      }
    /* the faces: the largest speeds in a vector pass (the cell of the
       largest solids speed is found only if the CFL test fails, by
       cfl_cell), the scan face by face only where a value is not finite */
    {
      const double *ws = S->ws + k, *wg = S->wg + k, *ez = S->ez + k;
      const double *us = S->us + k, *ug = S->ug + k, *ex = S->ex + k;
      const bool cells = j < nz;
      double v_s = 0.0, v_g = 0.0;
      int nonfinite = 0;
#pragma omp simd reduction(max : v_s, v_g) reduction(| : nonfinite)
      for (int i = 0; i < nx; i++) {
        double aw = fabs(ws[i]), awg = fabs(wg[i]);
        double au = cells ? fabs(us[i]) : 0.0, aug = cells ? fabs(ug[i]) : 0.0;
        nonfinite |= !isfinite(aw) | !isfinite(awg) | !isfinite(au) | !isfinite(aug);
        double sw = ez[i] > 1e-6 ? aw : 0.0, su = cells && ex[i] > 1e-6 ? au : 0.0;
        double sg = awg > aug ? awg : aug, sm = sw > su ? sw : su;
        v_s = sm > v_s ? sm : v_s;
        v_g = sg > v_g ? sg : v_g;
      }
      r.v_s = v_s;
      r.v_g = v_g;
      if (nonfinite) {
        r.v_s = r.v_g = 0.0;
        for (int i = 0; i < nx && r.face == CHK_OK; i++) {
          double w = AT(S->ws, i, j), wgv = AT(S->wg, i, j);
          r.face_i = i;
          if (!isfinite(w) || !isfinite(wgv)) {
            r.face = !isfinite(w) ? CHK_W_NAN : CHK_WG_NAN;
            break;
          }
          if (AT(S->ez, i, j) > 1e-6 && fabs(w) > r.v_s) r.v_s = fabs(w);
          if (fabs(wgv) > r.v_g) r.v_g = fabs(wgv);
          if (cells) {
            double u = AT(S->us, i, j), ugv = AT(S->ug, i, j);
            if (!isfinite(u) || !isfinite(ugv)) {
              r.face = !isfinite(u) ? CHK_U_NAN : CHK_UG_NAN;
              break;
            }
            if (AT(S->ex, i, j) > 1e-6 && fabs(u) > r.v_s) r.v_s = fabs(u);
            if (fabs(ugv) > r.v_g) r.v_g = fabs(ugv);
          }
        }
      }
    }
    rc[j] = r;
  }
  /* the cells first (a serial scan checked every cell before any face) */
  for (int j = 0; j < nz; j++) {
    const vfb_tfm2d_row_check *r = &rc[j];
    if (r->cell == CHK_OK) continue;
    int i = r->cell_i;
    double e = AT(S->eps, i, j);
    *ci = i, *cj = j;
    *var = r->cell == CHK_P_NAN ? "p_g" : "eps_s";
    if (r->cell == CHK_OVERPACK)
      snprintf(why, n, "eps_s = %.6f exceeds eps_s_cap = %.6f (overpacking)", e, P->eps_s_cap);
    else if (r->cell == CHK_NEGATIVE)
      snprintf(why, n, "eps_s = %.3g is negative", e);
    else if (r->cell == CHK_UNSUPPORTED) {
      double en = AT(S->eps_n, i, j);
      snprintf(why, n,
               "eps_s %.6f -> %.6f closed %.0f %% of its gap to eps_s_cap without frictional "
               "support (compaction_reject %g)",
               en, e, 100 * (e - en) / (P->eps_s_cap - en), P->compaction_reject);
    } else
      snprintf(why, n, "%s is not finite", *var);
    return 1;
  }
  double v_s = 0, v_g = 0;
  int wi = 0, wj = 0;
  for (int j = 0; j <= nz; j++) {
    const vfb_tfm2d_row_check *r = &rc[j];
    if (r->v_s > v_s) v_s = r->v_s, wj = j;
    if (r->v_g > v_g) v_g = r->v_g;
    if (r->face == CHK_OK) continue;
    static const char *const names[] = {[CHK_W_NAN] = "u_s_z",
                                        [CHK_WG_NAN] = "u_g_z",
                                        [CHK_U_NAN] = "u_s_x",
                                        [CHK_UG_NAN] = "u_g_x"};
    *ci = r->face_i, *cj = j, *var = names[r->face];
    snprintf(why, n, "%s is not finite", *var);
    return 1;
  }
  S->v_s_max = v_s;
  S->v_g_max = v_g;
  double cfl_s = v_s * C->dt / h, cfl_g = v_g * C->dt / h;
  if (cfl_s > 1.5 * P->cfl) {
    /* the first face of row wj, in the order z-face then x-face of each i,
       whose speed is the largest (the one a serial scan reports) */
    for (int i = 0; i < nx; i++) {
      if (AT(S->ez, i, wj) > 1e-6 && fabs(AT(S->ws, i, wj)) == v_s) {
        wi = i;
        break;
      }
      if (wj < nz && AT(S->ex, i, wj) > 1e-6 && fabs(AT(S->us, i, wj)) == v_s) {
        wi = i;
        break;
      }
    }
    *ci = wi, *cj = wj, *var = "u_s";
    snprintf(why, n, "solids CFL %.3f above %.3f", cfl_s, 1.5 * P->cfl);
    return 1;
  }
  if (cfl_g > 1.5 * GAS_CFL) {
    *var = "u_g";
    snprintf(why, n, "gas CFL %.3f above %.3f", cfl_g, 1.5 * GAS_CFL);
    return 1;
  }
  return 0;
}

/* the CFL limit of the next dt, from the largest speeds check_state found
   in the state it accepted */
static double cfl_dt(const vfb_tfm2d *S) {
  const vfb_tfm2d_params *P = &S->P;
  double vs = vfb_max(1e-12, S->v_s_max), vg = vfb_max(1e-12, S->v_g_max);
  return vfb_min(P->cfl * P->h / vs, GAS_CFL * P->h / vg);
}

bool vfb_tfm2d_compacted_unsupported(const vfb_tfm2d *S, int i, int j) {
  return compacted_unsupported(S, critical_state_model(&S->P), i, j);
}

/* Predictive control of dt by compaction (tfm2d.dt_compaction): the largest
 * next dt at which no cell, compacting at the rate of the step just taken
 * (eps_n holds eps^n), closes more than the fraction P->dt_compaction of its
 * gap to eps_s_cap; never below dt / 4 (the retry with dt/2 stays the
 * guard). Only cells whose frictional pressure was under half its critical-
 * state value in that step count (p_f/p_c = fr_ratio < 1/2; for Schaeffer,
 * whose p_f has no strain part, every compacting cell): with the lagged
 * strain such a cell has nothing to stop it during the next step but its
 * own compaction rate, and on the 1 mm grid it is what packs past the cap
 * (src/tfm2d/README.md, "Design decisions"). A cell held by friction is
 * held by the implicit p_s, and limiting dt there only costs steps (all
 * compacting cells: +53 % steps at 4 mm, measured). */
double vfb_tfm2d_compaction_dt(const vfb_tfm2d *S, double dt) {
  const vfb_tfm2d_params *P = &S->P;
  int nx = P->nx, nz = P->nz;
  if (!(P->dt_compaction > 0)) return INFINITY;
  bool strain_part = critical_state_model(P);
  /* min over the counted cells of gap / rate: first over the cells known to
     count (p_f/p_c stored and under 1/2, or no critical-state strain part),
     each cell's gap / rate kept in row j of buf_f2 (free after a step);
     then, where the ratio was not stored (NaN: p_c = 0 at eps^n), the
     friction test of fr_ratio_at for the cells that would lower the first
     minimum, their ratios in one call per block (cell by cell, a thousand
     calls per step at 1 mm took 3 % of a run: src/tfm2d/README.md). The
     same minimum as a test of every cell. */
  double known = INFINITY, gap_time = INFINITY;
  bool team = nz * nx > VFB_OMP_MIN_WORK;
  const double cap = P->eps_s_cap;
  double *t_gap_all = S->buf_f2;
#pragma omp parallel if (team)
  {
#pragma omp for schedule(static) reduction(min : known)
    for (int j = 0; j < nz; j++) {
      const size_t k = vfb_grid2d_at(&S->g, 0, j);
      const double *eps = S->eps + k, *eps_n = S->eps_n + k, *fr = S->fr_ratio + k;
      double *t_gap = t_gap_all + (size_t)j * (size_t)nx, row_known = known;
#pragma omp simd reduction(min : row_known)
      for (int i = 0; i < nx; i++) {
        double e = eps[i], rate = (e - eps_n[i]) / dt;
        double t = rate > 0 ? vfb_max(cap - e, 0.0) / rate : INFINITY;
        t_gap[i] = t;
        bool counts = !strain_part || fr[i] < 0.5; /* NaN: not known here */
        if (counts && t < row_known) row_known = t;
      }
      known = row_known;
    }
    /* the implied barrier: every thread has the first minimum */
    if (strain_part) {
#pragma omp for schedule(static) reduction(min : gap_time)
      for (int j = 0; j < nz; j++) {
        const size_t k = vfb_grid2d_at(&S->g, 0, j);
        const double *fr = S->fr_ratio + k, *t_gap = t_gap_all + (size_t)j * (size_t)nx;
        for (int i0 = 0; i0 < nx; i0 += DRAG_BLOCK) {
          int m = nx - i0 < DRAG_BLOCK ? nx - i0 : DRAG_BLOCK;
          int cand[DRAG_BLOCK] = {0}, nc = 0;
          for (int b = 0; b < m; b++)
            if (t_gap[i0 + b] < known && isnan(fr[i0 + b])) cand[nc++] = i0 + b;
          if (nc == 0) continue;
          double sds_c[DRAG_BLOCK], div_c[DRAG_BLOCK], th_c[DRAG_BLOCK];
          vfb_cs_strain cs[DRAG_BLOCK];
          for (int c = 0; c < nc; c++)
            sds_c[c] = S->sds[k + cand[c]], div_c[c] = S->divu[k + cand[c]],
            th_c[c] = S->theta[k + cand[c]];
          vfb_critical_state_strain_n(&P->fric, nc, sds_c, div_c, th_c, cs);
          for (int c = 0; c < nc; c++) {
            double ratio = cs_fr_ratio(&cs[c]);
            if (ratio < 0.5 && t_gap[cand[c]] < gap_time) gap_time = t_gap[cand[c]];
          }
        }
      }
    }
  }
  gap_time = vfb_min(gap_time, known);
  return vfb_max(P->dt_compaction * gap_time, 0.25 * dt);
}

int vfb_tfm2d_step(vfb_tfm2d *S, double t_stop) {
  const vfb_tfm2d_params *P = &S->P;
  tfm2d_save_state(S);
  S->last_note[0] = 0;
  for (;;) {
    double dt = vfb_min(S->dt, P->dt_max);
    bool last = false;
    if (S->t + dt >= t_stop - 1e-12 * vfb_max(1.0, t_stop)) {
      dt = t_stop - S->t;
      last = true;
    }
    step_ctx C;
    char why[256] = "";
    int ci = -1, cj = -1;
    const char *var = NULL;
    int st = step_try(S, dt, &C);
    double t_check = vfb_wall_time();
    if (st) {
      snprintf(why, sizeof why, "%s", vfb_last_error());
      var = "solver";
    } else if (check_state(S, &C, why, sizeof why, &ci, &cj, &var) == 0) {
      S->phase_s[7] += vfb_wall_time() - t_check;
      S->t = last ? t_stop : S->t + dt;
      /* p^n and dt of this step: the next step's pressure extrapolation
         (p_start is refilled by save_state at the start of every step: the two swap) */
      double *p_n = S->p_start;
      S->p_start = S->p_prev;
      S->p_prev = p_n;
      S->dt_prev = dt;
      S->steps++;
      S->mg_iterations_all += S->mg_iterations;
      double dnext = vfb_min(P->dt_max, vfb_min(1.2 * dt, cfl_dt(S)));
      dnext = vfb_min(dnext, vfb_tfm2d_compaction_dt(S, dt));
      if (!last || dnext < S->dt) S->dt = vfb_max(dnext, P->dt_min);
      return VFB_SUCCESS;
    }
    /* rejected: back off */
    S->phase_s[7] += vfb_wall_time() - t_check;
    tfm2d_restore_state(S);
    S->rejected++;
    snprintf(S->last_note, sizeof S->last_note,
             "t = %.6f s: dt %.3g s rejected (%.120s) at cell (%d, %d); retry with dt/2", S->t, dt,
             why, ci, cj);
    if (S->note) S->note(S->note_ctx, S->last_note);
    if (dt * 0.5 < P->dt_min) {
      VFB_ERROR(VFB_ESOLVER,
                "tfm2d stopped at t = %.6f s: %s at cell (i = %d, j = %d, x = %.4g m, z = %.4g m), "
                "variable %s, with dt = %.3g s at its minimum; hint: %s",
                S->t, why, ci, cj, (ci + 0.5) * P->h, (cj + 0.5) * P->h, var ? var : "?", dt,
                strstr(why, "overpack") ? "the frictional pressure did not hold the packing: check "
                                          "friction.* (eps_s_max, a_pc) and tfm2d.newton_iterations"
                : strstr(why, "frictional support")
                    ? "a cell compacts without friction at every dt: raise "
                      "tfm2d.compaction_reject (at most 1) or set it to 0 (off)"
                : strstr(why, "CFL")
                    ? "velocities grew without bound: check the driving (U, A, f) "
                      "and tfm2d.dt_min"
                    : "lower tfm2d.dt_max, raise tfm2d.mg_max_iter, or check the scene");
    }
    S->dt = 0.5 * dt;
  }
}

int vfb_tfm2d_advance(vfb_tfm2d *S, double t_end) {
  while (S->t < t_end - 1e-12 * vfb_max(1.0, t_end)) VFB_TRY(vfb_tfm2d_step(S, t_end));
  return VFB_SUCCESS;
}
