/**
 * # Tests of the depth-averaged wall friction of tfm2d (tfm2d.wall_friction)
 *
 * Physical facts: in a bed at rest 2 mm deep the plate and the front/back
 * walls together carry the bed's weight, and the walls carry no more than
 * the fully mobilized Coulomb (Janssen) limit allows; a bed sliding
 * sideways decelerates at the Coulomb rate 2 tan(phi_w) int p_s / (D int
 * eps_s rho_s) and stops without reversing; off, nothing changes. With
 * the Johnson-Jackson wall (tfm2d.wall_friction = johnson_jackson): a bed
 * at rest keeps its wall share (its frictional part, the critical-state
 * p_c, holds the bed as Coulomb's p_s does); specularity 0 and a
 * frictionless wall exert no shear on a sliding, agitated bed; the
 * collisional part alone decelerates it at 2 int F2 u_s / (D int eps_s
 * rho_s), F2 = (pi sqrt3 / 6) phi' rho_s (eps_s / eps_s,max) g0 sqrt(Theta).
 */
#include "tfm2d_fixture.h"
#include "vfb_test.h"

#include "core/scene.h"
#include "core/status.h"
#include "tfm2d/tfm2d.h"

#include <stdlib.h>
#include <string.h>

/* A bed at rest 2 mm deep between walls of the kind `wall` (0.5 s): the
 * walls carry a real share, plate + walls = weight (1 %), and the plate
 * carries at least Janssen's fully mobilized bound (coefficient 1, sigma_n
 * = p_s: dp/dz = -w - (2 tan phi_w / D) p, p(H) = 0, so the plate carries
 * W (L/H)(1 - exp(-H/L)), L = D / (2 tan phi_w)). */
static void bed_at_rest_walls_share(const char *wall) {
  char sets[256];
  snprintf(sets, sizeof sets, "flow.u=0;tfm2d.wall_friction=%s;domain.depth=0.002", wall);
  vfb_tfm2d *S = make(sets, NULL);
  if (vfb_tfm2d_advance(S, 0.5)) fail_msg("%s", vfb_last_error());
  double W = vfb_tfm2d_weight(S), plate = vfb_tfm2d_plate_stress(S),
         wall_f = vfb_tfm2d_wall_force(S);
  double H = vfb_tfm2d_bed_height(S),
         L = vfb_tfm2d_params_of(S)->depth / (2.0 * vfb_tfm2d_params_of(S)->tan_phi_w);
  double janssen = L / H * (1.0 - exp(-H / L));
  print_message("%s bed at rest, D = 2 mm: plate %.4f W, walls %.4f W, sum %.4f W; Janssen (fully "
                "mobilized) plate >= %.4f W; max |u_s| %.2e m/s\n",
                wall, plate / W, wall_f / W, (plate + wall_f) / W, janssen, vfb_tfm2d_max_us(S));
  assert_true(wall_f > 0.1 * W);
  assert_rel(plate + wall_f, W, 0.01);
  assert_true(plate >= (janssen - 0.01) * W);
  vfb_tfm2d_free(S);
}

static void test_bed_at_rest_walls_share(void **state) {
  (void)state;
  bed_at_rest_walls_share("coulomb");
  /* a deep bed (D = 1 m): the walls carry below 1 % */
  vfb_tfm2d *S = make("flow.u=0;tfm2d.wall_friction=coulomb;domain.depth=1", NULL);
  if (vfb_tfm2d_advance(S, 0.5)) fail_msg("%s", vfb_last_error());
  assert_rel(vfb_tfm2d_plate_stress(S), vfb_tfm2d_weight(S), 0.01);
  vfb_tfm2d_free(S);
}

static double solids_x_momentum(const vfb_tfm2d *S, double *mass, double *ps_int, double *umin) {
  double m = 0, mom = 0, pint = 0;
  *umin = 1e30;
  for (int j = 0; j < vfb_tfm2d_params_of(S)->nz; j++)
    for (int i = 0; i < vfb_tfm2d_params_of(S)->nx; i++) {
      double e = vfb_tfm2d_field_const(S, VFB_TFM2D_EPS_S)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, j)];
      double ef = 0.5 * (e + vfb_tfm2d_field_const(
                                 S, VFB_TFM2D_EPS_S)[vfb_grid2d_at(vfb_tfm2d_grid(S), i - 1, j)]);
      double u = vfb_tfm2d_field_const(S, VFB_TFM2D_U_S_X)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, j)];
      m += ef * vfb_tfm2d_params_of(S)->rho_s;
      mom += ef * vfb_tfm2d_params_of(S)->rho_s * u;
      pint += vfb_tfm2d_field_const(S, VFB_TFM2D_P_S)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, j)];
      if (ef > 0.1) *umin = fmin(*umin, u);
    }
  double a = vfb_tfm2d_params_of(S)->h * vfb_tfm2d_params_of(S)->h;
  *mass = m * a;
  *ps_int = pint * a;
  return mom * a;
}

