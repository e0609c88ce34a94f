/**
 * # Tests of the closure library
 *
 * Values against an independent calculation: tests/closures_ref.h, made by
 * tests/reference/closures_ref.py with mpmath at 30 digits from the formulas
 * of the sources (not from this C code). Then continuity of each model at its
 * branch points, the derivatives against finite differences, and the
 * extremes with floating-point traps on.
 */
#include "vfb_test.h"

#include "closures/closures.h"

#include <float.h>
#include "closures/flow.h"
#include "core/constants.h"
#include "core/fpe.h"
#include "core/vmath.h"

#include "closures_ref.h"

#define N_OF(a) (sizeof(a) / sizeof((a)[0]))
#define RTOL    1e-12 /* the C code and the reference share formulas, not code */

static const vfb_drag_params drag = {238e-6, 1.2, 1.8e-5};
static const vfb_kinetic_params kin = {238e-6, 2500, 0.97, VFB_RDF_CARNAHAN_STARLING};

static vfb_friction_params table_s3(void) {
  vfb_friction_params p = {.eps_s_max = 0.63,
                           .eps_s_minf = 0.5,
                           .a_pc = 1e24,
                           .n_pc = 10,
                           .delta = 0.01,
                           .fr = 0.05,
                           .r = 2,
                           .s = 5,
                           .n_compaction = 1.03,
                           .phi = 28.5 * M_PI / 180,
                           .t1_sharpness = 1e4,
                           .mu_max = 100,
                           .zeta_min = 1e-3,
                           .d_p = 238e-6,
                           .rho_p = 2500,
                           .schaeffer_onset_minf = false};
  return p;
}

static vfb_strain strain(double gamma_dot, double div, double theta) {
  vfb_strain s = {0.5 * gamma_dot * gamma_dot, div, theta};
  return s;
}

/* ---------------------------------------------------------------- drag */

static void test_drag_values(void **state) {
  (void)state;
  for (size_t i = 0; i < N_OF(ref_ergun); i++)
    assert_rel(vfb_drag_ergun(&drag, ref_ergun[i][0], ref_ergun[i][1]), ref_ergun[i][2], RTOL);
  for (size_t i = 0; i < N_OF(ref_wen_yu); i++)
    assert_rel(vfb_drag_wen_yu(&drag, ref_wen_yu[i][0], ref_wen_yu[i][1]), ref_wen_yu[i][2], RTOL);
  for (size_t i = 0; i < N_OF(ref_blend); i++)
    assert_rel(vfb_drag_gidaspow_blend(&drag, ref_blend[i][0], ref_blend[i][1]), ref_blend[i][2],
               RTOL);
  /* Gidaspow switches at eps_g = 0.8: Ergun at and below, Wen-Yu above */
  assert_rel(vfb_drag_gidaspow(&drag, 0.8, 0.05), ref_ergun[4][2], RTOL);
  assert_rel(vfb_drag_gidaspow(&drag, 0.85, 0.01), ref_wen_yu[0][2], RTOL);
  assert_rel(vfb_drag_beta(VFB_DRAG_GIDASPOW, &drag, 0.45, 0.1), ref_ergun[1][2], RTOL);
}

static void test_drag_blend_continuity(void **state) {
  (void)state;
  /* The plain law jumps 2-12 % at 0.8 (docs/closures.md Sec. 6): measure it ... */
  double below = vfb_drag_gidaspow(&drag, 0.8, 0.01),
         above = vfb_drag_gidaspow(&drag, 0.8 + 1e-12, 0.01);
  assert_true(below / above > 1.10 && below / above < 1.14); /* 1.12 at |slip| 0.01 m/s */
  /* ... the blend removes it, and tends to each law away from the switch */
  for (double u = 0.01; u < 2; u *= 3) {
    double l = vfb_drag_gidaspow_blend(&drag, 0.8 - 1e-9, u),
           r = vfb_drag_gidaspow_blend(&drag, 0.8 + 1e-9, u);
    assert_rel(l, r, 1e-6);
    /* away from the switch the blend lies between the laws, as close to the nearer one as
       the atan weight allows: within 1/(262.5 pi |eps_g - 0.8|) of the gap */
    const double egs[] = {0.5, 0.7, 0.9, 0.99};
    for (int k = 0; k < 4; k++) {
      double eg = egs[k], er = vfb_drag_ergun(&drag, eg, u), wy = vfb_drag_wen_yu(&drag, eg, u);
      double near = eg < 0.8 ? er : wy, b = vfb_drag_gidaspow_blend(&drag, eg, u);
      assert_true(b >= fmin(er, wy) && b <= fmax(er, wy));
      assert_true(fabs(b - near) <= fabs(er - wy) / (262.5 * M_PI * fabs(eg - 0.8)));
    }
  }
  assert_rel(vfb_drag_blend_weight(0.8), 0.5, 1e-15);
}

