/**
 * # The proposed critical-state pressure (Guo et al. 2021, SI Eq. S1)
 *
 * $$p_c = \begin{cases}
 *   \dfrac{K}{\delta^2} + A_{pc}(\varepsilon_s + \delta - \varepsilon_{s,max})^{n_{pc}}
 *       & \varepsilon_s > \varepsilon_{s,max} - \delta\\[1ex]
 *   t_1\dfrac{K}{(\varepsilon_{s,max} - \varepsilon_s)^2}
 *       & \varepsilon_{s,minf} \le \varepsilon_s \le \varepsilon_{s,max} - \delta\\[1ex]
 *   0 & \varepsilon_s < \varepsilon_{s,minf}\end{cases}$$
 * $$K = \rho_p\,[(\varepsilon_{s,max} - \varepsilon_{s,minf})\,\dot\gamma\,d_p]^2,\quad
 *   t_1 = \tfrac{2}{\pi}\arctan[10^4(\varepsilon_s - \varepsilon_{s,minf})]$$
 * (SI Eq. S1; Eq. 11 of the main text is the dilatancy law eps_s = eps_s,max -
 * (eps_s,max - eps_s,minf) I, I = gamma_dot d_p / sqrt(p/rho_p), solved for p;
 * Pouliquen et al. 2006). gamma_dot = sqrt(2 S:S), without the Theta term, as
 * the authors' `Friction_guo_boyce` codes it. The pressure grows with the
 * shear rate; a bed at rest has no frictional pressure below eps_s,max - delta.
 * Continuity: at eps_s,minf through t1 (0 there); at eps_s,max - delta the
 * branches differ by the factor 1 - t1 (about 5e-4 relative). The slope of the
 * packing term starts at zero there (a kink). dp_c/deps_s as `calc_k_cp.f`.
 */
#include "closures/closures.h"

#include "core/vectorize.h"
#include "core/vmath.h"

#include <math.h>

/* K = rho_p [(eps_s,max - eps_s,minf) gamma_dot d_p]^2 */
static inline double pc_k(const vfb_friction_params *p, double gamma_dot) {
  double span = (p->eps_s_max - p->eps_s_minf) * gamma_dot * p->d_p;
  return p->rho_p * span * span;
}
/* the packing branch, eps_s > eps_s,max - delta */
static inline double pc_packing(const vfb_friction_params *p, double eps_s, double k, double *dp) {
  double x = eps_s - (p->eps_s_max - p->delta);
  double xn1 = vfb_pow_whole(x, p->n_pc - 1.0);
  if (dp) *dp = p->a_pc * p->n_pc * xn1;
  return k / (p->delta * p->delta) + p->a_pc * xn1 * x;
}
/* the shear branch, given atan(u), u = t1_sharpness (eps_s - eps_s,minf) */
static inline double pc_shear(const vfb_friction_params *p, double eps_s, double k, double u,
                              double atan_u, double *dp) {
  double t1 = (2.0 / M_PI) * atan_u;
  double gap = p->eps_s_max - eps_s;
  double pc = t1 * k / (gap * gap);
  if (dp) {
    double dt1 = (2.0 / M_PI) * p->t1_sharpness / (1.0 + u * u);
    *dp = dt1 * k / (gap * gap) + 2.0 * t1 * k / (gap * gap * gap);
  }
  return pc;
}

double vfb_p_c_proposed(const vfb_friction_params *p, double eps_s, double gamma_dot, double *dp) {
  if (!(eps_s >= p->eps_s_minf)) {
    if (dp) *dp = 0.0;
    return 0.0;
  }
  double k = pc_k(p, gamma_dot);
  if (eps_s > p->eps_s_max - p->delta) return pc_packing(p, eps_s, k, dp);
  double u = p->t1_sharpness * (eps_s - p->eps_s_minf);
  return pc_shear(p, eps_s, k, u, atan(u), dp);
}

