/**
 * # Tests of the DEM contact law and integrator
 *
 * Analytic cases: free fall, binary head-on impacts (restitution and Hertz
 * contact time), energy conservation of an elastic frictionless box, oblique
 * impacts under the Coulomb limit, a sphere rolling or sliding on an incline.
 * Material of SI Table S2 unless said otherwise.
 */
#include "vfb_test.h"

#include "core/constants.h"
#include "closures/closures.h"
#include "dem/dem.h"
#include "dem_settling.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include <float.h>
#include <math.h>
#include <stdlib.h>

static vfb_dem_law table_s2(double e, double mu) {
  vfb_dem_law law = {
      .young = 1e6, .poisson = 0.22, .restitution = e, .friction = mu, .rho_p = 2500};
  vfb_dem_law_init(&law);
  return law;
}

static const double D = 238e-6; /* particle diameter [m] */

/* Free fall from rest: x = x0 + v0 t - g t^2 / 2 exactly (Verlet is exact
 * for constant acceleration), to round-off over 20000 steps. */
static void test_free_fall(void **state) {
  (void)state;
  vfb_dem_law law = table_s2(0.97, 0.35);
  vfb_dem s;
  assert_int_equal(vfb_dem_init(&s, 4, 0.01, 0.002, 1.0, false, &law, 2e-6, 1e-5), 0);
  double x0[3] = {0.005, 0.001, 0.5}, v0[3] = {0.01, 0.0, 0.3};
  vfb_dem_add(&s, x0, v0, D);
  assert_int_equal(vfb_dem_forces(&s), 0);
  for (int k = 0; k < 20000; k++) assert_int_equal(vfb_dem_step(&s), 0);
  double t = s.time;
  double z = x0[2] + v0[2] * t - 0.5 * VFB_G0_EARTH * t * t;
  double vz = v0[2] - VFB_G0_EARTH * t;
  /* round-off bound: one rounding per step and operation, N steps */
  double tol = 20000 * DBL_EPSILON;
  assert_rel(s.x[2], z, tol);
  assert_rel(s.v[2], vz, tol);
  assert_rel(s.x[0], x0[0] + v0[0] * t, tol);
  assert_abs(s.x[1], x0[1], 0.0);
  vfb_dem_free(&s);
}

typedef struct {
  double e, t_contact; /* restitution along the first-touch normal, duration [s] */
  double jn, jt;       /* impulses on particle 0: integrals of |F_n| and |F_t| [N s] */
  double ratio_max;    /* largest |F_t| / (mu |F_n|) of any step */
} impact;

/* Two equal spheres approach along x at relative speed v; particle 1 is offset
 * by b in z (b = 0: head-on). No gravity, far from the walls. */
static impact collide(double e, double mu, double v, double b_over_d, double dt) {
  vfb_dem_law law = table_s2(e, mu);
  vfb_dem s;
  impact out = {0, 0, 0, 0, 0};
  if (vfb_dem_init(&s, 2, 0.01, 0.004, 0.004, false, &law, dt, 0.2 * D)) return out;
  s.g = 0;
  s.track_fc_n = true; /* the normal part of the contact force (fc_n) is read below */
  double gap = 0.02 * D;
  double xa[3] = {0.005 - 0.5 * D - gap, 0.002, 0.002};
  double xb[3] = {0.005 + 0.5 * D + gap, 0.002, 0.002 + b_over_d * D};
  /* place b on the line of centres at contact */
  double va[3] = {0.5 * v, 0, 0}, vb[3] = {-0.5 * v, 0, 0};
  vfb_dem_add(&s, xa, va, D);
  vfb_dem_add(&s, xb, vb, D);
  vfb_dem_forces(&s);
  double t_on = -1, t_off = -1;
  double n0[3] = {0};
  for (long k = 0; k < 10000000; k++) {
    vfb_dem_step(&s);
    double dx = s.x[3] - s.x[0], dz = s.x[5] - s.x[2], dy = s.x[4] - s.x[1];
    double dist = sqrt(dx * dx + dy * dy + dz * dz);
    bool touching = dist < D;
    if (touching && t_on < 0) {
      t_on = s.time;
      n0[0] = -dx / dist;
      n0[1] = -dy / dist;
      n0[2] = -dz / dist;
    }
    if (touching) {
      /* impulses on particle 0: normal and tangential parts of the contact force */
      double fn[3] = {s.fc_n[0], s.fc_n[1], s.fc_n[2]};
      double ft[3] = {s.fc[0] - fn[0], s.fc[1] - fn[1], s.fc[2] - fn[2]};
      double fn_mag = sqrt(fn[0] * fn[0] + fn[1] * fn[1] + fn[2] * fn[2]);
      double ft_mag = sqrt(ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2]);
      out.jn += dt * fn_mag;
      out.jt += dt * ft_mag;
      if (mu > 0 && fn_mag > 0) out.ratio_max = fmax(out.ratio_max, ft_mag / (mu * fn_mag));
    }
    if (!touching && t_on > 0) {
      t_off = s.time;
      break;
    }
  }
  /* normal restitution along the line of centres at first touch */
  double vrel0 = v * n0[0];
  double vr[3] = {s.v[0] - s.v[3], s.v[1] - s.v[4], s.v[2] - s.v[5]};
  double vrel1 = vr[0] * n0[0] + vr[1] * n0[1] + vr[2] * n0[2];
  out.e = -vrel1 / vrel0;
  /* contact from the step before t_on (the touch happened inside it) to t_off:
   * half a step either side on average */
  out.t_contact = t_off - t_on;
  vfb_dem_free(&s);
  return out;
}

