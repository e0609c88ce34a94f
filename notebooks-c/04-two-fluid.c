/** # Lesson 4: a two-fluid model of the vibrated bed

The paper's continuum simulations treat the gas and the 238 µm glass beads as
two interpenetrating incompressible fluids. In this lesson we look at the
equations, at the algorithm of `vfb`'s solver (src/tfm2d/) step by step, at
why each implicit piece is needed — by switching it off and watching the run
fail — and at Figs. S5–S6 at classroom resolution (4 mm cells).

## The equations
With volume fractions $\varepsilon_s + \varepsilon_g = 1$ and velocities
$\mathbf u_s$, $\mathbf u_g$:
$$\partial_t\varepsilon_s + \nabla\cdot(\varepsilon_s\mathbf u_s) = 0,\qquad
  \nabla\cdot(\varepsilon_s\mathbf u_s + \varepsilon_g\mathbf u_g) = 0,$$
$$\rho_s\varepsilon_s\frac{D\mathbf u_s}{Dt} = -\varepsilon_s\nabla p - \nabla p_s
  + \nabla\cdot\boldsymbol\tau_s + \beta(\mathbf u_g - \mathbf u_s) - \varepsilon_s\rho_s g(t)\hat z,$$
$$\rho_g\varepsilon_g\frac{D\mathbf u_g}{Dt} = -\varepsilon_g\nabla p
  + \nabla\cdot\boldsymbol\tau_g - \beta(\mathbf u_g - \mathbf u_s) - \varepsilon_g\rho_g g(t)\hat z,$$
with Gidaspow's drag $\beta$, the solids pressure $p_s = p_{kin} + p_f$ and
viscosity $\mu_s = \mu_{kin} + \mu_f$ (Lun et al. plus the frictional model of
Lesson 1), and the vibration as the oscillating gravity
$g(t) = 9.81 + (2\pi f)^2A\sin 2\pi f t$ of the plate frame.

## The algorithm, one time step
1. closures from $\varepsilon_s^n$ and the strain of $\mathbf u_s^n$;
2. a solids momentum predictor, **implicit in the viscous stress**
   (multigrid);
3. per face, the 2×2 momentum system of both phases with the **drag
   implicit** (partial elimination): $\mathbf u_k = \hat{\mathbf u}_k - G_k\nabla p - H_k\nabla\phi$;
4. the solids continuity with the **solids pressure implicit** through
   $\phi = p_s^{n+1} - p_s^n \approx (\mathrm dp_s/\mathrm d\varepsilon_s)\,\delta\varepsilon_s$
   (Newton), where the gas pressure is eliminated face by face, which gives
   the drag-limited mobility $\approx\varepsilon_s\varepsilon_g^2/\beta$;
5. the **pressure equation** $\nabla\cdot(\varepsilon_s\mathbf u_s + \varepsilon_g\mathbf u_g) = 0$ (multigrid);
6. the conservative, TVD-bounded update of $\varepsilon_s$.

Why implicit? Three time scales are far below the step $\Delta t = 10^{-4}$ s
(1 mm cells):
- the **gas** drag relaxation time $\rho_g\varepsilon_g/\beta$, about
  $10^{-5}$ s in the bed (the solids' own, $\rho_s\varepsilon_s/\beta$, is
  some 0.01 s; it is the light gas that is stiff), computed below;
- the frictional stiffness: Schaeffer's $10^{24}(\varepsilon_s-0.63)^{10}$
  changes by a bed weight when $\varepsilon_s$ changes by $10^{-4}$;
- the viscous time $\Delta x^2\rho_s\varepsilon_s/\mu_s$ with frictional
  viscosities of 100 Pa s: some $10^{-5}$ s at 1 mm.
*/
#include "lesson.h"
#include "notebook.h"

#include "core/output.h"
#include "core/scene.h"
#include "core/status.h"
#include "tfm2d/tfm2d.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static vfb_tfm2d *load(const char *scene, const char *sets);
/* a bed of models/tfm2d/settled.scene with the overrides `sets` */
static vfb_tfm2d *make(const char *sets) { return load("settled", sets); }