/* ------------------------------------------------------ kinetic theory */

static void test_radial(void **state) {
  (void)state;
  for (size_t i = 0; i < N_OF(ref_g0); i++) {
    assert_rel(vfb_g0_carnahan_starling(ref_g0[i][0]), ref_g0[i][1], RTOL);
    assert_rel(vfb_g0_ma_ahmadi(ref_g0[i][0]), ref_g0[i][2], 1e-10);
  }
  /* derivative against a central difference */
  for (double x = 0.1; x < 0.65; x += 0.1) {
    double h = 1e-6;
    double fd = (vfb_g0_carnahan_starling(x + h) - vfb_g0_carnahan_starling(x - h)) / (2 * h);
    assert_rel(vfb_dg0_carnahan_starling(x), fd, 1e-8);
  }
}

static void test_lun(void **state) {
  (void)state;
  for (size_t i = 0; i < N_OF(ref_lun); i++) {
    double x = ref_lun[i][0], th = ref_lun[i][1], b = ref_lun[i][2];
    assert_rel(vfb_lun_pressure(&kin, x, th), ref_lun[i][3], RTOL);
    assert_rel(vfb_lun_shear_viscosity(&kin, x, th, b), ref_lun[i][4], RTOL);
    assert_rel(vfb_lun_bulk_viscosity(&kin, x, th), ref_lun[i][5], RTOL);
    assert_rel(vfb_lun_conductivity(&kin, x, th, b), ref_lun[i][6], RTOL);
    assert_rel(vfb_lun_dissipation(&kin, x, th), ref_lun[i][7], RTOL);
  }
  /* docs/closures.md Sec. 5 quotes, at 0.55 and Theta 1e-4: P_kin 2.51 Pa, mu_b 0.0215 Pa s
     (eta mu_b = (1+e)/2 * 0.0215 = 0.02118) */
  assert_rel(vfb_lun_pressure(&kin, 0.55, 1e-4), 2.51, 2e-3);
  assert_rel(vfb_lun_bulk_viscosity(&kin, 0.55, 1e-4), 0.5 * 1.97 * 0.0215, 3e-3);
  /* dp/deps against a central difference */
  for (double x = 0.1; x < 0.64; x += 0.13) {
    double h = 1e-7;
    double fd =
        (vfb_lun_pressure(&kin, x + h, 1e-3) - vfb_lun_pressure(&kin, x - h, 1e-3)) / (2 * h);
    assert_rel(vfb_lun_dpressure_deps(&kin, x, 1e-3), fd, 1e-6);
  }
}

/* p_kin and its slope at once: exactly the two separate functions, for both
 * radial distributions, at the extremes too (eps_s 0, at and past packing,
 * Theta 0) */
static void test_lun_pressure_slope(void **state) {
  (void)state;
  const double eps[] = {0.0, 1e-12, 0.1, 0.55, 0.6, 0.64, 0.65, 0.7, 1.0};
  const double th[] = {0.0, 1e-8, 1e-3, 0.1};
  for (int r = 0; r < 2; r++) {
    vfb_kinetic_params k = kin;
    k.rdf = r ? VFB_RDF_MA_AHMADI : VFB_RDF_CARNAHAN_STARLING;
    for (size_t a = 0; a < N_OF(eps); a++)
      for (size_t b = 0; b < N_OF(th); b++) {
        double dp = -1, p = vfb_lun_pressure_slope(&k, eps[a], th[b], &dp);
        if (p != vfb_lun_pressure(&k, eps[a], th[b]) ||
            dp != vfb_lun_dpressure_deps(&k, eps[a], th[b]))
          fail_msg("rdf %d, eps_s %g, Theta %g: (%.17g, %.17g)", r, eps[a], th[b], p, dp);
      }
  }
}

