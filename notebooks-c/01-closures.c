/** # Lesson 1: three frictional models of a dense granular bed

A bed of 238 µm glass beads fluidized just above minimum fluidization is
dense: most of it sits near random close packing, and the particles touch
for long times. Two-fluid (continuum) models describe those enduring contacts
by a *frictional* solids pressure $p_s^f$ and viscosity $\mu_s^f$, added to the
kinetic-theory stresses of the collisions. Guo et al. (PNAS 2021) found that
the structured bubbling of a vibrated bed is reproduced only with their
critical-state pressure (SI Eq. S1), not with the Schaeffer or the
Srivastava–Sundaresan (S&S) models. In this lesson we compute the three
models side by side, see why they differ, and make Fig. 6G of the paper.

We use vfb's closure library: pure functions of scalars in SI units.
*/
#include "closures/closures.h"
#include "core/output.h"
#include "core/scene.h"
#include "core/status.h"
#include "lesson.h"
#include "notebook.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int vfb_closures_tabulate(const vfb_scene *sc, const char *dir, int make_figures);

/** ## The three models

**Schaeffer (1987)**, as MFiX codes it, is a packing pressure that switches
on at $\varepsilon_{s,max} = 0.63$ and rises as a tenth power:
$$p_s^f = P^* = A_{pc}\,(\varepsilon_s - \varepsilon_{s,max})^{n_{pc}},\qquad
  A_{pc} = 10^{24}\ \mathrm{Pa},\ n_{pc} = 10,$$
with a viscosity $\mu_s^f = P^*\sin\phi/\dot\gamma$, capped at 100 Pa s.

**Srivastava & Sundaresan (2003)** start from a *critical-state* pressure
that depends on packing alone,
$$p_c = F_r\frac{(\varepsilon_s - \varepsilon_{s,minf})^r}{(\varepsilon_{s,max} - \varepsilon_s)^s},
  \quad F_r = 0.05\ \mathrm{Pa},\ r = 2,\ s = 5,$$
continued by its tangent line beyond $\varepsilon_{s,max} - \delta$, and
correct it for dilation or compaction (SI Eq. S2):
$$\frac{p_s^f}{p_c} = \Big[1 - \frac{\nabla\cdot\mathbf u_s}{n\sqrt2\sin\phi\sqrt{\mathbf S:\mathbf S + \Theta/d_p^2}}\Big]^{n-1}.$$

**The proposed model** keeps Eqs. S2–S4 and replaces $p_c$ between
$\varepsilon_{s,minf}$ and $\varepsilon_{s,max} - \delta$ by (Eq. S1)
$$p_c = t_1\frac{\rho_p\,[(\varepsilon_{s,max} - \varepsilon_{s,minf})\,\dot\gamma\,d_p]^2}{(\varepsilon_{s,max} - \varepsilon_s)^2},
  \qquad t_1 = \tfrac2\pi\arctan[10^4(\varepsilon_s - \varepsilon_{s,minf})],$$
with Schaeffer's packing term added above $\varepsilon_{s,max} - \delta$ so
that the bed cannot overpack.

We load the paper's inputs for Fig. 6G from a scene file (γ̇ = 65 1/s,
Θ = 1e-4 m²/s², ∇·u_s = −10 1/s, so that Eq. S3 gives n = 1.03).
`lesson_scene` (notebooks-c/lesson.h, shared by the lessons) loads a scene
with overrides, or stops the lesson with the library's message:
*/
int main(void) {
  vfb_scene *sc = lesson_scene(VFB_ROOT "/models/closures/fig6g.scene", NULL, 0);
  vfb_friction_model model;
  vfb_friction_params fp;
  vfb_friction_from_scene(sc, &model, &fp);
  double gamma_dot = vfb_scene_num(sc, "closures.gamma_dot");
  vfb_strain strain = {0.5 * gamma_dot * gamma_dot, vfb_scene_num(sc, "closures.div_u_s"),
                       vfb_scene_num(sc, "closures.theta")};
  NOTEBOOK_OUTPUT();

  /** In simple shear $du/dz = G$ the deviatoric $\mathbf S:\mathbf S = G^2/2$ and
  $\dot\gamma = \sqrt{2\,\mathbf S:\mathbf S} = G$: that is why the strain state
  carries $\mathbf S:\mathbf S = \dot\gamma^2/2$.

  ## Side by side
  We print the frictional pressure of each model at a few packings. */
  const vfb_friction_model models[3] = {VFB_FRICTION_SCHAEFFER, VFB_FRICTION_SRIVASTAVA,
                                        VFB_FRICTION_PROPOSED};
  const double eps[] = {0.51, 0.55, 0.58, 0.60, 0.62, 0.625, 0.63, 0.64, 0.65};
  printf("p_s^f [Pa] at the Fig. 6G strain state\n");
  printf("%7s %14s %14s %14s\n", "eps_s", "Schaeffer", "S&S", "proposed");
  for (size_t i = 0; i < sizeof eps / sizeof eps[0]; i++) {
    printf("%7.3f", eps[i]);
    for (int m = 0; m < 3; m++)
      printf(" %14.4g", vfb_friction(models[m], &fp, eps[i], &strain).p_f);
    printf("\n");
  }
  NOTEBOOK_OUTPUT();

  /** Three things stand out. Schaeffer gives nothing at all below 0.63: the
  bed is frictionless until it is overpacked. S&S rises steeply from 0.5 and
  reaches $10^7$ Pa by 0.62, five thousand times the weight of the whole bed
  (1.4 kPa): any bed that slightly exceeds 0.6 is locked. The proposed model
  stays between 1 and 100 Pa over the whole dense range, comparable to the
  stresses that gas and gravity exert, and only its packing term stops
  overpacking.

  ## Why the proposed pressure depends on the shear rate
  The critical-state idea (Pouliquen et al. 2006) is that a sheared granular
  assembly dilates in proportion to its inertial number
  $I = \dot\gamma d_p/\sqrt{p/\rho_p}$:
  $\varepsilon_s = \varepsilon_{s,max} - (\varepsilon_{s,max} - \varepsilon_{s,minf})\,I$.
  Solved for the pressure, this is the second branch of Eq. S1 (without
  $t_1$): at a given packing, the pressure needed to hold it grows as
  $\dot\gamma^2$. A slowly sheared bed needs little pressure to stay at 0.6;
  a bed sheared fast must be pushed hard. S&S and Schaeffer instead tie the
  pressure to the packing alone (S&S's $\dot\gamma$ enters only through the
  correction of Eq. S2). We check the scaling: */
  printf("\np_c at eps_s = 0.60 against the shear rate\n%10s %14s %14s\n", "gamma_dot", "S&S",
         "proposed");
  for (double g = 6.5; g < 1000; g *= 10) {
    vfb_strain s = {0.5 * g * g, 0.0, 0.0};
    printf("%10.4g %14.6g %14.6g\n", g, vfb_friction(VFB_FRICTION_SRIVASTAVA, &fp, 0.6, &s).p_c,
           vfb_friction(VFB_FRICTION_PROPOSED, &fp, 0.6, &s).p_c);
  }
  NOTEBOOK_OUTPUT();

  /** A bed at rest ($\dot\gamma = 0$) therefore has *no* frictional pressure in the
  proposed model below $\varepsilon_{s,max} - \delta = 0.62$: a settled bed
  compacts until the packing term carries its weight. We measure where each
  model's pressure at rest reaches ten times the weight of the paper's bed
  (106 mm at 0.55), the packing `eps_s_cap` that a solver must never exceed: */
  double w = vfb_bed_weight_per_area(sc);
  printf("\nbed weight per area W = %.1f Pa; eps_s where p_f(rest) = 10 W:\n", w);
  for (int m = 0; m < 3; m++)
    printf("  %-11s %.5f\n", vfb_friction_name(models[m]),
           vfb_friction_eps_s_cap(models[m], &fp, w, 10.0));
  NOTEBOOK_OUTPUT();

  /** ## Fig. 6G
  `vfb closures` writes the table and the gnuplot script; here we call the
  same function, which writes `fig6g.dat`, `fig6g.gp` and `fig6g.png` into the
  current folder.

  ![Fig. 6G: frictional solids pressure of the three models](01-closures/fig6g.png)
  */
  if (vfb_closures_tabulate(sc, ".", 1) != VFB_SUCCESS) {
    fprintf(stderr, "%s\n", vfb_last_error());
    return 1;
  }
  printf("\nwrote fig6g.dat, fig6g.gp, fig6g.png\n");
  NOTEBOOK_OUTPUT();

  /** ## Exercise 1: change δ
  δ sets where the proposed model hands over from the critical-state branch
  to the packing term, and the S&S extension point. Run
  `vfb closures models/closures/fig6g.scene --set friction.delta=0.02 --out d02`
  and compare. We print what δ does to the pressure at 0.615 and to the cap.
  Which model is more sensitive, and why?

  *Hint:* δ moves the point ε_s,max − δ where S&S hands its
  $(\varepsilon_{s,max} - \varepsilon_s)^{-5}$ branch over to a tangent line,
  and where the proposed model hands over to its packing term.

  *What you should observe:* at 0.615 both pressures change by less than a
  factor of 2 between δ = 0.005 and 0.02 (S&S the more). The proposed
  model's cap, where a bed at rest stops compacting, moves down one for one
  with δ (about 0.635, 0.630, 0.620): in that model δ sets the packing of a
  settled bed. */
  printf("\nExercise 1: delta\n%7s %14s %14s %12s\n", "delta", "S&S(0.615)", "prop.(0.615)",
         "cap prop.");
  for (double d = 0.005; d < 0.03; d *= 2) {
    vfb_friction_params q = fp;
    q.delta = d;
    printf("%7.3f %14.5g %14.5g %12.5f\n", d,
           vfb_friction(VFB_FRICTION_SRIVASTAVA, &q, 0.615, &strain).p_f,
           vfb_friction(VFB_FRICTION_PROPOSED, &q, 0.615, &strain).p_f,
           vfb_friction_eps_s_cap(VFB_FRICTION_PROPOSED, &q, w, 10.0));
  }
  NOTEBOOK_OUTPUT();

  /** ## Exercise 2: change γ̇
  Run `vfb closures` with `--set closures.gamma_dot=6.5` and `=650`. By what
  factor does each curve move? Explain with the critical-state argument above.
  For a sweep over several values at once:
  `vfb sweep models/closures/fig6g.scene --vary closures.gamma_dot=6.5,20,65,200,650`
  tabulates each run's summary (p_f of each model at the scene's ε_s) in
  `sweep.dat` and plots it.

  *Hint:* in the proposed p_c, γ̇ enters squared; S&S's p_c has no γ̇, which
  enters only through ζ in the correction X of Eq. S2.

  *What you should observe:* the proposed p_f grows a hundredfold for each
  tenfold γ̇; the S&S p_f moves by less than 1 %, since X tends to 1 as ζ
  grows. */
  printf("\nExercise 2: p_f at eps_s = 0.58 against gamma_dot\n");
  for (double g = 6.5; g < 1000; g *= 10) {
    vfb_strain s = strain;
    s.sds = 0.5 * g * g;
    printf("  gamma_dot %6.1f 1/s: S&S %10.4g Pa, proposed %10.4g Pa\n", g,
           vfb_friction(VFB_FRICTION_SRIVASTAVA, &fp, 0.58, &s).p_f,
           vfb_friction(VFB_FRICTION_PROPOSED, &fp, 0.58, &s).p_f);
  }
  vfb_scene_free(sc);
  NOTEBOOK_OUTPUT();

  /** ## See also
  - `src/closures/` — each model with its equation and source;
  - [docs/closures.md](../docs/closures.md) — the equations, the sources and
    their disagreements;
  - Lesson 2 (`02-vibrated-column.c`) — what these pressures do in a vibrated column.
  */
  return 0;
}
