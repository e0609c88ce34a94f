/**
 * # Tests of the granular-temperature equation of tfm2d (kinetic.theta = pde)
 *
 * Physical facts: a uniform bed at rest without gas cools as Haff's law with
 * the closure's dissipation; in steady simple shear the equation reaches the
 * local balance production = dissipation (the algebraic Theta); Theta stays
 * finite and >= 0 at the extremes (huge shear, Theta = 0, packed beds,
 * Gamma = 3); the solver with the PDE keeps solids mass, a settled bed at
 * rest, and restarts bit for bit; a scene with the algebraic Theta does not
 * depend on kinetic.theta_init (the PDE code is not on its path).
 */
#include "tfm2d_fixture.h"
#include "vfb_test.h"

#include "core/scene.h"
#include "core/status.h"
#include "tfm2d/tfm2d.h"

#include <stdlib.h>
#include <string.h>

/* A homogeneous state for the Theta equation alone: eps_s uniform in every
 * cell, no fluxes, no drag (no gas), solids velocity u(z) = rate (z - L/2). */
static void homogeneous(vfb_tfm2d *S, double eps, double theta, double rate) {
  size_t nc = vfb_grid2d_size(vfb_tfm2d_grid(S), VFB_FIELD_CELL),
         nxf = vfb_grid2d_size(vfb_tfm2d_grid(S), VFB_FIELD_XFACE),
         nzf = vfb_grid2d_size(vfb_tfm2d_grid(S), VFB_FIELD_ZFACE);
  for (size_t k = 0; k < nc; k++) {
    vfb_tfm2d_field(S, VFB_TFM2D_EPS_S)[k] = vfb_tfm2d_field(S, VFB_TFM2D_EPS_S_OLD)[k] = eps;
    vfb_tfm2d_field(S, VFB_TFM2D_THETA)[k] = theta;
    vfb_tfm2d_field(S, VFB_TFM2D_BETA_CELL)[k] = 0;
  }
  for (size_t k = 0; k < nxf; k++) vfb_tfm2d_field(S, VFB_TFM2D_FLUX_S_X)[k] = 0;
  for (size_t k = 0; k < nzf; k++)
    vfb_tfm2d_field(S, VFB_TFM2D_FLUX_S_Z)[k] = vfb_tfm2d_field(S, VFB_TFM2D_U_S_Z)[k] = 0;
  for (int j = 0; j < vfb_tfm2d_params_of(S)->nz; j++)
    for (int i = 0; i < vfb_tfm2d_params_of(S)->nx; i++)
      vfb_tfm2d_field(S, VFB_TFM2D_U_S_X)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, j)] =
          rate * ((j + 0.5) * vfb_tfm2d_params_of(S)->h - 0.5 * vfb_tfm2d_params_of(S)->height);
}

static double theta_at(const vfb_tfm2d *S, int i, int j) {
  return vfb_tfm2d_field_const(S, VFB_TFM2D_THETA)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, j)];
}

/* Haff's law: (3/2) eps rho dTheta/dt = -gamma = -K Theta^(3/2), so
 * Theta(t) = Theta0 / (1 + c sqrt(Theta0) t / 2)^2 with
 * c = (2/3) gamma(Theta0) / (eps rho Theta0^(3/2)) (closure's dissipation). */
static void test_haff_cooling(void **state) {
  (void)state;
  vfb_tfm2d *S = make("kinetic.theta=pde", NULL);
  double eps = 0.55, th0 = 1e-3;
  homogeneous(S, eps, th0, 0.0);
  double gam0 = vfb_lun_dissipation(&vfb_tfm2d_params_of(S)->kin, eps, th0);
  double c = 2.0 / 3.0 * gam0 / (eps * vfb_tfm2d_params_of(S)->rho_s * pow(th0, 1.5));
  double t_end = 4.0 / (c * sqrt(th0)); /* Theta falls to Theta0 / 9 */
  int n = 400;
  double dt = t_end / n, worst = 0;
  for (int k = 1; k <= n; k++) {
    assert_int_equal(vfb_tfm2d_theta_solve(S, dt), VFB_SUCCESS);
    double exact = th0 / pow(1.0 + 0.5 * c * sqrt(th0) * k * dt, 2);
    for (int j = 0; j < vfb_tfm2d_params_of(S)->nz; j += 7)
      for (int i = 0; i < vfb_tfm2d_params_of(S)->nx; i += 3)
        worst = fmax(worst, fabs(theta_at(S, i, j) / exact - 1.0));
  }
  print_message(
      "Haff: Theta0 %.1e -> %.3e m^2/s^2 in %.3e s (%d steps), worst relative error %.2e\n", th0,
      theta_at(S, 2, 10), t_end, n, worst);
  assert_true(worst < 0.02);
  vfb_tfm2d_free(S);
}

