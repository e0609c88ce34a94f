/** # Lesson 2: the vibrated column, a stiff ODE system

A vibrated gas-fluidized bed is three-dimensional, but much of what vibration
and gas do to the *packing* within one cycle can be seen in a column resolved
in height only. In this lesson we build that column as a system of ordinary
differential equations (the method of lines), see why the frictional
pressure makes it stiff, let CVODE's BDF integrator with a band solver deal
with it, and compare the three frictional models of Lesson 1 side by side.

## The column

The column is $L = 160$ mm high, cut into $N$ cells of height $\Delta z$. Our
unknowns are the solids fraction $\varepsilon_i$ in each cell and the solids
velocity $w_j$ on each interior face. The solids mass moves by upwinded fluxes,
$$\frac{d\varepsilon_i}{dt} = -\frac{F_{i+1} - F_i}{\Delta z},\qquad
  F_j = w_j\,\varepsilon_{\rm upwind},$$
so that the total mass is a linear invariant (conserved to round-off) and a
cell that empties (a gas gap under a lifted bed, the freeboard) stays at
$\varepsilon \ge 0$. The gas is incompressible and quasi-steady: its inertia
is 2000 times smaller than that of the solids. The volume flux
$\varepsilon_g w_g + \varepsilon_s w = U(t)$ and the gas momentum balance
eliminate the gas, and the solids momentum on a face becomes
$$\rho_s\varepsilon_s\frac{dw}{dt} = \frac{\beta}{\varepsilon_g^2}(U - w)
  - \varepsilon_s(\rho_s - \rho_g)\,g(t) - \frac{\partial\sigma}{\partial z},$$
with the oscillating gravity $g(t) = 9.81 + (2\pi f)^2A\sin 2\pi f t$ of the
plate frame and the solids normal stress
$\sigma = p_{kin} + p_f - \nu_n\,\partial w/\partial z$. In 1D the deviatoric
strain rate is $\mathbf S:\mathbf S = \tfrac23(\partial w/\partial z)^2$
(column1d.h derives it). We interleave the unknowns,
$y = [\varepsilon_0, w_1, \varepsilon_1, w_2, \dots]$, so that every equation
touches only its neighbours up to two places away: the Jacobian is a band of
five diagonals.
*/
#include "closures/closures.h"
#include "closures/flow.h"
#include "column1d/column1d.h"
#include "core/output.h"
#include "core/run.h"
#include "core/scene.h"
#include "core/stage.h"
#include "stages/registry.h"
#include "core/status.h"
#include "lesson.h"
#include "notebook.h"

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gsl/gsl_matrix.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int quick; /* VFB_NOTEBOOK_TEST: keep it to a few seconds */

static void column(const vfb_scene *sc, vfb_column *c) {
  vfb_flow flow;
  if (vfb_flow_from_scene(sc, &flow) || vfb_column_from_scene(sc, &flow, c)) {
    fprintf(stderr, "%s\n", vfb_last_error());
    exit(1);
  }
}

/** ## A first step: the bed as a porous piston

Before the column, the simplest picture of a vibrated bed (Kroll 1954): the
bed is one rigid plug of height $H$ and packing $\varepsilon_s$, lying on the
plate or flying over a gas gap of height $h$. The gas enters the gap at $U$;
the gap grows at $dh/dt = v$, so the gas crosses the plug at the superficial
velocity $U - v$ relative to it and drags it with Ergun's coefficient
$\beta$ (Gidaspow's dense branch). In the plate frame,
$$\rho_s\varepsilon_s\frac{dv}{dt} = \frac{\beta}{\varepsilon_g^2}(U - v)
  - \varepsilon_s(\rho_s - \rho_g)\,g(t),\qquad \frac{dh}{dt} = v,\quad h \ge 0,$$
and the plug lands inelastically when $h$ returns to 0. This is the column's
momentum balance with one cell. At $U = U_{mf}$ the drag balances the weight
at rest, and the plug relaxes to its drift velocity in
$\tau = \rho_s U_{mf}/((\rho_s-\rho_g) g) \approx 4$ ms: the gas, not
inertia, sets how fast the gap opens. We integrate it with GSL's embedded
Runge–Kutta (rkf45) and compare the largest gap with the column's.
*/
typedef struct {
  vfb_drag_params drag;
  vfb_vibration vib;
  double eps_s, rho_s, rho_g, u;
} piston;

