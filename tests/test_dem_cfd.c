/**
 * # Tests of the CFD-DEM coupling (dem/cfd.h: the particles and gas2d)
 *
 * A small quasi-2D slab of Table S2 beads (2 x 2 mm, ~1000 beads of 238 um,
 * 0.5 mm gas cells) settled once without gas, then:
 *   - a packed bed at rest under U = 0.5 U_mf: the plate pressure drop equals
 *     Ergun's at the bed's packing (independent formula below);
 *   - U = 2.5 U_mf: the time-mean plate pressure drop equals the bed weight
 *     per area (plus the gas column's weight);
 *   - every gas step: the drag on the particles equals minus the drag source
 *     gas2d solved with, to round-off.
 */
#include "vfb_test.h"

#include "closures/closures.h"
#include "core/constants.h"
#include "dem/cfd.h"
#include "dem/dem.h"

#include <float.h>
#include <omp.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const double D = 238e-6, RHO_P = 2500, RHO_G = 1.2, MU_G = 1.8e-5;
static const double LX = 1e-3, LY = 2e-3, LZ = 12e-3, H = 0.5e-3, DT = 4e-6, DT_CFD = 1e-4;
static const int NP = 1000;
#ifndef FLUID_U_OVER_UMF
#define FLUID_U_OVER_UMF 3.0
#endif
#ifndef FLUID_N
#define FLUID_N 2000
#endif
#ifndef FLUID_LX
#define FLUID_LX 4e-3
#endif
#ifndef FLUID_T
#define FLUID_T 0.12
#endif
#ifndef FLUID_WINDOW
#define FLUID_WINDOW 0.08
#endif

static double *settled; /* x y z of the settled bed (3 NP) */

static vfb_dem_law table_s2(void) {
  vfb_dem_law law = {
      .young = 1e6, .poisson = 0.22, .restitution = 0.97, .friction = 0.35, .rho_p = RHO_P};
  vfb_dem_law_init(&law);
  return law;
}

static int settle_once(void **state) {
  (void)state;
  vfb_dem_law law = table_s2();
  vfb_dem s;
  if (vfb_dem_init(&s, NP, LX, LY, LZ, false, &law, DT, 0.1 * D)) return -1;
  /* a random packing: pour from random places (a lattice would alias with the cells) */
  if (vfb_dem_insert_random(&s, NP, D, 0.0, 0.0, LZ, 7, 0.01 * D) != NP) return -1;
  s.g = VFB_G0_EARTH;
  if (vfb_dem_forces(&s)) return -1;
  for (int k = 0; k < 15000; k++) /* 60 ms: the beads fall and come to rest */
    if (vfb_dem_step(&s)) return -1;
  printf("# settled: kinetic energy %.3g J\n", vfb_dem_kinetic_energy(&s));
  settled = malloc(sizeof(double) * 3 * NP);
  memcpy(settled, s.x, sizeof(double) * 3 * NP);
  vfb_dem_free(&s);
  return 0;
}

static int free_settled(void **state) {
  (void)state;
  free(settled);
  return 0;
}

static void bed_from_settled(vfb_dem *s) {
  vfb_dem_law law = table_s2();
  assert_int_equal(vfb_dem_init(s, NP, LX, LY, LZ, false, &law, DT, 0.1 * D), 0);
  double v0[3] = {0, 0, 0};
  for (int i = 0; i < NP; i++) vfb_dem_add(s, settled + 3 * i, v0, D);
  s->g = VFB_G0_EARTH;
}

/* Run t seconds of CFD-DEM at U; check the exchange every gas step; return the
 * time-mean plate pressure over the last `window` seconds. */