/* Steady simple shear u = rate (z - L/2): production 2 mu_kin D:D balances
 * gamma, i.e. the local-equilibrium (algebraic) Theta of the same Lun
 * closures: mu_kin = mu(1) sqrt(Theta) (no drag), gamma = gamma(1) Theta^1.5,
 * so Theta = 2 mu(1) D:D / gamma(1) with D:D = rate^2 / 2. Asserted to 1 %.
 * MFiX's algebraic Theta (vfb_theta_algebraic: Syamlal's K1..K4,
 * docs/closures.md 5.1) is printed for comparison, not asserted: its viscosity
 * K3 eps sqrt(Theta) is not Lun's mu_kin (no (2+alpha)/3 factor, other
 * density dependence), so at eps_s = 0.55 the two local equilibria differ by
 * about 20 % whatever the numerics. */
static void test_simple_shear_reaches_algebraic(void **state) {
  (void)state;
  vfb_tfm2d *S = make("kinetic.theta=pde;kinetic.theta_init=1e-6", NULL);
  double eps = 0.55, rate = 20.0;
  homogeneous(S, eps, 1e-6, rate);
  double dt = 1e-3, prev = 0;
  int it;
  for (it = 0; it < 5000; it++) {
    assert_int_equal(vfb_tfm2d_theta_solve(S, dt), VFB_SUCCESS);
    double th = theta_at(S, 3, vfb_tfm2d_params_of(S)->nz / 2);
    if (it > 10 && fabs(th - prev) < 1e-9 * th) break;
    prev = th;
  }
  double th = theta_at(S, 3, vfb_tfm2d_params_of(S)->nz / 2);
  double sds = 0.5 * rate * rate; /* D:D for simple shear, tr D = 0 */
  double m1 = vfb_lun_shear_viscosity(&vfb_tfm2d_params_of(S)->kin, eps, 1.0, 0.0),
         g1 = vfb_lun_dissipation(&vfb_tfm2d_params_of(S)->kin, eps, 1.0);
  double th_balance = 2.0 * m1 * sds / g1;
  double th_alg = vfb_theta_algebraic(&vfb_tfm2d_params_of(S)->kin, eps, 0.0, sds);
  print_message(
      "simple shear %.0f 1/s, eps_s %.2f: PDE %.5e after %d steps, Lun balance %.5e (%.2e), "
      "algebraic %.5e (%.2e)\n",
      rate, eps, th, it, th_balance, th / th_balance - 1, th_alg, th / th_alg - 1);
  assert_rel(th, th_balance, 0.01);
  assert_true(th_alg > 0);
  vfb_tfm2d_free(S);
}

/* Extremes of the equation alone: a shear of 1e4 1/s (Theta at its cap, finite),
 * Theta = 0 everywhere with shear (leaves 0, stays >= 0), and a bed with
 * empty cells and strong in/outflow fluxes (>= 0). */
static void test_theta_extremes(void **state) {
  (void)state;
  vfb_tfm2d *S = make("kinetic.theta=pde", NULL);
  homogeneous(S, 0.6, 1e-4, 1e4);
  for (int k = 0; k < 50; k++) assert_int_equal(vfb_tfm2d_theta_solve(S, 1e-4), VFB_SUCCESS);
  size_t nc = vfb_grid2d_size(vfb_tfm2d_grid(S), VFB_FIELD_CELL);
  for (size_t k = 0; k < nc; k++)
    assert_true(isfinite(vfb_tfm2d_field(S, VFB_TFM2D_THETA)[k]) &&
                vfb_tfm2d_field(S, VFB_TFM2D_THETA)[k] >= 0 &&
                vfb_tfm2d_field(S, VFB_TFM2D_THETA)[k] <= vfb_tfm2d_params_of(S)->theta_max);
  assert_true(theta_at(S, 1, vfb_tfm2d_params_of(S)->nz / 2) == vfb_tfm2d_params_of(S)->theta_max);
  homogeneous(S, 0.3, 0.0, 50.0);
  assert_int_equal(vfb_tfm2d_theta_solve(S, 1e-4), VFB_SUCCESS);
  assert_true(theta_at(S, 1, vfb_tfm2d_params_of(S)->nz / 2) > 0);
  /* checkerboard of empty and full cells, random large fluxes */
  homogeneous(S, 0.5, 1e-3, 5.0);
  unsigned r = 12345;
  for (int j = 0; j < vfb_tfm2d_params_of(S)->nz; j++)
    for (int i = 0; i < vfb_tfm2d_params_of(S)->nx; i++) {
      vfb_tfm2d_field(S, VFB_TFM2D_EPS_S_OLD)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, j)] =
          (i + j) % 2 ? 0.0 : 0.6;
      r = r * 1103515245u + 12345u;
      vfb_tfm2d_field(S, VFB_TFM2D_FLUX_S_X)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, j)] =
          ((double)(r >> 8) / (1u << 24) - 0.5) * 10.0;
      r = r * 1103515245u + 12345u;
      if (j > 0)
        vfb_tfm2d_field(S, VFB_TFM2D_FLUX_S_Z)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, j)] =
            ((double)(r >> 8) / (1u << 24) - 0.5) * 10.0;
    }
  assert_int_equal(vfb_tfm2d_theta_solve(S, 1e-3), VFB_SUCCESS);
  for (size_t k = 0; k < nc; k++)
    assert_true(isfinite(vfb_tfm2d_field(S, VFB_TFM2D_THETA)[k]) &&
                vfb_tfm2d_field(S, VFB_TFM2D_THETA)[k] >= 0);
  vfb_tfm2d_free(S);
}