static int piston_rhs(double t, const double y[], double dydt[], void *user) {
  const piston *p = user;
  double eps_g = 1.0 - p->eps_s, slip = (p->u - y[1]) / eps_g;
  double beta = vfb_drag_ergun(&p->drag, eps_g, slip);
  double g = vfb_gravity(&p->vib, t);
  dydt[0] = y[1];
  dydt[1] = (beta * (p->u - y[1]) / (eps_g * eps_g) - p->eps_s * (p->rho_s - p->rho_g) * g) /
            (p->rho_s * p->eps_s);
  if (y[0] <= 0 && dydt[1] < 0 && y[1] <= 0) dydt[1] = 0.0; /* resting on the plate */
  return GSL_SUCCESS;
}

/* Largest gap [m] over [t0, t_end] of a plug with the column's parameters. */
static double piston_gap(const vfb_column *c, double eps_s, double t0, double t_end) {
  piston p = {c->drag, c->vib, eps_s, c->rho_s, c->rho_g, vfb_flow_u(&c->flow, 0.0)};
  gsl_odeiv2_system sys = {piston_rhs, NULL, 2, &p};
  gsl_odeiv2_driver *d =
      gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rkf45, 1e-6, 1e-9, 1e-9);
  double y[2] = {0.0, 0.0}, t = 0.0, gap = 0.0;
  for (int k = 1; k <= (int)(t_end / 1e-4 + 0.5); k++) {
    int st = gsl_odeiv2_driver_apply(d, &t, k * 1e-4, y);
    if (st != GSL_SUCCESS) {
      fprintf(stderr, "piston: gsl_odeiv2_driver_apply: %s\n", gsl_strerror(st));
      break;
    }
    if (y[0] < 0) { /* landed: inelastic contact */
      y[0] = 0.0;
      y[1] = 0.0;
      gsl_odeiv2_driver_reset(d);
    }
    if (t >= t0 && y[0] > gap) gap = y[0];
  }
  gsl_odeiv2_driver_free(d);
  return gap;
}

typedef struct {
  double t0, max_bottom;
} gap_probe;

static int gap_cb(void *user, double t, const double *y, const vfb_column_diag *d) {
  (void)y;
  gap_probe *g = user;
  if (t >= g->t0 && d->bottom > g->max_bottom) g->max_bottom = d->bottom;
  return 0;
}

static void piston_versus_column(void) {
  const char *sets[6] = {"column1d.cells=80", "vibration.amplitude=0.02", "vibration.frequency=5",
                         "flow.u_over_umf=1", "flow.u_mf_model=value",    "flow.u_mf_value=0.0425"};
  vfb_scene *sc = lesson_scene(VFB_ROOT "/models/column1d/static.scene", sets, 6);
  vfb_column c;
  column(sc, &c);
  gap_probe g = {0.4, 0.0};
  vfb_column_integration in = {0.6, 1e-3, gap_cb, &g, NULL, 0.0};
  vfb_column_stats st;
  if (vfb_column_integrate(&c, &in, NULL, &st)) {
    fprintf(stderr, "%s\n", vfb_last_error());
    exit(1);
  }
  printf("porous piston against the column: Gamma = %.2f, U = U_mf = %.4f m/s\n",
         vfb_vibration_gamma(&c.vib), vfb_flow_u(&c.flow, 0));
  for (double e = 0.60; e < 0.6351; e += 0.01)
    printf("  piston at eps_s = %.2f: largest gap %.2f mm\n", e, 1e3 * piston_gap(&c, e, 0.4, 0.6));
  printf("  column (80 cells, proposed): largest gap %.2f mm\n\n", 1e3 * g.max_bottom);
  vfb_scene_free(sc);
}