/** ## Experiment 1: a bed settling onto the plate, with and without implicit p_s
A narrow bed (32 mm, 4 mm cells) starts at $\varepsilon_s = 0.55$ with no gas
flow and settles until the proposed model's packing pressure carries it.
*/
static void settle(const char *label, const char *sets, double t_end) {
  vfb_tfm2d *S = make(sets);
  int st = vfb_tfm2d_advance(S, t_end);
  if (st)
    printf("%-28s STOPPED at t = %.4f s:\n    %s\n", label, vfb_tfm2d_time(S), vfb_last_error());
  else
    printf(
        "%-28s t = %.2f s: max |u_s| = %.2e m/s, plate stress / weight = %.4f, max eps_s = %.4f\n",
        label, vfb_tfm2d_time(S), vfb_tfm2d_max_us(S),
        vfb_tfm2d_plate_stress(S) / vfb_tfm2d_weight(S), vfb_tfm2d_max_eps(S, NULL, NULL));
  vfb_tfm2d_free(S);
}

/** ## Experiment 2: why the drag must be implicit
One face of the bed at $\varepsilon_s = 0.55$, both phases at rest, and the
gas pushed by the pressure gradient that carries the bed: with the drag
explicit (each phase sees the other's old velocity), the gas velocity is
multiplied by $1 - \Delta t/\tau_g$ each step, and $\Delta t/\tau_g \gg 2$.
With the 2 × 2 system of both phases solved per face (partial elimination, as
the solver does), any $\Delta t$ gives the steady slip of the drag law.
*/
static void drag_stiffness(void) {
  vfb_scene *sc = lesson_scene(VFB_ROOT "/models/tfm2d/settled.scene", NULL, 0);
  vfb_tfm2d_params P;
  if (vfb_tfm2d_params_from_scene(sc, &P)) exit(2);
  vfb_scene_free(sc);
  double es = 0.55, eg = 1 - es, U = 0.05;
  double beta = vfb_drag_beta(P.drag, &P.dragp, eg, U / eg);
  double tau_g = P.rho_g * eg / beta, tau_s = P.rho_s * es / beta;
  printf("drag at eps_s = %.2f, slip %.3f m/s: beta = %.3g kg/(m^3 s), tau_g = %.2e s, tau_s = "
         "%.2e s\n",
         es, U / eg, beta, tau_g, tau_s);
  /* the bed carried by the gas (u_s = 0 steady, drag held at this beta):
     -dp/dz = (eps_s rho_s + eps_g rho_g) g, and the gas slip that carries the
     solids' buoyant weight, eps_g eps_s (rho_s - rho_g) g / beta */
  double g0 = 9.81, dpdz = -(es * P.rho_s + eg * P.rho_g) * g0;
  double slip = eg * es * (P.rho_s - P.rho_g) * g0 / beta, dt = 1e-4;
  double ug_e = slip, us_e = 0, ug_i = slip, us_i = 0; /* start exactly at the steady state */
  ug_e *= 1.001;                                       /* and a 0.1 % perturbation of the gas */
  ug_i *= 1.001;
  for (int n = 1; n <= 20; n++) {
    /* explicit drag: each phase sees the other's old velocity */
    double ag = (-eg * dpdz - eg * P.rho_g * g0 - beta * (ug_e - us_e)) / (P.rho_g * eg);
    double as = (-es * dpdz - es * P.rho_s * g0 + beta * (ug_e - us_e)) / (P.rho_s * es);
    ug_e += dt * ag;
    us_e += dt * as;
    /* implicit drag: the 2 x 2 system of the face */
    double a_g = P.rho_g * eg / dt, a_s = P.rho_s * es / dt;
    double bg = a_g * ug_i - eg * dpdz - eg * P.rho_g * g0,
           bs = a_s * us_i - es * dpdz - es * P.rho_s * g0;
    double A11 = a_s + beta, A22 = a_g + beta, det = A11 * A22 - beta * beta;
    double us_new = (A22 * bs + beta * bg) / det, ug_new = (beta * bs + A11 * bg) / det;
    us_i = us_new;
    ug_i = ug_new;
    if (n == 1 || n == 5 || n == 20)
      printf("  step %2d (dt = 1e-4 s): explicit u_g = %10.3g m/s, u_s = %10.3g m/s | implicit u_g "
             "= %.5f m/s, "
             "u_s = %.2e m/s (steady: %.5f, 0)\n",
             n, ug_e, us_e, ug_i, us_i, slip);
  }
}