static void test_theta_algebraic(void **state) {
  (void)state;
  for (size_t i = 0; i < N_OF(ref_theta_alg); i++)
    assert_rel(
        vfb_theta_algebraic(&kin, ref_theta_alg[i][0], ref_theta_alg[i][1], ref_theta_alg[i][2]),
        ref_theta_alg[i][3], 1e-10);
  /* Simple shear (tr D = 0): production 2 K3 eps_s sqrt(Theta) tr(D.D) balances dissipation
     K4 eps_s^2 Theta^1.5, so Theta = 2 K3 tr(D.D) / (K4 eps_s): proportional to tr(D.D) */
  double th = vfb_theta_algebraic(&kin, 0.4, 0.0, 10.0);
  assert_true(th > 0);
  assert_rel(vfb_theta_algebraic(&kin, 0.4, 0.0, 20.0), 2.0 * th, 1e-12);
  assert_abs(vfb_theta_algebraic(&kin, 0.4, 0.0, 0.0), 0.0, 0.0); /* no shear, no Theta */
}

/* ------------------------------------------------------ frictional models */

static void test_schaeffer(void **state) {
  (void)state;
  vfb_friction_params p = table_s3();
  for (size_t i = 0; i < N_OF(ref_schaeffer); i++) {
    vfb_strain s = strain(ref_schaeffer[i][1], -10, 1e-4);
    vfb_friction_out o = vfb_friction_schaeffer(&p, ref_schaeffer[i][0], &s);
    assert_rel(o.p_f, ref_schaeffer[i][2], RTOL);
    assert_rel(o.mu_f, ref_schaeffer[i][3], RTOL);
  }
  /* zero shear: the viscosity is at its cap wherever P* > 0 */
  vfb_strain rest = {0, 0, 0};
  assert_rel(vfb_friction_schaeffer(&p, 0.635, &rest).mu_f, 100.0, 0);
  /* OpenFOAM onset option: starts at eps_s,minf: 1e24 (0.6 - 0.5)^10 = 1e14 Pa */
  p.schaeffer_onset_minf = true;
  assert_rel(vfb_friction_schaeffer(&p, 0.6, &rest).p_f, 1e14, 1e-12);
}

static void check_cs_table(const double (*ref)[7], size_t n, vfb_friction_model m) {
  vfb_friction_params p = table_s3();
  for (size_t i = 0; i < n; i++) {
    vfb_strain s = strain(ref[i][1], ref[i][2], ref[i][3]);
    vfb_friction_out o = vfb_friction(m, &p, ref[i][0], &s);
    assert_rel(o.p_c, ref[i][4], 1e-11);
    assert_rel(o.p_f, ref[i][5], 1e-11);
    assert_rel(o.mu_f, ref[i][6], 1e-11);
  }
}

static void test_srivastava(void **state) {
  (void)state;
  check_cs_table(ref_srivastava, N_OF(ref_srivastava), VFB_FRICTION_SRIVASTAVA);
}

static void test_proposed(void **state) {
  (void)state;
  check_cs_table(ref_proposed, N_OF(ref_proposed), VFB_FRICTION_PROPOSED);
  /* The pressure of the proposed model grows with gamma_dot^2 below eps_max - delta,
     S&S's does not depend on it (p_c at fixed strain direction). */
  vfb_friction_params p = table_s3();
  double a = vfb_p_c_proposed(&p, 0.58, 10.0, NULL), b = vfb_p_c_proposed(&p, 0.58, 20.0, NULL);
  assert_rel(b / a, 4.0, 1e-12);
}