/** ## Why the system is stiff

We first let a bed settle under its own weight (the static scene, 40 cells)
for each model. Then we compute the Jacobian $J = \partial f/\partial y$ of
the right-hand side by forward differences (as CVODE does) and its
eigenvalues with GSL's nonsymmetric eigensolver.

A simple estimate tells us what to expect. Where a cell is packed, a small
compression $\delta\varepsilon$ raises the frictional pressure by
$p_f'\,\delta\varepsilon$; the column carries elastic waves of speed
$c = \sqrt{p_f'/\rho_s}$, and the fastest mode on the grid oscillates at
$|\lambda| \approx 2c/\Delta z$. At the plate $p_f = W$ (the bed's weight per
area); for Schaeffer and the proposed model, $p_f = A_{pc}x^{10}$, so
$p_f' = 10W/x$ with $x = (W/A_{pc})^{1/10} = 8.3\times10^{-3}$: $p_f' =
1.7\times 10^6$ Pa, $c = 26$ m/s and $|\lambda| \sim 10^4$ 1/s at 4 mm cells,
against a vibration period of 0.2 s. The normal viscosity adds real
eigenvalues up to $\nu_n/(\rho_s\varepsilon\Delta z^2)$.
*/
static void eigen_report(const char *model, double *cap_out) {
  const char *sets[3];
  char s1[64];
  snprintf(s1, sizeof s1, "friction.model=%s", model);
  sets[0] = s1;
  sets[1] = "column1d.cells=40";
  sets[2] = "column1d.figures=false";
  vfb_scene *sc = lesson_scene(VFB_ROOT "/models/column1d/static.scene", sets, 3);
  vfb_column c;
  column(sc, &c);
  int n = vfb_column_size(&c);
  double *y = malloc(sizeof(double) * (size_t)n);
  vfb_column_integration in = {1.0, 0.05, NULL, NULL, NULL, 0.0};
  vfb_column_stats st;
  if (vfb_column_integrate(&c, &in, y, &st)) {
    fprintf(stderr, "%s\n", vfb_last_error());
    exit(1);
  }
  /* forward-difference Jacobian, increments as CVODE's: sqrt(uround) |y| */
  gsl_matrix *jac = gsl_matrix_alloc((size_t)n, (size_t)n);
  double *f0 = malloc(sizeof(double) * (size_t)n), *f1 = malloc(sizeof(double) * (size_t)n);
  vfb_column_rhs(&c, 1.0, y, f0);
  for (int k = 0; k < n; k++) {
    double h = 1.5e-8 * fmax(fabs(y[k]), 1e-2), save = y[k];
    y[k] += h;
    vfb_column_rhs(&c, 1.0, y, f1);
    y[k] = save;
    for (int m = 0; m < n; m++) gsl_matrix_set(jac, (size_t)m, (size_t)k, (f1[m] - f0[m]) / h);
  }
  gsl_vector_complex *ev = gsl_vector_complex_alloc((size_t)n);
  gsl_eigen_nonsymm_workspace *ws = gsl_eigen_nonsymm_alloc((size_t)n);
  double rmax = 0, imax = 0, remin = 0;
  if (gsl_eigen_nonsymm(jac, ev, ws) == GSL_SUCCESS) {
    for (int k = 0; k < n; k++) {
      gsl_complex z = gsl_vector_complex_get(ev, (size_t)k);
      double re = GSL_REAL(z), im = GSL_IMAG(z);
      rmax = fmax(rmax, hypot(re, im));
      imax = fmax(imax, fabs(im));
      remin = fmin(remin, re);
    }
  }
  printf("  %-11s  %10.3g  %10.3g  %10.3g  %10.3g  %8ld  %10.3g\n", model, rmax, remin, imax,
         2.0 / rmax, st.steps, 1.0 / (double)st.steps);
  *cap_out = c.eps_s_cap;
  gsl_eigen_nonsymm_free(ws);
  gsl_vector_complex_free(ev);
  gsl_matrix_free(jac);
  free(f0);
  free(f1);
  free(y);
  vfb_scene_free(sc);
}