static double run_coupled(vfb_dem *s, vfb_dem_cfd *c, double U, double t, double window,
                          double *exchange_worst) {
  int cfd_every = (int)lround(DT_CFD / s->dt), steps = (int)lround(t / s->dt);
  int from = steps - (int)lround(window / s->dt);
  double sum = 0;
  int count = 0;
  for (int k = 0; k < steps; k++) {
    if (k % cfd_every == 0) {
      assert_int_equal(vfb_dem_cfd_step(c, s, U, VFB_G0_EARTH, DT_CFD), 0);
      if (k == 0) assert_int_equal(vfb_dem_forces(s), 0);
      /* x and z: drag and pressure force on the particles against minus the
       * gas source (relative to the vertical exchange, ~ the bed weight) */
      for (int d = 0; d < 3; d += 2) {
        double scale = fabs(c->drag_on_gas[2]) + fabs(c->pressure_on_gas[2]);
        double e1 = fabs(c->drag_on_particles[d] - c->drag_on_gas[d]) / scale;
        double e2 = fabs(c->pressure_on_particles[d] - c->pressure_on_gas[d]) / scale;
        if (e1 > *exchange_worst) *exchange_worst = e1;
        if (e2 > *exchange_worst) *exchange_worst = e2;
      }
      if (getenv("VFB_TEST_VERBOSE") && k % (50 * cfd_every) == 0) {
        double pz = 0;
        for (int i = 0; i < s->n; i++) pz += s->m[i] * s->v[3 * i + 2];
        printf("#   t %.4f dp %.4g Pa, floor %.4g N, walls %.4g N, p_z %.4g\n", s->time,
               c->dp_plate, s->wall_force[0][2], s->wall_force[1][2] + s->wall_force[2][2], pz);
      }
      if (k >= from) {
        sum += c->dp_plate;
        count++;
      }
    }
    assert_int_equal(vfb_dem_step(s), 0);
  }
  return sum / count;
}

/* Ergun (1952) pressure gradient of a packed bed at superficial U [Pa/m],
 * written out here independently of the closures:
 * 150 mu U eps_s^2 / (eps_g^3 d^2) + 1.75 rho U^2 eps_s / (eps_g^3 d). */
static double ergun_dpdz(double eps_s, double U) {
  double eg = 1 - eps_s;
  return 150 * MU_G * U * eps_s * eps_s / (eg * eg * eg * D * D) +
         1.75 * RHO_G * U * U * eps_s / (eg * eg * eg * D);
}

/* Packing of the settled bed: the bulk eps_s of the cells well inside the bed,
 * and the height of the bed holding all particles at that packing. */
static void packing(const vfb_dem_cfd *c, double *eps_bulk, double *height) {
  int nx = c->g.nx;
  double sum = 0;
  int n = 0;
  for (int j = 1; j < 10; j++) /* rows 0.5 .. 5 mm: the bed is ~6 mm */
    for (int i = 0; i < nx; i++, n++) sum += c->eps_s[j * nx + i];
  *eps_bulk = sum / n;
  *height = NP * M_PI / 6 * D * D * D / (*eps_bulk * LX * LY);
}

static void test_packed_bed_ergun(void **state) {
  (void)state;
  vfb_dem s;
  bed_from_settled(&s);
  vfb_dem_cfd c;
  assert_int_equal(vfb_dem_cfd_init(&c, &s, H, RHO_G, MU_G, VFB_DRAG_GIDASPOW), 0);
  vfb_umf_params up = {.d_p = D, .rho_p = RHO_P, .rho_g = RHO_G, .mu_g = MU_G, .g = VFB_G0_EARTH};
  vfb_dem_cfd_step(&c, &s, 0, VFB_G0_EARTH, DT_CFD);
  double eps_b, hb;
  packing(&c, &eps_b, &hb);
  double u_mf = vfb_umf_ergun(&up, eps_b), U = 0.5 * u_mf;
  double worst = 0;
  double dp = run_coupled(&s, &c, U, 0.01, 0.005, &worst);
  double prof = 0;
  for (int j = 0; j < c.g.nz; j++) {
    double e = 0;
    for (int i = 0; i < c.g.nx; i++) e += c.eps_s[j * c.g.nx + i] / c.g.nx;
    if (e < 0.9) prof += ergun_dpdz(e, U) * H;
  }
  printf("# Ergun summed over the rows' mean eps_s: %.5g Pa\n", prof);
  double dp_ergun = ergun_dpdz(eps_b, U) * hb + RHO_G * VFB_G0_EARTH * (c.g.nz - 0.5) * H;
  double w_area = NP * RHO_P * M_PI / 6 * D * D * D * VFB_G0_EARTH / (LX * LY);
  printf("# packed bed: eps_s %.4f, height %.4g m, U = %.4g m/s (U_mf %.4g): dp %.5g Pa, "
         "Ergun %.5g Pa (ratio %.4f), weight/area %.4g Pa; exchange %.2g\n",
         eps_b, hb, U, u_mf, dp, dp_ergun, dp / dp_ergun, w_area, worst);
  assert_rel(dp, dp_ergun, 0.03);
  assert_true(worst < 1e-12);
  vfb_dem_cfd_free(&c);
  vfb_dem_free(&s);
}