static void test_fig6g_reference_numbers(void **state) {
  (void)state;
  /* docs/closures.md Sec. 1.3 table (3 significant digits), p_f = 1.00626 p_c */
  vfb_friction_params p = table_s3();
  vfb_strain s = strain(65, -10, 1e-4);
  const double rows[][3] = {{0.51, 0.201, 0.698},   {0.55, 38.1, 1.58},   {0.58, 1.02e3, 4.04},
                            {0.60, 2.06e4, 11.2},   {0.62, 7.20e6, 101},  {0.63, 4.44e7, 1.01e4},
                            {0.64, 8.16e7, 1.02e7}, {0.65, 1.19e8, 5.9e8}};
  for (size_t i = 0; i < N_OF(rows); i++) {
    assert_rel(vfb_friction_srivastava(&p, rows[i][0], &s).p_c, rows[i][1], 6e-3);
    assert_rel(vfb_friction_proposed(&p, rows[i][0], &s).p_c, rows[i][2], 8e-3);
    assert_rel(vfb_friction_proposed(&p, rows[i][0], &s).p_f /
                   vfb_friction_proposed(&p, rows[i][0], &s).p_c,
               1.00626, 1e-5);
  }
}

static void test_continuity(void **state) {
  (void)state;
  vfb_friction_params p = table_s3();
  double gd = 65, lo = p.eps_s_max - p.delta;
  /* Eq. S1 at eps_s,minf: t1 = 0 there, and p_c -> 0 from above */
  assert_abs(vfb_p_c_proposed(&p, p.eps_s_minf, gd, NULL), 0.0, 0.0);
  assert_true(vfb_p_c_proposed(&p, p.eps_s_minf + 1e-12, gd, NULL) < 1e-6);
  assert_abs(vfb_p_c_proposed(&p, p.eps_s_minf - 1e-12, gd, NULL), 0.0, 0.0);
  /* Eq. S1 at eps_max - delta: the branches differ by the factor t1, i.e. by 1 - t1 ~ 5.3e-4 */
  double below = vfb_p_c_proposed(&p, lo, gd, NULL);
  double above = vfb_p_c_proposed(&p, lo + 1e-13, gd, NULL);
  double t1 = 2.0 / M_PI * atan(1e4 * (lo - p.eps_s_minf));
  assert_rel(below / above, t1, 1e-9);
  assert_rel(1.0 - below / above, 5.305e-4, 1e-3);
  /* S&S linear extension: value and slope continuous at eps_max - delta */
  double d_lo, d_hi;
  double v_lo = vfb_p_c_srivastava(&p, lo, &d_lo), v_hi = vfb_p_c_srivastava(&p, lo + 1e-12, &d_hi);
  assert_rel(v_lo, v_hi, 1e-9);
  assert_rel(d_lo, d_hi, 1e-9);
  /* ... and the extension is the tangent line: at 0.65, p_c(0.62) + p_c'(0.62) 0.03 */
  assert_rel(vfb_p_c_srivastava(&p, 0.65, NULL), v_lo + d_lo * 0.03, 1e-12);
  /* Eq. S2 at div u_s = 0: n jumps (1.03 <-> 1.815) but p_f = p_c on both sides */
  vfb_strain sm = strain(65, -1e-9, 1e-4), s0 = strain(65, 0, 1e-4), sp = strain(65, 1e-9, 1e-4);
  double f_m = vfb_friction_proposed(&p, 0.6, &sm).p_f,
         f_0 = vfb_friction_proposed(&p, 0.6, &s0).p_f;
  double f_p = vfb_friction_proposed(&p, 0.6, &sp).p_f;
  assert_rel(f_m, f_0, 1e-9);
  assert_rel(f_p, f_0, 1e-9);
  assert_rel(vfb_friction_proposed(&p, 0.6, &sm).mu_f, vfb_friction_proposed(&p, 0.6, &sp).mu_f,
             1e-8);
}

static void test_derivatives(void **state) {
  (void)state;
  vfb_friction_params p = table_s3();
  vfb_strain s = strain(65, -10, 1e-4);
  const double pts[] = {0.505, 0.55, 0.6, 0.615, 0.625, 0.635, 0.645, 0.66};
  for (int m = VFB_FRICTION_SCHAEFFER; m <= VFB_FRICTION_PROPOSED; m++)
    for (size_t i = 0; i < N_OF(pts); i++) {
      double x = pts[i], h = 1e-8 * x;
      double fd =
          (vfb_friction(m, &p, x + h, &s).p_f - vfb_friction(m, &p, x - h, &s).p_f) / (2 * h);
      double an = vfb_friction(m, &p, x, &s).dp_f_deps;
      if (an == 0 && fd == 0) continue;
      assert_rel(an, fd, 1e-5);
    }
}

