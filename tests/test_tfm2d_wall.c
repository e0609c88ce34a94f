/**
 * # Tests of the depth-averaged wall friction of tfm2d (tfm2d.wall_friction)
 *
 * Physical facts: in a bed at rest 2 mm deep the plate and the front/back
 * walls together carry the bed's weight, and the walls carry no more than
 * the fully mobilized Coulomb (Janssen) limit allows; a bed sliding
 * sideways decelerates at the Coulomb rate 2 tan(phi_w) int p_s / (D int
 * eps_s rho_s) and stops without reversing; off, nothing changes.
 */
#include "tfm2d_fixture.h"
#include "vfb_test.h"

#include "core/scene.h"
#include "core/status.h"
#include "tfm2d/tfm2d.h"

#include <stdlib.h>
#include <string.h>

/* Janssen with coefficient 1 (sigma_n = p_s), the walls fully mobilized:
 * dp/dz = -w - (2 tan phi_w / D) p, p(H) = 0, so the plate carries
 * W (L/H)(1 - exp(-H/L)), L = D / (2 tan phi_w): the least it can carry. */
static void test_bed_at_rest_walls_share(void **state) {
  (void)state;
  vfb_tfm2d *S = make("flow.u=0;tfm2d.wall_friction=coulomb;domain.depth=0.002", NULL);
  if (vfb_tfm2d_advance(S, 0.5)) fail_msg("%s", vfb_last_error());
  double W = vfb_tfm2d_weight(S), plate = vfb_tfm2d_plate_stress(S), wall = vfb_tfm2d_wall_force(S);
  double H = vfb_tfm2d_bed_height(S), L = S->P.depth / (2.0 * S->P.tan_phi_w);
  double janssen = L / H * (1.0 - exp(-H / L));
  print_message(
      "bed at rest, D = 2 mm: plate %.4f W, walls %.4f W, sum %.4f W; Janssen (fully mobilized) "
      "plate >= %.4f W; max |u_s| %.2e m/s\n",
      plate / W, wall / W, (plate + wall) / W, janssen, vfb_tfm2d_max_us(S));
  /* the walls carry a real share, and plate + walls = weight (1 %) */
  assert_true(wall > 0.1 * W);
  assert_rel(plate + wall, W, 0.01);
  assert_true(plate >= (janssen - 0.01) * W);
  vfb_tfm2d_free(S);
  /* a deep bed (D = 1 m): the walls carry below 1 % */
  S = make("flow.u=0;tfm2d.wall_friction=coulomb;domain.depth=1", NULL);
  if (vfb_tfm2d_advance(S, 0.5)) fail_msg("%s", vfb_last_error());
  assert_rel(vfb_tfm2d_plate_stress(S), vfb_tfm2d_weight(S), 0.01);
  vfb_tfm2d_free(S);
}

static double solids_x_momentum(const vfb_tfm2d *S, double *mass, double *ps_int, double *umin) {
  double m = 0, mom = 0, pint = 0;
  *umin = 1e30;
  for (int j = 0; j < S->P.nz; j++)
    for (int i = 0; i < S->P.nx; i++) {
      double e = S->eps[vfb_grid2d_at(&S->g, i, j)];
      double ef = 0.5 * (e + S->eps[vfb_grid2d_at(&S->g, i - 1, j)]);
      double u = S->us[vfb_grid2d_at(&S->g, i, j)];
      m += ef * S->P.rho_s;
      mom += ef * S->P.rho_s * u;
      pint += S->ps[vfb_grid2d_at(&S->g, i, j)];
      if (ef > 0.1) *umin = fmin(*umin, u);
    }
  double a = S->P.h * S->P.h;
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
  size_t nxf = vfb_grid2d_size(&S->g, VFB_FIELD_XFACE);
  double u0 = 0.2;
  for (size_t k = 0; k < nxf; k++) S->us[k] += u0, S->ug[k] += u0;
  double mass, pint, umin;
  double p0 = solids_x_momentum(S, &mass, &pint, &umin);
  double decel = 2.0 * S->P.tan_phi_w * pint / (S->P.depth * mass);
  double t0 = S->t, t1 = t0 + 0.25 * u0 / decel;
  if (vfb_tfm2d_advance(S, t1)) fail_msg("%s", vfb_last_error());
  double p1 = solids_x_momentum(S, &mass, &pint, &umin);
  double measured = (p0 - p1) / mass / (S->t - t0);
  print_message(
      "sliding bed: deceleration %.4f m/s^2, Coulomb %.4f m/s^2 (ratio %.4f); stop time %.3f s\n",
      measured, decel, measured / decel, u0 / decel);
  assert_rel(measured, decel, 0.03);
  double t_stop = t0 + 1.5 * u0 / decel, worst_neg = 0, prev = p1;
  while (S->t < t_stop - 1e-12) {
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

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_bed_at_rest_walls_share),
      cmocka_unit_test(test_sliding_bed_coulomb_deceleration),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