/* A settled bed set sliding sideways at 0.2 m/s (gas along): the walls
 * decelerate it at 2 tan(phi_w) int p_s / (D int eps_s rho_s) (drag, the
 * periodic gas pressure and the internal stress add no net x-force); it
 * slows monotonically and never reverses. The mean-rate stop time u0 / a is
 * not a stop of the whole bed: the top layers, where p_s -> 0, are braked
 * only through the internal stress and slide longer (measured: mean u_s
 * 0.125 u0 after 1.5 u0 / a). */
static void test_sliding_bed_coulomb_deceleration(void **state) {
  (void)state;
  vfb_tfm2d *S = make("flow.u=0;tfm2d.wall_friction=coulomb;domain.depth=0.02", NULL);
  if (vfb_tfm2d_advance(S, 0.3)) fail_msg("%s", vfb_last_error());
  size_t nxf = vfb_grid2d_size(vfb_tfm2d_grid(S), VFB_FIELD_XFACE);
  double u0 = 0.2;
  for (size_t k = 0; k < nxf; k++)
    vfb_tfm2d_field(S, VFB_TFM2D_U_S_X)[k] += u0, vfb_tfm2d_field(S, VFB_TFM2D_U_G_X)[k] += u0;
  double mass, pint, umin;
  double p0 = solids_x_momentum(S, &mass, &pint, &umin);
  double decel =
      2.0 * vfb_tfm2d_params_of(S)->tan_phi_w * pint / (vfb_tfm2d_params_of(S)->depth * mass);
  double t0 = vfb_tfm2d_time(S), t1 = t0 + 0.25 * u0 / decel;
  if (vfb_tfm2d_advance(S, t1)) fail_msg("%s", vfb_last_error());
  double p1 = solids_x_momentum(S, &mass, &pint, &umin);
  double measured = (p0 - p1) / mass / (vfb_tfm2d_time(S) - t0);
  print_message(
      "sliding bed: deceleration %.4f m/s^2, Coulomb %.4f m/s^2 (ratio %.4f); stop time %.3f s\n",
      measured, decel, measured / decel, u0 / decel);
  assert_rel(measured, decel, 0.03);
  double t_stop = t0 + 1.5 * u0 / decel, worst_neg = 0, prev = p1;
  while (vfb_tfm2d_time(S) < t_stop - 1e-12) {
    assert_int_equal(vfb_tfm2d_step(S, t_stop), VFB_SUCCESS);
    double pm = solids_x_momentum(S, &mass, &pint, &umin);
    assert_true(pm <= prev * (1.0 + 1e-12));
    prev = pm;
    worst_neg = fmin(worst_neg, umin);
  }
  double pend = solids_x_momentum(S, &mass, &pint, &umin);
  print_message("after 1.5 stop times: mean u_s %.2e m/s, most negative u_s on the way %.2e m/s\n",
                pend / mass, worst_neg);
  assert_true(pend / mass >= 0 && pend / mass < 0.2 * u0);
  assert_true(worst_neg > -0.01 * u0);
  vfb_tfm2d_free(S);
}

/* A bed at rest between Johnson-Jackson walls: at rest Theta -> 0, so the
 * collisional part vanishes and the frictional part carries the wall share
 * (sigma_f = p_c, which in a bed at rest is its p_s): the same bounds as
 * Coulomb's. */
static void test_jj_bed_at_rest_keeps_wall_share(void **state) {
  (void)state;
  bed_at_rest_walls_share("johnson_jackson");
}

/* the x-momentum the walls take in the step just made, per m of depth:
 * sum over the x-faces of k_w u_s^{n+1} h^2 dt (k_w implicit, xW) */
static double wall_x_impulse(const vfb_tfm2d *S, double dt) {
  double s = 0;
  for (int j = 0; j < vfb_tfm2d_params_of(S)->nz; j++)
    for (int i = 0; i < vfb_tfm2d_params_of(S)->nx; i++) {
      size_t k = vfb_grid2d_at(vfb_tfm2d_grid(S), i, j);
      s += vfb_tfm2d_field_const(S, VFB_TFM2D_WALL_COEF_X)[k] *
           vfb_tfm2d_field_const(S, VFB_TFM2D_U_S_X)[k];
    }
  return s * vfb_tfm2d_params_of(S)->h * vfb_tfm2d_params_of(S)->h * dt;
}