static void test_eps_cap(void **state) {
  (void)state;
  vfb_friction_params p = table_s3();
  double w = (2500 - 1.2) * 0.55 * VFB_G0_EARTH * 0.106;
  assert_rel(vfb_friction_eps_s_cap(VFB_FRICTION_SCHAEFFER, &p, w, 10), ref_eps_cap[0], 1e-11);
  assert_rel(vfb_friction_eps_s_cap(VFB_FRICTION_SRIVASTAVA, &p, w, 10), ref_eps_cap[1], 1e-11);
  assert_rel(vfb_friction_eps_s_cap(VFB_FRICTION_PROPOSED, &p, w, 10), ref_eps_cap[2], 1e-11);
  /* the "about 0.640 for Schaeffer, 0.630 for the proposed model" */
  assert_abs(vfb_friction_eps_s_cap(VFB_FRICTION_SCHAEFFER, &p, w, 10), 0.640, 5e-4);
  assert_abs(vfb_friction_eps_s_cap(VFB_FRICTION_PROPOSED, &p, w, 10), 0.630, 5e-4);
  assert_true(isnan(vfb_friction_eps_s_cap(VFB_FRICTION_NONE, &p, w, 10)));
}

/* -------------------------------------------------- minimum fluidization */

static void test_umf(void **state) {
  (void)state;
  vfb_umf_params u = {238e-6, 2500, 1.2, 1.8e-5, 9.81};
  assert_rel(vfb_archimedes(&u), ref_archimedes, RTOL);
  assert_rel(vfb_umf_wen_yu(&u), ref_umf_wen_yu, 1e-12);
  for (size_t i = 0; i < N_OF(ref_umf_ergun); i++)
    assert_rel(vfb_umf_ergun(&u, ref_umf_ergun[i][0]), ref_umf_ergun[i][1], 1e-12);
  /* At U_mf the Ergun drag carries the buoyant weight: beta U/eps_g = eps_s (rho_p-rho_g) g */
  double es = 0.55, U = vfb_umf_ergun(&u, es), eg = 1 - es;
  double beta = vfb_drag_ergun(&drag, eg, U / eg);
  /* (gas: -eps_g dp/dz = beta slip + eps_g rho_g g; solids: -eps_s dp/dz + beta slip = eps_s rho_p g) */
  assert_rel(beta * U / (eg * eg), es * (2500 - 1.2) * 9.81, 1e-12);
  /* tau_p = 0.44 s and terminal velocity 1.74 m/s (docs/closures.md Secs. 8, 9) */
  assert_rel(vfb_particle_relaxation_time(&u), 0.437068, 1e-5);
  assert_rel(vfb_terminal_velocity(&u), 1.74, 5e-3);
}

static void test_flow_and_gravity(void **state) {
  (void)state;
  vfb_vibration v = {5, 4.5e-3};
  assert_rel(vfb_vibration_gamma(&v), 0.453, 2e-3); /* docs/closures.md: Gamma = 0.453 */
  assert_rel(vfb_gravity(&v, 0.05), 9.81 + pow(2 * M_PI * 5, 2) * 4.5e-3, 1e-12); /* sin = 1 */
  vfb_vibration off = {5, 0};
  assert_rel(vfb_gravity(&off, 0.05), 9.81, 0);
  vfb_flow f = {.mode = VFB_FLOW_PULSED, .u = 1.54, .u_amp = 1.25, .f_flow = 5};
  assert_rel(vfb_flow_u(&f, 0.05), 1.54 - 1.25, 1e-12);
  vfb_flow r = {.mode = VFB_FLOW_RAMP, .u = 0, .u_start = 2, .t_end = 10};
  assert_rel(vfb_flow_u(&r, 2.5), 1.5, 1e-12);
}

/* ------------------------------------------------------------- extremes */