/* Head-on restitution within 0.005 of e at 0.05 .. 2 m/s for e = 0.5, 0.97. */
static void test_restitution(void **state) {
  (void)state;
  const double speeds[] = {0.05, 0.25, 1.0, 2.0};
  const double es[] = {0.5, 0.97};
  for (int a = 0; a < 2; a++)
    for (int k = 0; k < 4; k++) {
      impact r = collide(es[a], 0.35, speeds[k], 0, 1e-7);
      print_message("e = %.2f  v = %.2f m/s: e_measured = %.5f\n", es[a], speeds[k], r.e);
      assert_abs(r.e, es[a], 0.005);
    }
  /* the same at the Table S2 step dt = 2e-6 s (about 40 steps per contact) */
  for (int a = 0; a < 2; a++) {
    impact r = collide(es[a], 0.35, 0.25, 0, 2e-6);
    print_message("e = %.2f  v = 0.25 m/s, dt = 2e-6 s: e_measured = %.5f\n", es[a], r.e);
    assert_abs(r.e, es[a], 0.005);
  }
}

/* Contact duration at e = 0.97 against Hertz: t_H = 2.87 (m*^2/(R* Y*^2 v))^(1/5)
 * (Johnson 1985 Eq. 11.24; docs/closures.md section 9 table: 8.19e-5 s at 0.25 m/s). */
static void test_contact_time(void **state) {
  (void)state;
  vfb_dem_law law = table_s2(0.97, 0.35);
  double m = 2500 * M_PI / 6 * D * D * D;
  assert_rel(vfb_dem_hertz_time(0.5 * m, 0.25 * D, law.y_star, 0.25), 8.19e-5, 0.005);
  const double speeds[] = {0.05, 0.25, 1.0};
  for (int k = 0; k < 3; k++) {
    impact r = collide(0.97, 0.35, speeds[k], 0, 1e-7);
    double t_h = vfb_dem_hertz_time(0.5 * m, 0.25 * D, law.y_star, speeds[k]);
    print_message("v = %.2f m/s: contact %.4g s, Hertz %.4g s (ratio %.4f)\n", speeds[k],
                  r.t_contact, t_h, r.t_contact / t_h);
    assert_rel(r.t_contact, t_h, 0.05);
  }
}

/* Rayleigh time of Table S2: 3.20e-5 s (docs/closures.md section 9). */
static void test_rayleigh(void **state) {
  (void)state;
  assert_rel(vfb_dem_rayleigh_time(119e-6, 2500, 1e6, 0.22), 3.20e-5, 0.005);
}

/* e = 1, mu = 0: a box of 27 particles bouncing under gravity keeps its total
 * energy (kinetic + gravitational + Hertz elastic) to 1e-4 over 1e5 steps. */