/** ## What BDF and the band solver do about it

An explicit method would be stable only for steps below about $2/|\lambda|$:
tens of microseconds, for every one of the $2\times10^4$ steps a second
needs, even when nothing moves. BDF is implicit: each step solves
$y_{n+1} - h\beta f(y_{n+1}) = \dots$ by Newton iterations with the matrix
$I - h\beta J$; the stiff modes are damped instead of resolved, and the step
follows the physics (the bed's settling, the cycle). Because $J$ is a band of
half-width 2, CVODE's band difference-quotient Jacobian costs 5 right-hand
sides whatever $N$, and the band LU costs $O(N)$. The table below prints, per
model, the spectral radius, the most negative real part, the largest
imaginary part, the explicit stability limit $2/|\lambda|_{max}$, and CVODE's
steps for the first second (settling included).
*/

/** ## The three models side by side

We now run the vibrated scenes of the paper's Fig. S5 ($f = 5$ Hz,
$A = 4.5$ mm, $U/U_{mf} = 1.37$ with $U_{mf}$ measured for each model, see
Lesson 3) through the same `vfb run` machinery and put the space-time maps of
$\varepsilon_s(z,t)$ side by side on one colour scale.
*/
static void summary_line(const char *dir) {
  char p[512], v[4][64];
  const char *keys[4] = {"u_mf_auto", "dp_over_weight", "surface_mean", "cvode_steps"};
  snprintf(p, sizeof p, "%s/summary.txt", dir);
  for (int k = 0; k < 4; k++)
    if (vfb_summary_read(p, keys[k], v[k], sizeof v[k])) snprintf(v[k], sizeof v[k], "-");
  printf("  %-22s U_mf %-10.6s  dp/W %-8.6s  surface %-8.6s m  steps %s\n", dir, v[0], v[1], v[2],
         v[3]);
}