static void test_extremes(void **state) {
  (void)state;
  vfb_fpe_enable();
  vfb_friction_params p = table_s3();
  const double eps[] = {0, 1e-12, 0.5, 0.62, 0.63, 0.65, 0.7};
  const double gd[] = {0, 1e-12, 1e4};
  const double th[] = {0, 1e-12, 1};
  const double dv[] = {-1e3, 0, 1e3};
  char what[160];
  for (size_t a = 0; a < N_OF(eps); a++) {
    double x = eps[a];
    assert_finite_nonneg(vfb_g0_carnahan_starling(x), "g0 CS");
    assert_finite_nonneg(vfb_g0_ma_ahmadi(x), "g0 MA");
    for (double u = 0; u <= 10; u += 5) {
      assert_finite_nonneg(vfb_drag_gidaspow(&drag, 1 - x, u), "beta");
      assert_finite_nonneg(vfb_drag_gidaspow_blend(&drag, 1 - x, u), "beta blend");
      assert_finite_nonneg(vfb_drag_ergun(&drag, 1 - x, u), "beta Ergun");
      assert_finite_nonneg(vfb_drag_wen_yu(&drag, 1 - x, u), "beta Wen-Yu");
    }
    for (size_t b = 0; b < N_OF(gd); b++)
      for (size_t c = 0; c < N_OF(th); c++)
        for (size_t d = 0; d < N_OF(dv); d++) {
          vfb_strain s = strain(gd[b], dv[d], th[c]);
          for (int m = VFB_FRICTION_NONE; m <= VFB_FRICTION_PROPOSED; m++) {
            vfb_friction_out o = vfb_friction(m, &p, x, &s);
            snprintf(what, sizeof what, "%s at eps_s %g, gdot %g, Theta %g, div %g",
                     vfb_friction_name(m), x, gd[b], th[c], dv[d]);
            assert_finite_nonneg(o.p_f, what);
            assert_finite_nonneg(o.mu_f, what);
            assert_finite_nonneg(o.dp_f_deps, what);
            assert_finite_nonneg(o.p_c, what);
          }
          double t = th[c];
          for (double beta = 0; beta <= 1e6; beta += 5e5) {
            assert_finite_nonneg(vfb_lun_shear_viscosity(&kin, x, t, beta), "mu_kin");
            assert_finite_nonneg(vfb_lun_conductivity(&kin, x, t, beta), "k_s");
          }
          assert_finite_nonneg(vfb_lun_pressure(&kin, x, t), "p_kin");
          assert_finite_nonneg(vfb_lun_dpressure_deps(&kin, x, t), "dp_kin");
          assert_finite_nonneg(vfb_lun_bulk_viscosity(&kin, x, t), "mu_b");
          assert_finite_nonneg(vfb_lun_dissipation(&kin, x, t), "dissipation");
          assert_finite_nonneg(vfb_theta_algebraic(&kin, x, dv[d], gd[b] * gd[b]), "Theta alg");
        }
  }
  /* e = 1 (no dissipation) and eps_s = 1 */
  vfb_kinetic_params elastic = kin;
  elastic.e = 1.0;
  assert_finite_nonneg(vfb_theta_algebraic(&elastic, 0.3, 0, 10), "Theta at e = 1");
  assert_finite_nonneg(vfb_g0_carnahan_starling(1.0), "g0 at 1");
  assert_finite_nonneg(vfb_drag_gidaspow(&drag, 0.0, 1.0), "beta at eps_g 0");
  vfb_fpe_disable();
}

/**
 * ## The critical-state friction in two parts
 * A solver keeps the strain part of Eqs. S2-S4 per cell and evaluates p_f at
 * many packings of one strain state: strain part, then p_c, must give the
 * very same numbers as the whole model, over dilation (including X < 0),
 * div u_s = 0, compaction (up to the cap) and zero shear and Theta. And
 * vfb_pow_whole (n_pc) must agree with pow to a few ulp.
 */