/* eps_s of S as a gnuplot image table "i j eps_s", one block per row */
static void write_eps_map(const vfb_tfm2d *S, const char *path) {
  FILE *o = fopen(path, "w");
  for (int j = 0; o && j < vfb_tfm2d_params_of(S)->nz; j++) {
    for (int i = 0; i < vfb_tfm2d_params_of(S)->nx; i++)
      fprintf(o, "%d %d %.4f\n", i, j,
              vfb_tfm2d_field_const(S, VFB_TFM2D_EPS_S)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, j)]);
    fputc('\n', o);
  }
  if (o) fclose(o);
}

/** ## Figs. S5 and S6 at classroom resolution
The three models on the 50 × 40 grid; eight snapshots over two cycles of the
vibration (S5) or of the gas pulsation (S6), one colour scale.
*/
static void figure(const char *name, const char *forcing, double t0, double t_end) {
  const char *models[3] = {"schaeffer", "srivastava", "proposed"};
  char gp[64];
  snprintf(gp, sizeof gp, "%s.gp", name);
  FILE *g = vfb_gp_open(".", name, 1600, 620, "font ',10'",
                        "%s at 4 mm: eps_s maps of the three models (notebook 04)", name);
  if (!g) return;
  fprintf(g, "set multiplot layout 3,8 title '%s at 4 mm (vfb tfm2d)'\nset cbrange [0:0.65]\n",
          name);
  fprintf(g, "set palette defined (0 'white', 0.3 '#9ecae1', 0.5 '#3182bd', 0.65 '#08306b')\n"
             "unset xtics\nunset ytics\nunset colorbox\nset size ratio 0.8\n");
  for (int m = 0; m < 3; m++) {
    char sets[512];
    snprintf(sets, sizeof sets, "friction.model=%s;grid.dx=0.004;domain.width=0.2;%s", models[m],
             forcing);
    vfb_tfm2d *S = make(sets);
    for (int c = 0; c < 8; c++) {
      double t = t0 + c * 0.05;
      if (t > t_end || vfb_tfm2d_advance(S, t)) break;
      char dat[64];
      snprintf(dat, sizeof dat, "%s-%d-%d.dat", name, m, c);
      write_eps_map(S, dat);
      fprintf(g, "set title '%s %d/4 T'\nplot '%s' using 1:2:3 with image notitle\n", models[m], c,
              dat);
    }
    vfb_tfm2d_free(S);
  }
  fprintf(g, "unset multiplot\n");
  fclose(g);
  if (vfb_gnuplot_available()) vfb_gnuplot(".", gp);
}