int main(void) {
  quick = getenv("VFB_NOTEBOOK_TEST") != NULL;
  piston_versus_column();
  NOTEBOOK_OUTPUT();

  /** The porous piston and the column agree on lift-off: at $\Gamma = 2$ and
  $U = U_{mf}$ the plug flies up to 5.5 mm above the plate (at the column's
  packing, 0.62 to 0.63), the column's bed 5.1 mm; the column's bed is not
  rigid (its lower layers loosen as the gap opens), which the piston cannot
  say. With $U = 0$ the gap can only fill with gas drawn down through the
  bed, and both models lift the bed far less (piston 1.9 mm, column 1.8 mm):
  the gas, not gravity alone, decides.

  Now the Jacobian of each model's settled bed: */
  const char *models[3] = {"schaeffer", "srivastava", "proposed"};
  double caps[3];
  printf("Jacobian eigenvalues of a settled bed (40 cells, 4 mm):\n");
  printf("  %-11s  %10s  %10s  %10s  %10s  %8s  %10s\n", "model", "|lam|max", "min Re", "max |Im|",
         "2/|lam|", "steps", "mean dt");
  for (int m = 0; m < 3; m++) eigen_report(models[m], &caps[m]);
  printf("eps_s_cap (p_f at rest = 10 W): schaeffer %.5f, srivastava %.5f, proposed %.5f\n",
         caps[0], caps[1], caps[2]);
  NOTEBOOK_OUTPUT();

  /** The eigenvalues bear the estimate out. Schaeffer's and the proposed
  model's packed beds carry elastic waves: imaginary parts up to
  $9\times10^3$ and $4\times10^3$ 1/s, spectral radii $1.3$ to
  $1.5\times10^4$ 1/s, so that an explicit method would be limited to steps
  of about 0.14 ms. S&S has the largest spectral radius, about $10^5$ 1/s,
  and it is real: near rest its frictional pressure switches with the sign
  of $\partial w/\partial z$ over $|\partial w/\partial z| \sim \zeta_{min}$
  (Eq. S2), which acts like a normal viscosity of order $p_c/\zeta_{min}$ and
  damps. CVODE takes mean steps of 0.2 to 1 ms over the first second,
  settling included, and much longer ones once the bed rests.

  The vibrated columns, run as `vfb run` does (coarse and short under `make
  test`), and their space-time maps side by side: */
  char *dirs[3];
  static char buf[3][64];
  const char *sets_quick[3] = {"column1d.cells=40", "run.t_end=0.6", "column1d.figures=false"};
  for (int m = 0; m < 3; m++) {
    char path[512];
    snprintf(path, sizeof path, VFB_ROOT "/models/column1d/vibrated-%s.scene", models[m]);
    snprintf(buf[m], sizeof buf[m], "vibrated-%s", models[m]);
    dirs[m] = buf[m];
    if (lesson_run(path, sets_quick, quick ? 3 : 0, buf[m])) {
      fprintf(stderr, "%s: %s\n", path, vfb_last_error());
      return 1;
    }
  }
  printf("vibrated columns (%s):\n", quick ? "40 cells, 0.6 s" : "160 cells, 1.4 s");
  for (int m = 0; m < 3; m++) summary_line(dirs[m]);
  if (vfb_gnuplot_available() && vfb_column1d_compare(3, dirs, ".", "vibrated-column"))
    fprintf(stderr, "figure: %s\n", vfb_last_error());
  NOTEBOOK_OUTPUT();

  /** ![The vibrated column: eps_s(z, t) over two cycles for the three
  frictional models, and under each the plate pressure drop over the bed
  weight and the bed surface](02-vibrated-column/vibrated-column.png)

  With the Schaeffer and the proposed models the bed stays packed near
  $\varepsilon_{s,max}$ and gas layers open at the plate and rise through it,
  one or two per cycle: without any solids pressure below the friction
  onset, a 1D fluidized bed is unstable and the gas gathers into voids (the
  1D shadow of the bubbles). S&S has a solids pressure from
  $\varepsilon_{s,minf} = 0.5$ on; its bed expands to about 0.56 and carries
  density waves instead. The plate pressure drop follows $g(t)$: the bed is
  heavier in the plate frame during the upward acceleration.

  ## Speed against accuracy

  `vfb tradeoff models/column1d/vibrated-srivastava.scene --set
  run.t_end=0.4` runs $N = 25 \dots 400$ and rtol $= 10^{-3}\dots10^{-8}$
  and plots the error of $\varepsilon_s(z,t)$ over the last cycle against the
  wall time, taking the finest run as the reference (also in
  figures/column1d-tradeoff.png, `make figures`). We call the command's own
  function: */
  char *targs[] = {"tradeoff", VFB_ROOT "/models/column1d/vibrated-srivastava.scene",
                   "--grid",   quick ? "20,40,80" : "25,50,100,200,400",
                   "--rtol",   quick ? "1e-3,1e-5" : "1e-3,1e-4,1e-5,1e-6,1e-8",
                   "--set",    quick ? "run.t_end=0.3" : "run.t_end=0.4",
                   "--out",    ".",
                   NULL};
  if (vfb_column1d_commands[0].main(10, targs) != 0) return 1;
  NOTEBOOK_OUTPUT();

  /** ![L1 error of eps_s(z, t) over the last cycle against wall time, one
  line per N](02-vibrated-column/column1d-tradeoff.png)

  The error is set by $N$ (first-order upwinding) long before rtol matters:
  at $N = 200$ the runs with rtol $10^{-3}$ and $10^{-8}$ differ by less than
  the grid error, and cost 0.4 and 1.7 s. Choose the grid for accuracy, and
  the loosest rtol that keeps CVODE's error below it. */
  return 0;
}