static void test_critical_state_split(void **state) {
  (void)state;
  vfb_friction_params p = table_s3();
  const double sds[] = {0.0, 1.0, 2112.5, 1e5};
  const double div[] = {-200.0, -10.0, -1e-3, 0.0, 1e-3, 5.0, 30.0, 500.0};
  const double theta[] = {0.0, 1e-4};
  const double eps[] = {0.0, 0.45, 0.5, 0.55, 0.615, 0.62, 0.625, 0.63, 0.64};
  vfb_friction_model models[] = {VFB_FRICTION_SRIVASTAVA, VFB_FRICTION_PROPOSED};
  int checked = 0, dilated_off = 0;
  for (size_t m = 0; m < 2; m++)
    for (size_t a = 0; a < 4; a++)
      for (size_t b = 0; b < 8; b++)
        for (size_t c = 0; c < 2; c++) {
          vfb_strain st = {sds[a], div[b], theta[c]};
          vfb_cs_strain cs = vfb_critical_state_strain(&p, &st);
          for (size_t e = 0; e < 9; e++) {
            vfb_friction_out whole = vfb_friction(models[m], &p, eps[e], &st);
            double dp_c,
                p_c = vfb_critical_pressure(models[m], &p, eps[e], sqrt(2.0 * sds[a]), &dp_c);
            vfb_friction_out split = vfb_friction_critical_state_at(p_c, dp_c, &cs);
            assert_true(whole.p_f == split.p_f);
            assert_true(whole.mu_f == split.mu_f);
            assert_true(whole.dp_f_deps == split.dp_f_deps);
            assert_true(whole.p_c == split.p_c);
            if (p_c > 0 && cs.x < 0 && whole.p_f == 0) dilated_off++;
            checked++;
          }
        }
  assert_int_equal(checked, 2 * 4 * 8 * 2 * 9);
  assert_true(dilated_off > 0); /* the X < 0 branch was exercised */
  for (double x = 1e-6; x < 2.0; x *= 1.37)
    for (int k = 0; k <= 12; k++) {
      double ref = pow(x, k), got = vfb_pow_whole(x, k);
      assert_true(fabs(got - ref) <= 8.0 * DBL_EPSILON * fabs(ref) + DBL_MIN);
    }
  assert_true(vfb_pow_whole(2.0, 0.5) == pow(2.0, 0.5)); /* not whole: pow itself */
}

/* The row versions the two-fluid solver calls: libmvec's vector pow (within
 * 1 ulp of pow, core/vmath.h), the same value for an element at any position
 * of an array of any length; the drag and the critical-state strain of a row
 * as the scalar functions within a few ulp (Ergun's values to the bit). */