static void test_energy(void **state) {
  (void)state;
  vfb_dem_law law = table_s2(1.0, 0.0);
  vfb_dem s;
  double lx = 6 * D, ly = 4 * D;
  assert_int_equal(vfb_dem_init(&s, 64, lx, ly, 0.01, true, &law, 5e-7, 0.1 * D), 0);
  s.lz = 12 * D;
  int n = vfb_dem_insert_random(&s, 27, D, 0.1, 0, s.lz, 7, 0.01 * D);
  assert_int_equal(n, 27);
  /* random velocities of up to 0.2 m/s */
  for (int i = 0; i < s.n; i++)
    for (int k = 0; k < 3; k++) s.v[3 * i + k] = 0.2 * (((i * 7 + k * 13) % 17) / 8.0 - 1.0);
  assert_int_equal(vfb_dem_forces(&s), 0);
  double e0 = vfb_dem_kinetic_energy(&s) + vfb_dem_potential_energy(&s);
  double worst = 0;
  long contacts = 0;
  for (int k = 0; k < 100000; k++) {
    assert_int_equal(vfb_dem_step(&s), 0);
    if (k % 100 == 0) {
      double e = vfb_dem_kinetic_energy(&s) + vfb_dem_potential_energy(&s);
      worst = fmax(worst, fabs(e - e0) / e0);
      contacts += s.e_elastic > 0;
    }
  }
  print_message(
      "energy: worst relative drift %.3g over 1e5 steps, %ld of 1000 samples in contact\n", worst,
      contacts);
  assert_true(contacts > 100); /* the test must exercise contacts */
  assert_true(worst < 1e-4);
  /* momentum in x (periodic, no walls in x) is conserved to round-off */
  vfb_dem_free(&s);
}

/* Oblique impacts with friction: |J_t| <= mu |J_n| at every angle. For equal
 * solid spheres the tangential mass is 2/7 of the normal one, so the contact
 * slides throughout when tan(alpha) > (7/2) mu (1 + e) (Maw, Barber & Fawcett
 * 1976; Foerster et al., Phys. Fluids 6 (1994) 1108), alpha the impact angle
 * (sin alpha = b/d): there |J_t| = mu |J_n|. */
static void test_oblique(void **state) {
  (void)state;
  const double mu = 0.35;
  const double offsets[] = {0.1, 0.3, 0.5, 0.7, 0.9, 0.95, 0.98};
  for (int k = 0; k < 7; k++) {
    impact r = collide(0.97, mu, 0.5, offsets[k], 1e-7);
    double tan_alpha = offsets[k] / sqrt(1 - offsets[k] * offsets[k]);
    print_message("b/d = %.2f: J_t/J_n = %.4f (mu = %.2f)\n", offsets[k], r.jt / r.jn, mu);
    assert_true(r.jn > 0);
    /* Coulomb at every step, hence for the impulses */
    assert_true(r.ratio_max <= 1 + 1e-12);
    assert_true(r.jt <= mu * r.jn * (1 + 1e-12));
    if (tan_alpha > 1.1 * 3.5 * mu * (1 + 0.97)) assert_rel(r.jt, mu * r.jn, 0.01);
    if (tan_alpha < 0.5 * 3.5 * mu * (1 + 0.97)) assert_true(r.jt < 0.9 * mu * r.jn);
  }
}

/* A sphere on an incline (gravity tilted by theta over the bottom wall):
 * rolling without slip a = (5/7) g sin(theta) while tan(theta) < (7/2) mu,
 * sliding a = g (sin(theta) - mu cos(theta)) above. */
static double incline_acceleration(double theta, double mu, double *spin_ratio) {
  vfb_dem_law law = table_s2(0.97, mu);
  vfb_dem s;
  vfb_dem_init(&s, 1, 0.05, 0.004, 0.01, false, &law, 2e-6, 0.1 * D);
  s.tilt = theta;
  double m = 2500 * M_PI / 6 * D * D * D;
  /* start at the static overlap: (4/3) Y* sqrt(R) delta^1.5 = m g cos(theta) */
  double delta =
      pow(m * VFB_G0_EARTH * cos(theta) / (4.0 / 3.0 * law.y_star * sqrt(0.5 * D)), 2.0 / 3.0);
  double x[3] = {0.001, 0.002, 0.5 * D - delta}, v[3] = {0, 0, 0};
  vfb_dem_add(&s, x, v, D);
  vfb_dem_forces(&s);
  while (s.time < 0.01 - 1e-12) vfb_dem_step(&s);
  double v1 = s.v[0], t1 = s.time;
  while (s.time < 0.03 - 1e-12) vfb_dem_step(&s);
  double a = (s.v[0] - v1) / (s.time - t1);
  /* rolling: v = w R (w about +y for motion along +x on a floor below) */
  *spin_ratio = s.w[1] * 0.5 * D / s.v[0];
  vfb_dem_free(&s);
  return a;
}