/* A wide bed (4 x 2 mm, ~3 mm deep, 2000 beads) started from a jittered
 * lattice with the gas on at 3 U_mf: it floats, and the time mean of the
 * plate pressure over 80 ms is the weight per area (+ the gas column).
 * Measured while writing this test: a 1 mm wide, 6 mm deep bed slugs
 * (dp +-30 %, period ~70 ms) and its walls carry +3 % (1.020); a 1.5 mm deep
 * bed at 2 U_mf keeps a layer on the floor (0.951); 2000 beads at 2 U_mf 0.961,
 * at 3 U_mf 0.987 (floor ~1 %). */
static void test_fluidized_weight(void **state) {
  (void)state;
  const double lx = FLUID_LX;
  vfb_dem_law law = table_s2();
  vfb_dem s;
  /* dt = 5e-6 s = 0.16 t_R (the scene limit is 0.2): half the cost of 2.5e-6 */
  assert_int_equal(vfb_dem_init(&s, FLUID_N, lx, LY, LZ, false, &law, 5e-6, 0.1 * D), 0);
  assert_int_equal(vfb_dem_insert_lattice(&s, FLUID_N, D, 0.0, 11, 0.02), FLUID_N);
  s.g = VFB_G0_EARTH;
  vfb_dem_cfd c;
  assert_int_equal(vfb_dem_cfd_init(&c, &s, H, RHO_G, MU_G, VFB_DRAG_GIDASPOW), 0);
  vfb_umf_params up = {.d_p = D, .rho_p = RHO_P, .rho_g = RHO_G, .mu_g = MU_G, .g = VFB_G0_EARTH};
  double U = FLUID_U_OVER_UMF * vfb_umf_ergun(&up, 0.6);
  double worst = 0;
  double dp = run_coupled(&s, &c, U, FLUID_T, FLUID_WINDOW, &worst);
  double w_area = FLUID_N * RHO_P * M_PI / 6 * D * D * D * VFB_G0_EARTH / (lx * LY);
  double gas_column = RHO_G * VFB_G0_EARTH * (c.g.nz - 0.5) * H;
  printf("# fluidized U = %.4g m/s: mean dp %.5g Pa, weight/area + gas %.5g Pa (ratio %.4f); "
         "exchange %.2g\n",
         U, dp, w_area + gas_column, dp / (w_area + gas_column), worst);
  assert_rel(dp, w_area + gas_column, 0.02);
  assert_true(worst < 1e-12);
  vfb_dem_cfd_free(&c);
  vfb_dem_free(&s);
}

int main(void) {
  omp_set_num_threads(
      1); /* 1000 beads: threads do not pay (and a loaded CI machine makes them cost) */
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_packed_bed_ergun),
      cmocka_unit_test(test_fluidized_weight),
  };
  return cmocka_run_group_tests(tests, settle_once, free_settled);
}