/** ## Exercises

1. In the porous piston, set $U = 0$ and then $U = 2U_{mf}$: how does the
   largest gap change, and why does $\varepsilon_s = 0.63$ lift higher than
   0.62 at $U = U_{mf}$?
   *Hint:* compare $U$ with Ergun's $U_{mf}$ at 0.63 (4.1 cm/s) and at 0.62
   (4.5 cm/s), docs/closures.md section 8.
   *What you should observe:* the gap grows steeply with $U$. We measured
   (set `flow.u_over_umf` in `piston_versus_column`): at $U = 0$ the plug
   lifts 1.8 to 2.4 mm (the column 1.8 mm), the denser plug the least,
   since the gap can only fill with gas drawn down through the bed; at
   $U = U_{mf}$ 5.5 to 6.3 mm (the column 5.1 mm); at $U = 2U_{mf}$ 23 to
   28 mm, while the column's bed, which loosens instead of flying as one
   block, lifts 9.3 mm. With gas flowing, the same $U$ is a larger share of
   the denser plug's $U_{mf}$, so the gas carries more of its weight while
   the gap opens, and 0.63 lifts higher than 0.62.
2. Lower `friction.zeta_min` (1 → 0.1 → 0.01 1/s) in the vibrated proposed
   scene and watch `cvode_steps`, `cvode_nonlin_fails` and the wall time in
   summary.txt. Why does a small floor hurt Newton's method?
   *Hint:* in 1D, $X = 0$ for any dilation, so p_f switches off within
   $|dw/dz| \sim \zeta_{min}$.
   *What you should observe:* the steps and the nonlinear failures grow as
   the floor falls, while the results hardly move. We measured (`vfb run
   models/column1d/vibrated-proposed.scene --set friction.zeta_min=...`,
   160 cells, 1.4 s): 29,554, 55,045 and 197,948 steps, 3,584, 9,582 and
   44,870 nonlinear failures, 22, 32 and 112 s of wall time for
   ζ_min = 1, 0.1 and 0.01 1/s; the time-mean Δp/W (0.953) and the mean
   surface (106.1 mm) change only in the fourth digit.
3. Raise `column1d.nu_n_max` from 100 to $10^4$ Pa s. Which eigenvalues move,
   and does BDF care?
   *Hint:* a viscous eigenvalue scales as $\nu_n/(\rho_s\varepsilon_s\,\Delta z^2)$.
   *What you should observe:* a change in `cvode_steps` far smaller than
   the hundredfold in the eigenvalues of the cells where the cap acts. We
   measured on the vibrated proposed scene 29,178 steps and 3,523
   nonlinear failures against 29,554 and 3,584 at the default cap, and the
   same Δp/W and surface to six digits: an implicit method is not limited
   by these eigenvalues for stability, only the Newton iterations feel
   them.
4. Run the pulsed scenes (`pulsed-*.scene`): where does the bed lift off the
   plate, and what does the plate pressure do while a gas gap is open?
   *Hint:* look at the space–time map `column1d.png` and the columns Δp/W
   and plate solids stress of series.dat.
   *What you should observe:* a gap opens only briefly, once per period
   when $U$ peaks (about 2.6 $U_{mf}$), and stays below a millimetre. We
   measured (bottom gap above 0.1 mm, after the first 0.6 s): the proposed
   bed lifts at most 0.75 mm, S&S's 1.1 mm, Schaeffer's not at all. While
   the gap is open the plate's solids stress falls from 26–44 Pa to 3–4 Pa
   (0.3 % of the bed's 1429 Pa) and Δp/W rises to 1.1–1.2: the gas alone
   carries the bed, and more than its weight, as it accelerates it
   upwards.
5. Switch off the vibration and set $U = 1.1\,U_{mf}$: does the bed stay
   homogeneous? Compare S&S with the proposed model.
   *Hint:* which model has a solids pressure below ε_s,max − δ to damp a
   disturbance (Lesson 1)?
   *What you should observe:* the proposed bed develops gas layers from
   round-off that rise through it (voidage waves); S&S damps them and stays
   nearly homogeneous. We measured (`--set vibration.amplitude=0 --set
   flow.u_over_umf=1.1 --set run.t_end=3`, final.dat below the top 5 mm
   of the bed): ε_s from 0.445 in the proposed bed's gas layers to 0.625,
   against 0.538 to 0.550 in S&S's.

## See also

[column1d.h](../src/column1d/column1d.h) (the equations),
[Lesson 3](03-minimum-fluidization.c) (U_mf), src/column1d/README.md.
*/