static void test_row_versions(void **state) {
  (void)state;
  enum { N = 203 };
  double x[N], e[N], y[N], y1[N];
  for (int i = 0; i < N; i++) {
    x[i] = 1e-3 + 1.7 * i / N;
    e[i] = -3.0 + 6.0 * ((i * 37) % N) / N;
  }
  vfb_vpow(N, x, e, y);
  vfb_vpow1(N, x, -2.65, y1);
  for (int i = 0; i < N; i++) {
    assert_true(fabs(y[i] - pow(x[i], e[i])) <= 2.0 * DBL_EPSILON * fabs(pow(x[i], e[i])));
    assert_true(fabs(y1[i] - pow(x[i], -2.65)) <= 2.0 * DBL_EPSILON * pow(x[i], -2.65));
  }
  for (int n = 1; n <= 17; n++) /* every tail length, every offset */
    for (int off = 0; off + n <= N; off += 29) {
      double z[17];
      vfb_vpow(n, x + off, e + off, z);
      for (int i = 0; i < n; i++) assert_true(z[i] == y[off + i]);
    }
  assert_true(vfb_vpow_kind()[0] != 0);
  double at[N], u[N];
  for (int i = 0; i < N; i++) u[i] = (i - 100) * (i % 3 == 0 ? 1e3 : 0.37);
  vfb_vatan(N, u, at);
  for (int i = 0; i < N; i++)
    assert_true(fabs(at[i] - atan(u[i])) <= 2.0 * DBL_EPSILON * fabs(atan(u[i])));

  double eg[N], slip[N], beta[N];
  for (int i = 0; i < N; i++) {
    eg[i] = i == 0 ? 0.0 : i == 1 ? 1.0 : i == 2 ? 1.5 : 0.35 + 0.65 * i / N;
    slip[i] = (i % 7 == 0) ? 0.0 : (i % 5 == 0 ? 40.0 : 0.3 * ((i * 13) % N) / N);
    if (i % 11 == 0) slip[i] = -slip[i];
  }
  vfb_drag_beta_n(VFB_DRAG_GIDASPOW, &drag, N, eg, slip, beta);
  int dense = 0, dilute = 0;
  for (int i = 0; i < N; i++) {
    double ref = vfb_drag_gidaspow(&drag, eg[i], slip[i]);
    assert_true(isfinite(beta[i]) && beta[i] >= 0);
    if (eg[i] <= 0.8) {
      assert_true(beta[i] == ref);
      dense++;
    } else {
      assert_true(fabs(beta[i] - ref) <= 8.0 * DBL_EPSILON * ref);
      dilute += ref > 0;
    }
  }
  assert_true(dense > 20 && dilute > 20);
  vfb_drag_beta_n(VFB_DRAG_GIDASPOW_BLEND, &drag, N, eg, slip, beta);
  for (int i = 0; i < N; i++)
    assert_true(beta[i] == vfb_drag_gidaspow_blend(&drag, eg[i], slip[i]));

  vfb_friction_params p = table_s3();
  double sds[N], div[N], th[N];
  vfb_cs_strain cs[N];
  for (int i = 0; i < N; i++) {
    sds[i] = (i % 9) * 300.0;
    div[i] = i % 13 == 0 ? 0.0 : -200.0 + 400.0 * ((i * 17) % N) / N;
    th[i] = (i % 3) * 1e-4;
  }
  vfb_critical_state_strain_n(&p, N, sds, div, th, cs);
  int powered = 0;
  for (int i = 0; i < N; i++) {
    vfb_strain st = {sds[i], div[i], th[i]};
    vfb_cs_strain ref = vfb_critical_state_strain(&p, &st);
    assert_true(cs[i].zeta == ref.zeta && cs[i].n == ref.n && cs[i].x == ref.x);
    assert_true(cs[i].capped == ref.capped);
    assert_true(fabs(cs[i].ratio - ref.ratio) <= 4.0 * DBL_EPSILON * ref.ratio);
    powered += ref.x > 0 && div[i] != 0 && !ref.capped;
  }
  assert_true(powered > 50);

  /* the proposed p_c of a row: both branches and below eps_s,minf */
  double eps[N], gd[N], pc[N], dpc[N];
  int shear = 0, packing = 0;
  for (int i = 0; i < N; i++) {
    eps[i] = 0.45 + 0.2 * i / N; /* 0.45 .. 0.65: every branch, past eps_s,max */
    gd[i] = (i % 4) * 7.0;
  }
  vfb_p_c_proposed_n(&p, N, eps, gd, pc, dpc);
  for (int i = 0; i < N; i++) {
    double dref, ref = vfb_p_c_proposed(&p, eps[i], gd[i], &dref);
    assert_true(isfinite(pc[i]) && pc[i] >= 0 && isfinite(dpc[i]) && dpc[i] >= 0);
    if (eps[i] > p.eps_s_max - p.delta || !(eps[i] >= p.eps_s_minf)) {
      assert_true(pc[i] == ref && dpc[i] == dref); /* no arctangent: to the bit */
      packing += eps[i] > p.eps_s_max - p.delta;
    } else {
      assert_true(fabs(pc[i] - ref) <= 8.0 * DBL_EPSILON * ref);
      assert_true(fabs(dpc[i] - dref) <= 8.0 * DBL_EPSILON * dref);
      shear += ref > 0;
    }
  }
  assert_true(shear > 50 && packing > 10);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_drag_values),
      cmocka_unit_test(test_drag_blend_continuity),
      cmocka_unit_test(test_radial),
      cmocka_unit_test(test_lun),
      cmocka_unit_test(test_lun_pressure_slope),
      cmocka_unit_test(test_theta_algebraic),
      cmocka_unit_test(test_schaeffer),
      cmocka_unit_test(test_srivastava),
      cmocka_unit_test(test_proposed),
      cmocka_unit_test(test_fig6g_reference_numbers),
      cmocka_unit_test(test_continuity),
      cmocka_unit_test(test_derivatives),
      cmocka_unit_test(test_eps_cap),
      cmocka_unit_test(test_umf),
      cmocka_unit_test(test_flow_and_gravity),
      cmocka_unit_test(test_extremes),
      cmocka_unit_test(test_critical_state_split),
      cmocka_unit_test(test_row_versions),
  };
  return cmocka_run_group_tests_name("closures", tests, NULL, NULL);
}