/* The same for n cells (the two-fluid solver's rows): the arctangents of
 * the shear branch gathered and taken by vfb_vatan (libmvec, within 1 ulp
 * of atan, core/vmath.h); the other branches as above, to the bit. Where
 * n_pc - 1 is a whole number (Table S3: 9), K and the packing branch are
 * computed for every cell of a block in vector loops, the power by the
 * squarings of vfb_pow_whole taken bit by bit over the block (the same
 * products in the same order), and each cell then takes its branch's
 * value: the same numbers as cell by cell. */
void vfb_p_c_proposed_n(const vfb_friction_params *p, int n, const double *eps_s,
                        const double *gamma_dot, double *pc, double *dp) {
  enum { BLOCK = 64 };
  const double y = p->n_pc - 1.0;
  const bool whole = y >= 0 && y <= 64 && y == (double)(int)y;
  const double minf = p->eps_s_minf, onset = p->eps_s_max - p->delta;
  for (int i0 = 0; i0 < n; i0 += BLOCK) {
    int m = n - i0 < BLOCK ? n - i0 : BLOCK;
    int at[BLOCK] = {0}, ns = 0;
    double u[BLOCK], k[BLOCK], atan_u[BLOCK];
    if (whole) {
      double kb[BLOCK], xb[BLOCK], r[BLOCK], sq[BLOCK];
      const double span0 = p->eps_s_max - p->eps_s_minf, d_p = p->d_p, rho_p = p->rho_p;
      VFB_SIMD
      for (int b = 0; b < m; b++) {
        double span = span0 * gamma_dot[i0 + b] * d_p; /* pc_k */
        kb[b] = rho_p * span * span;
        xb[b] = eps_s[i0 + b] - onset;
        r[b] = 1.0;
        sq[b] = xb[b];
      }
      for (unsigned e = (unsigned)y; e; e >>= 1) { /* vfb_pow_whole(x, n_pc - 1) */
        if (e & 1u) {
          VFB_SIMD
          for (int b = 0; b < m; b++) r[b] *= sq[b];
        }
        VFB_SIMD
        for (int b = 0; b < m; b++) sq[b] *= sq[b];
      }
      const double dd = p->delta * p->delta, a = p->a_pc, an = p->a_pc * p->n_pc;
      VFB_SIMD
      for (int b = 0; b < m; b++) { /* pc_packing; the other cells overwritten below */
        pc[i0 + b] = kb[b] / dd + a * r[b] * xb[b];
        dp[i0 + b] = an * r[b];
      }
      for (int b = 0; b < m; b++) {
        int i = i0 + b;
        double e = eps_s[i];
        if (!(e >= minf)) {
          pc[i] = dp[i] = 0.0;
        } else if (!(e > onset)) {
          at[ns] = i;
          k[ns] = kb[b];
          u[ns] = p->t1_sharpness * (e - minf);
          ns++;
        }
      }
    } else {
      for (int b = 0; b < m; b++) {
        int i = i0 + b;
        double e = eps_s[i];
        if (!(e >= minf)) {
          pc[i] = dp[i] = 0.0;
        } else if (e > onset) {
          pc[i] = pc_packing(p, e, pc_k(p, gamma_dot[i]), &dp[i]);
        } else {
          at[ns] = i;
          k[ns] = pc_k(p, gamma_dot[i]);
          u[ns] = p->t1_sharpness * (e - minf);
          ns++;
        }
      }
    }
    vfb_vatan(ns, u, atan_u);
    for (int c = 0; c < ns; c++) {
      int i = at[c];
      pc[i] = pc_shear(p, eps_s[i], k[c], u[c], atan_u[c], &dp[i]);
    }
  }
}

vfb_friction_out vfb_friction_proposed(const vfb_friction_params *p, double eps_s,
                                       const vfb_strain *st) {
  double dp_c;
  double gamma_dot = sqrt(2.0 * fmax(st->sds, 0.0));
  double p_c = vfb_p_c_proposed(p, eps_s, gamma_dot, &dp_c);
  return vfb_friction_critical_state(p, p_c, dp_c, st);
}