/* The full solver with the PDE: a settled bed stays at rest and carries its
 * weight; mass to round-off; Theta finite and >= 0. */
static void test_settled_bed_pde(void **state) {
  (void)state;
  const char *models[] = {"proposed", "schaeffer", "srivastava"};
  for (int m = 0; m < 3; m++) {
    char sets[160];
    snprintf(sets, sizeof sets, "flow.u=0;friction.model=%s;kinetic.theta=pde", models[m]);
    vfb_tfm2d *S = make(sets, NULL);
    double v0 = vfb_tfm2d_solids_volume(S);
    if (vfb_tfm2d_advance(S, 0.5)) fail_msg("%s: %s", models[m], vfb_last_error());
    double umax = 0, thmax = 0;
    while (vfb_tfm2d_time(S) < 0.6 - 1e-12) {
      assert_int_equal(vfb_tfm2d_step(S, 0.6), VFB_SUCCESS);
      umax = fmax(umax, vfb_tfm2d_max_us(S));
    }
    size_t nc = vfb_grid2d_size(vfb_tfm2d_grid(S), VFB_FIELD_CELL);
    for (size_t k = 0; k < nc; k++) {
      assert_true(isfinite(vfb_tfm2d_field(S, VFB_TFM2D_THETA)[k]) &&
                  vfb_tfm2d_field(S, VFB_TFM2D_THETA)[k] >= 0);
      thmax = fmax(thmax, vfb_tfm2d_field(S, VFB_TFM2D_THETA)[k]);
    }
    print_message("settled (pde) %-10s max |u_s| %.2e m/s, plate stress / W %.5f, max Theta %.2e\n",
                  models[m], umax, vfb_tfm2d_plate_stress(S) / vfb_tfm2d_weight(S), thmax);
    assert_true(umax < 1e-3);
    assert_rel(vfb_tfm2d_plate_stress(S), vfb_tfm2d_weight(S), 0.01);
    assert_rel(vfb_tfm2d_solids_volume(S), v0, 1e-10);
    vfb_tfm2d_free(S);
  }
}

/* Extremes with the PDE: each model packed to eps_max - 0.005 and Gamma = 3
 * at dt_max: run or stop cleanly, never a NaN; Theta >= 0. */
static void run_extreme(const char *extra, double t_end) {
  vfb_tfm2d *S = make(extra, NULL);
  double v0 = vfb_tfm2d_solids_volume(S);
  int st = vfb_tfm2d_advance(S, t_end);
  if (st) {
    const char *m = vfb_last_error();
    if (!strstr(m, "cell") || !strstr(m, "hint")) fail_msg("unclear stop: %s", m);
    print_message("extreme (pde) [%s] stopped at t = %.4f s: %.160s\n", extra, vfb_tfm2d_time(S),
                  m);
  } else {
    print_message("extreme (pde) [%s] ran to %.3f s, max eps_s %.5f (cap %.5f)\n", extra,
                  vfb_tfm2d_time(S), vfb_tfm2d_max_eps(S, NULL, NULL),
                  vfb_tfm2d_params_of(S)->eps_s_cap);
    assert_true(vfb_tfm2d_max_eps(S, NULL, NULL) <= vfb_tfm2d_params_of(S)->eps_s_cap);
  }
  size_t nc = vfb_grid2d_size(vfb_tfm2d_grid(S), VFB_FIELD_CELL);
  for (size_t k = 0; k < nc; k++) {
    assert_true(isfinite(vfb_tfm2d_field(S, VFB_TFM2D_EPS_S)[k]) &&
                isfinite(vfb_tfm2d_field(S, VFB_TFM2D_P_G)[k]));
    assert_true(isfinite(vfb_tfm2d_field(S, VFB_TFM2D_THETA)[k]) &&
                vfb_tfm2d_field(S, VFB_TFM2D_THETA)[k] >= 0);
  }
  assert_rel(vfb_tfm2d_solids_volume(S), v0, 1e-10);
  vfb_tfm2d_free(S);
}