/** ## Experiment 3: why the front and back walls change the answer
The paper's beds were slabs: the simulations 2 mm deep between a front and a
back wall, the experiments 10 mm. A 2D solver sees no walls at all unless we
put their stress in, depth-averaged: on the solids the Johnson-Jackson wall
(partial slip: a collisional shear $F_2 u_s$ with $F_2 \propto \varphi'
\rho_s \varepsilon_s g_0 \sqrt\Theta$, and a frictional one
$\tan\varphi_w\,p_c$), on the gas the no-slip of a narrow gap, $12\mu_g
u_g/D^2$; both act as $2\tau_w/D$ per volume, so at $D$ = 2 mm they are
large: the walls carry a fifth to a third of a bed at rest, and they drain
the granular temperature, which the paper's setup transports
(`kinetic.theta = pde`). Below, the proposed model's Fig. S5 bed at 4 mm for
3 s, first purely 2D (`figS5-proposed-2d.scene`: no walls, the algebraic
Theta) and then as the paper ran it (`figS5-proposed.scene`). For each we
print what the plate and the walls carry and how rough the bed surface is
(the sd across x of the height where eps_s first exceeds 0.3 from the top),
and draw the last two vibration periods.
*/
/* models/tfm2d/SCENE.scene with the overrides `sets` ("sec.key=value;...") */
static vfb_tfm2d *load(const char *scene, const char *sets) {
  char path[512];
  snprintf(path, sizeof path, VFB_ROOT "/models/tfm2d/%s.scene", scene);
  vfb_scene *sc = lesson_scene_sets(path, sets);
  vfb_tfm2d_params P;
  if (vfb_tfm2d_params_from_scene(sc, &P)) {
    fprintf(stderr, "%s\n", vfb_last_error());
    exit(2);
  }
  vfb_scene_free(sc);
  return vfb_tfm2d_create(&P);
}

/* sd across x of the surface height (first eps_s > 0.3 from the top) [m] */
static double surface_roughness(const vfb_tfm2d *S) {
  int nx = vfb_tfm2d_params_of(S)->nx, nz = vfb_tfm2d_params_of(S)->nz;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < nx; i++) {
    double z = 0;
    for (int j = nz - 1; j >= 0; j--)
      if (vfb_tfm2d_field_const(S, VFB_TFM2D_EPS_S)[vfb_grid2d_at(vfb_tfm2d_grid(S), i, j)] > 0.3) {
        z = (j + 1) * vfb_tfm2d_params_of(S)->h;
        break;
      }
    sum += z, sum2 += z * z;
  }
  double m = sum / nx;
  return sqrt(fmax(sum2 / nx - m * m, 0.0));
}

static void walls_experiment(double t_end) {
  const char *scenes[2] = {"figS5-proposed-2d", "figS5-proposed"};
  const char *label[2] = {"2D, no walls", "quasi-2D, walls"};
  FILE *g = vfb_gp_open(".", "walls", 1600, 460, "font ',10'",
                        "the proposed Fig. S5 bed at 4 mm, without and with walls (notebook 04)");
  if (g)
    fprintf(g, "set multiplot layout 2,8 title 'figS5-proposed at 4 mm: top purely 2D, bottom "
               "quasi-2D (walls, Theta PDE)'\nset cbrange [0:0.65]\n"
               "set palette defined (0 'white', 0.3 '#9ecae1', 0.5 '#3182bd', 0.65 '#08306b')\n"
               "unset xtics\nunset ytics\nunset colorbox\nset size ratio 0.8\n");
  for (int r = 0; r < 2; r++) {
    vfb_tfm2d *S = load(scenes[r], "grid.dx=0.004");
    double rough = 0, dpw = 0, wall = 0;
    int n = 0;
    for (int c = 0; c < 8; c++) {
      double t = t_end - 0.4 + (c + 1) * 0.05;
      if (vfb_tfm2d_advance(S, t)) {
        printf("%s: %s\n", label[r], vfb_last_error());
        break;
      }
      double W = vfb_tfm2d_weight(S);
      rough += surface_roughness(S), dpw += vfb_tfm2d_plate_dp(S) / W;
      wall += vfb_tfm2d_wall_force(S) / W, n++;
      char dat[64];
      snprintf(dat, sizeof dat, "walls-%d-%d.dat", r, c);
      write_eps_map(S, dat);
      if (g)
        fprintf(g, "set title '%s %d/4 T'\nplot '%s' using 1:2:3 with image notitle\n",
                r ? "walls" : "2D", c, dat);
    }
    if (n)
      printf("%-16s t = %.1f-%.1f s: gas dp/W %.3f, walls carry %.3f W, surface roughness "
             "%.2f mm\n",
             label[r], t_end - 0.35, t_end, dpw / n, wall / n, 1e3 * rough / n);
    vfb_tfm2d_free(S);
  }
  if (g) {
    fprintf(g, "unset multiplot\n");
    fclose(g);
    if (vfb_gnuplot_available()) vfb_gnuplot(".", "walls.gp");
  }
}