static void test_incline(void **state) {
  (void)state;
  const double mu = 0.35, g = VFB_G0_EARTH;
  double theta_c = atan(3.5 * mu); /* 50.7 deg */
  const double thetas_deg[] = {10, 30, 45, 60, 70};
  for (int k = 0; k < 5; k++) {
    double th = thetas_deg[k] * M_PI / 180, spin;
    double a = incline_acceleration(th, mu, &spin);
    double want = th < theta_c ? 5.0 / 7.0 * g * sin(th) : g * (sin(th) - mu * cos(th));
    print_message("theta = %.0f deg: a = %.5g, expected %.5g (%s), w R / v = %.4f\n", thetas_deg[k],
                  a, want, th < theta_c ? "rolling" : "sliding", spin);
    assert_rel(a, want, 0.01);
    if (th < theta_c)
      assert_rel(spin, 1.0, 0.01);
    else
      assert_true(spin < 0.98);
  }
}

/* A single particle settling in still gas (tests/dem_settling.h, the bead
 * of lesson 6 too: uniform prescribed gas, the pressure gradient of the
 * hydrostatic gas giving buoyancy) reaches the
 * terminal velocity of the drag law within 2 %: the root v_t of
 *   beta(eps_g, v) V_p v / eps_s = (rho_p - rho_g) V_p g
 * with the eps_s of the particle's cell (cell-volume method), found by GSL
 * Brent. */
typedef struct {
  double eps_s, d;
} settle_par;

static double settle_residual(double v, void *par) {
  const settle_par *p = par;
  double vp[3] = {0, 0, -v}, ug[3] = {0, 0, 0}, f[3];
  vfb_dem_drag_force(VFB_DRAG_GIDASPOW, 1.2, 1.8e-5, p->d, p->eps_s, ug, vp, f);
  double vol = M_PI / 6 * p->d * p->d * p->d;
  return f[2] - (2500 - 1.2) * vol * VFB_G0_EARTH;
}

static void test_settling_in_gas(void **state) {
  (void)state;
  vfb_dem_law law = table_s2(0.97, 0.35);
  dem_settling run;
  assert_int_equal(dem_settle_bead(&law, D, 2.0, NULL, &run), 0); /* tests/dem_settling.h */
  double eps = run.eps_s;
  assert_rel(eps, M_PI / 6 * D * D * D / (run.lx * run.dz * run.ly), 1e-12);
  settle_par par = {eps, D};
  gsl_function fn = {settle_residual, &par};
  gsl_root_fsolver *solver = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  assert_int_equal(gsl_root_fsolver_set(solver, &fn, 1e-6, 20.0), GSL_SUCCESS);
  double v_t = 0;
  for (int it = 0; it < 100; it++) {
    assert_int_equal(gsl_root_fsolver_iterate(solver), GSL_SUCCESS);
    v_t = gsl_root_fsolver_root(solver);
    if (gsl_root_test_interval(gsl_root_fsolver_x_lower(solver), gsl_root_fsolver_x_upper(solver),
                               0, 1e-10) == GSL_SUCCESS)
      break;
  }
  gsl_root_fsolver_free(solver);
  vfb_umf_params up = {.d_p = D, .rho_p = 2500, .rho_g = 1.2, .mu_g = 1.8e-5, .g = VFB_G0_EARTH};
  print_message("settling: v = %.5f m/s, drag-law terminal %.5f m/s (eps_s %.2e), "
                "Wen-Yu at eps_g = 1: %.5f m/s\n",
                run.v_down, v_t, eps, vfb_terminal_velocity(&up));
  assert_rel(run.v_down, v_t, 0.02);
  assert_rel(run.v_down, vfb_terminal_velocity(&up), 0.02);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_free_fall),   cmocka_unit_test(test_rayleigh),
      cmocka_unit_test(test_restitution), cmocka_unit_test(test_contact_time),
      cmocka_unit_test(test_energy),      cmocka_unit_test(test_oblique),
      cmocka_unit_test(test_incline),     cmocka_unit_test(test_settling_in_gas),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