/* An agitated bed (bubbling at 2 U_mf, Theta from its equation) set sliding
 * at 0.2 m/s between frictionless walls (phi_w = 0). The collisional
 * coefficient of a cell is (pi sqrt3 / 6) phi' rho_s (eps_s / eps_s,max) g0
 * sqrt(Theta) (the densest cell's, against that formula to 1e-9); with
 * specularity 0 the walls take no momentum (it changes by less than 1 %
 * over 20 ms, through the drag to the gas); with specularity 0.3 the
 * momentum lost is the impulse of the collisional wall force 2 F2 u_s / D,
 * step by step (within 2 %). */
static void test_jj_specularity_limits(void **state) {
  (void)state;
  const char *base = "tfm2d.wall_friction=johnson_jackson;domain.depth=0.002;"
                     "material.phi_w_deg=0;kinetic.theta=pde;flow.u_over_umf=2";
  for (int c = 0; c < 2; c++) {
    char sets[512];
    snprintf(sets, sizeof sets, "%s;tfm2d.wall_specularity=%s", base, c == 0 ? "0" : "0.3");
    vfb_tfm2d *S = make(sets, NULL);
    if (vfb_tfm2d_advance(S, 0.3)) fail_msg("%s", vfb_last_error());
    size_t nxf = vfb_grid2d_size(vfb_tfm2d_grid(S), VFB_FIELD_XFACE);
    for (size_t k = 0; k < nxf; k++)
      vfb_tfm2d_field(S, VFB_TFM2D_U_S_X)[k] += 0.2, vfb_tfm2d_field(S, VFB_TFM2D_U_G_X)[k] += 0.2;
    double mass, pint, umin;
    double p0 = solids_x_momentum(S, &mass, &pint, &umin), t0 = vfb_tfm2d_time(S), impulse = 0;
    int ci = 0, cj = 0;
    double e = 0, th = 0;
    while (vfb_tfm2d_time(S) < t0 + 0.02 - 1e-12) {
      double t_prev = vfb_tfm2d_time(S);
      /* the densest cell's eps_s^n and Theta^n, from which the step takes F2 */
      e = vfb_tfm2d_max_eps(S, &ci, &cj),
      th = vfb_tfm2d_field(S, VFB_TFM2D_THETA)[vfb_grid2d_at(vfb_tfm2d_grid(S), ci, cj)];
      assert_int_equal(vfb_tfm2d_step(S, t0 + 0.02), VFB_SUCCESS);
      impulse += wall_x_impulse(S, vfb_tfm2d_time(S) - t_prev);
    }
    double p1 = solids_x_momentum(S, &mass, &pint, &umin);
    /* F2 of that cell in the last step against the formula */
    double g0 = vfb_g0(vfb_tfm2d_params_of(S)->kin.rdf, e);
    double f2 = M_PI * sqrt(3.0) / 6.0 * vfb_tfm2d_params_of(S)->specularity *
                vfb_tfm2d_params_of(S)->rho_s * e / vfb_tfm2d_params_of(S)->fric.eps_s_max * g0 *
                sqrt(th);
    print_message("JJ, specularity %.1f, phi_w = 0: momentum %.4g -> %.4g kg m/s per m, the "
                  "walls' impulse %.4g; F2 of cell (%d, %d) %.4g kg/(m^2 s), formula %.4g\n",
                  vfb_tfm2d_params_of(S)->specularity, p0, p1, impulse, ci, cj,
                  vfb_tfm2d_field(S, VFB_TFM2D_WALL_KC)[vfb_grid2d_at(vfb_tfm2d_grid(S), ci, cj)],
                  f2);
    if (c == 0) {
      assert_true(impulse == 0.0);
      assert_true(fabs(p1 - p0) < 0.01 * p0);
    } else {
      assert_true(th > 0);
      assert_rel(vfb_tfm2d_field(S, VFB_TFM2D_WALL_KC)[vfb_grid2d_at(vfb_tfm2d_grid(S), ci, cj)],
                 f2, 1e-9);
      assert_true(impulse > 0.2 * p0); /* the walls brake it */
      assert_rel(p0 - p1, impulse, 0.02);
    }
    vfb_tfm2d_free(S);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_bed_at_rest_walls_share),
      cmocka_unit_test(test_sliding_bed_coulomb_deceleration),
      cmocka_unit_test(test_jj_bed_at_rest_keeps_wall_share),
      cmocka_unit_test(test_jj_specularity_limits),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