int main(void) {
  int quick = getenv("VFB_NOTEBOOK_TEST") != NULL;
  const char *narrow = "grid.dx=0.004;domain.width=0.032";
  char sets[512];
  /** With every implicit piece on, the bed comes to rest on the plate: */
  snprintf(sets, sizeof sets, "%s", narrow);
  settle("implicit p_s, implicit visc", sets, quick ? 0.3 : 0.6);
  NOTEBOOK_OUTPUT();
  /** With the solids pressure explicit, the stiff packing pressure is
  integrated explicitly: the bed does not come to rest (it rattles on its own
  packing pressure, the plate stress swings far from the weight), or, on
  finer grids, the run cuts dt to its minimum and stops with the cell and a
  hint: */
  snprintf(sets, sizeof sets, "%s;tfm2d.implicit_solids_pressure=false;tfm2d.dt_min=1e-6", narrow);
  settle("explicit p_s", sets, quick ? 0.3 : 0.6);
  NOTEBOOK_OUTPUT();
  /** With the solids viscous stress explicit (frictional viscosities reach
  the 100 Pa s cap; the explicit limit at 4 mm is dt < dx^2 rho eps/(8 mu),
  about 3e-5 s, ten times below the step used) the bed does not settle
  either: it cuts dt to its minimum and stops with the time, the cell, the
  variable and a hint: */
  snprintf(sets, sizeof sets, "%s;tfm2d.implicit_viscous=false;tfm2d.dt_min=1e-6", narrow);
  settle("explicit viscous", sets, quick ? 0.3 : 0.6);
  NOTEBOOK_OUTPUT();
  /** The drag, one face by hand (Experiment 2): */
  drag_stiffness();
  NOTEBOOK_OUTPUT();
  /** Now the two Fig. S5 beds, without and with the walls: */
  walls_experiment(quick ? 0.4 : 3.0);
  NOTEBOOK_OUTPUT();
  /** ![The proposed model's Fig. S5 bed at 4 mm, purely 2D (top) and between
  walls (bottom), over the last two vibration periods](04-two-fluid/walls.png)

  In a bubbling, vibrated bed the walls' mean share is small (its sign
  follows the plate: over these two periods some −0.05 W, the walls pulling
  the bed down as it lifts); what they change is the flow: the quasi-2D bed
  bubbles in more and smaller bubbles, and its surface is flatter (a
  roughness of about 0.8 mm against 1.9 mm without walls, printed above).
  At this resolution both beds still bubble; on the paper's
  2 mm and 1 mm grids the difference is the whole story: without walls the
  bed heaps into a standing wave whose crest reaches the top of the domain,
  with them it bubbles in a lattice of small bubbles under a flat surface
  (src/tfm2d/README.md, "Fidelity and the grid study").

  Last, Figs. S5 and S6 (`figure` above; skipped under `make test`). The
  flow has developed for 1.6 s (`make figures` draws them after 4.6 s from
  runs of the scene files); the scene's measured U_mf (`flow.u_mf_model =
  auto`) sets U. Fig. S5: vibration at 5 Hz, 4.5 mm, U = 1.37 U_mf; Fig. S6:
  no vibration, the gas pulsed at 5 Hz, U = (1.54 - 1.25 sin 2 pi f t) U_mf. */
  if (!quick) {
    figure("figS5",
           "flow.u_mf_model=auto;flow.u_over_umf=1.37;vibration.frequency=5;vibration.amplitude=4."
           "5e-3",
           1.6, 2.0);
    figure("figS6",
           "flow.u_mf_model=auto;flow.mode=pulsed;flow.u_over_umf=1.54;flow.u_amp_over_umf=1.25;"
           "flow.frequency=5",
           1.6, 2.0);
  }
  NOTEBOOK_OUTPUT();
  /** ![Fig. S5 at 4 mm, purely 2D: the three models over two vibration
  periods](04-two-fluid/figS5.png)

  In Fig. S5 the beds of Schaeffer and S&S are still cut by horizontal gas
  layers that span the whole width: the bed started without any horizontal
  disturbance, and without a solids pressure below the friction onset the
  gas gathers into layers, as in the column of Lesson 2. S&S's bed is
  looser (its critical-state pressure holds it near 0.56) and stands
  higher. Only the proposed model's upper layers have broken into rows of
  bubbles, and its pattern repeats after one period (compare 0/4 T with
  4/4 T).

  ![Fig. S6 at 4 mm, purely 2D: the three models over two periods of the
  gas pulsation](04-two-fluid/figS6.png)

  With the gas pulsed instead of the plate vibrated (Fig. S6), the same
  holds: layers in the Schaeffer and S&S beds, bubbles in the proposed one,
  here larger and rising through the upper half of the bed at every phase.
  At 4 mm and 2 s this is the start of the paper's picture, not a
  reproduction of it: that needs the 1 mm grid and the walls
  (src/tfm2d/README.md).

  ## Exercises
  1. Change the vibration amplitude of Fig. S5 (Γ = (2πf)²A/g; 4.5 mm is
     Γ = 0.45).
     *Hint:* `vfb run models/tfm2d/figS5-proposed.scene --set grid.dx=0.004
     --set vibration.amplitude=2e-3` (then 8e-3), and `vfb tfm2d-figure` on
     the run; `vfb analyze RUN --from 2` measures λ_V and the correlation
     at one period.
     *What you should observe:* at 2 mm (Γ = 0.2) the bed bubbles much as
     without vibration, irregularly: the rows of voids, one per period,
     need the plate's downstroke to open them. Compare λ_V with u_b/f at
     each amplitude: one row leaves the plate per period where they agree.
  2. Change δ (`friction.delta`) of the proposed model.
     *Hint:* the packing where friction holds a bed at rest is
     ε_max − δ + (W/A_pc)^(1/10) (Lesson 1); `vfb check
     models/tfm2d/figS5-proposed.scene --set friction.delta=0.02` prints
     eps_s_cap.
     *What you should observe:* eps_s_cap moves down one for one with δ:
     `vfb check` gives 0.6354, 0.6304 and 0.6204 for δ = 0.005, 0.01
     (the default) and 0.02. A larger δ lets the bed settle looser, so the
     bed stands higher and its U_mf rises (Lesson 3).
  3. The walls.
     *Hint:* run `figS5-proposed.scene` at 4 mm with `--set
     tfm2d.wall_friction=coulomb`, then with `--set domain.depth=0.01` (the
     experiments' depth), and compare `vfb tfm2d-figure`, `vfb analyze` and
     the walls' share (one minus the plate stress over the weight, a column
     of timeseries.dat, averaged over whole periods) with Experiment 3.
     *What you should observe:* Coulomb's wall stress uses the whole p_s
     and no granular temperature; at 10 mm the wall stress per volume,
     2τ_w/D, is a fifth of that at 2 mm, and the bed bubbles in fewer,
     larger bubbles. We measured, on 3 s runs (`--set run.t_end=3`) and
     `vfb analyze RUN --from 2`: Johnson-Jackson walls at 2 mm 9.7 bubbles
     a frame of D_b = 7.2 mm; Coulomb walls 10.6 of 8.2 mm; Johnson-Jackson
     at 10 mm 8.8 of 8.8 mm, and its `structure` reads `layers` where the
     2 mm beds read `lattice`. Over the last two periods the walls pull the
     bed down by 0.04 W (Johnson-Jackson) and 0.05 W (Coulomb), and by
     nothing measurable at 10 mm.
  4. Run `vfb run models/tfm2d/figS6-proposed.scene --set grid.dx=0.004`.
     *Hint:* the gas is pulsed, the plate still: the voids are made by the
     gas surge, once per pulsation period.
     *What you should observe:* the voids form at the plate once per
     pulsation period and rise; compare their spacing with the vibrated
     bed's (`vfb analyze RUN --from 2` prints λ_V for both).
  */
  return 0;
}