static void test_extremes_pde(void **state) {
  (void)state;
  const char *models[] = {"schaeffer", "srivastava", "proposed"};
  for (int k = 0; k < 3; k++) {
    char extra[256];
    snprintf(extra, sizeof extra,
             "kinetic.theta=pde;bed.eps_s_init=0.625;bed.height=0.09;friction.model=%s;flow.u_over_"
             "umf=1;"
             "tfm2d.init_noise=0",
             models[k]);
    run_extreme(extra, 0.1);
  }
  run_extreme(
      "kinetic.theta=pde;vibration.amplitude=0.0298;vibration.frequency=5;flow.u_over_umf=1.37;"
      "tfm2d.dt_init=4e-4",
      0.2);
}

/* Bit for bit: a checkpoint written mid-run and read into a fresh solver
 * continues exactly as the uninterrupted run (Theta is state). And the
 * algebraic Theta does not see kinetic.theta_init. */
static void test_restart_and_algebraic_untouched(void **state) {
  (void)state;
  const char *sets =
      "kinetic.theta=pde;flow.u_over_umf=1.37;vibration.frequency=5;vibration.amplitude=4.5e-3";
  vfb_tfm2d *A = make(sets, NULL);
  assert_int_equal(vfb_tfm2d_advance(A, 0.05), VFB_SUCCESS);
  const char *ck = "test_tfm2d_theta.ckpt";
  assert_int_equal(vfb_tfm2d_checkpoint_write(A, ck, NULL, 0), VFB_SUCCESS);
  vfb_tfm2d *B = make(sets, NULL);
  assert_int_equal(vfb_tfm2d_checkpoint_read(B, ck, NULL, 0), VFB_SUCCESS);
  remove(ck);
  assert_int_equal(vfb_tfm2d_advance(A, 0.08), VFB_SUCCESS);
  assert_int_equal(vfb_tfm2d_advance(B, 0.08), VFB_SUCCESS);
  size_t nc = vfb_grid2d_size(vfb_tfm2d_grid(A), VFB_FIELD_CELL);
  assert_memory_equal(vfb_tfm2d_field(A, VFB_TFM2D_THETA), vfb_tfm2d_field(B, VFB_TFM2D_THETA),
                      nc * sizeof(double));
  assert_memory_equal(vfb_tfm2d_field(A, VFB_TFM2D_EPS_S), vfb_tfm2d_field(B, VFB_TFM2D_EPS_S),
                      nc * sizeof(double));
  vfb_tfm2d_free(A);
  vfb_tfm2d_free(B);
  const char *alg = "flow.u_over_umf=1.37;vibration.frequency=5;vibration.amplitude=4.5e-3";
  char alg2[256];
  snprintf(alg2, sizeof alg2, "%s;kinetic.theta_init=0.05", alg);
  vfb_tfm2d *C = make(alg, NULL), *D = make(alg2, NULL);
  assert_int_equal(vfb_tfm2d_advance(C, 0.03), VFB_SUCCESS);
  assert_int_equal(vfb_tfm2d_advance(D, 0.03), VFB_SUCCESS);
  assert_memory_equal(vfb_tfm2d_field(C, VFB_TFM2D_EPS_S), vfb_tfm2d_field(D, VFB_TFM2D_EPS_S),
                      nc * sizeof(double));
  vfb_tfm2d_free(C);
  vfb_tfm2d_free(D);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_haff_cooling),   cmocka_unit_test(test_simple_shear_reaches_algebraic),
      cmocka_unit_test(test_theta_extremes), cmocka_unit_test(test_settled_bed_pde),
      cmocka_unit_test(test_extremes_pde),   cmocka_unit_test(test_restart_and_algebraic_untouched),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
