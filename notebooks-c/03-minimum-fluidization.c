/** # Lesson 3: three ways to minimum fluidization

The paper sets its gas velocity as a multiple of the minimum fluidization
velocity, $U/U_{mf} = 1.37$ for Fig. S5, and it found $U_{mf}$ the way an
experimenter does: fluidize the bed, lower $U$ slowly, and read off where the
pressure drop stops being the bed's weight. In this lesson we compute $U_{mf}$
three ways, by a correlation, by a force balance, and by that procedure in the
vibrated column of Lesson 2, and see why they differ.

## A correlation: Wen and Yu

Wen & Yu (1966) fitted fluidization data of many powders with
$$Re_{mf} = \sqrt{33.7^2 + 0.0408\,Ar} - 33.7,\qquad
  Ar = \frac{\rho_g(\rho_p - \rho_g)g d_p^3}{\mu_g^2},\qquad
  U_{mf} = \frac{Re_{mf}\,\mu_g}{\rho_g d_p}.$$
It knows the particle and the gas but not how the bed is packed.
*/
#include "closures/closures.h"
#include "closures/flow.h"
#include "column1d/column1d.h"
#include "core/output.h"
#include "core/scene.h"
#include "core/status.h"
#include "lesson.h"
#include "notebook.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/** ## A force balance: Ergun at the packing of the bed

At minimum fluidization the drag of the gas carries the buoyant weight of
the bed. With Ergun's law for the drag of a packed bed (the dense branch of
Gidaspow's drag, which our two-fluid models use),
$$(1-\varepsilon)(\rho_p-\rho_g)g = 150\frac{(1-\varepsilon)^2\mu_g U}{\varepsilon^3 d_p^2}
  + 1.75\frac{(1-\varepsilon)\rho_g U^2}{\varepsilon^3 d_p},\qquad \varepsilon = \varepsilon_g .$$
$U_{mf}$ now depends on the packing $\varepsilon_{s,mf} = 1 - \varepsilon$, and
steeply: roughly as $\varepsilon_g^3/\varepsilon_s$, so that one per cent of
packing moves $U_{mf}$ by ten per cent.
*/
static void ergun_table(const vfb_umf_params *up) {
  printf("Ergun force balance:\n  eps_s,mf   U_mf [m/s]\n");
  for (double e = 0.55; e < 0.6451; e += 0.01)
    printf("  %.2f       %.5f\n", e, vfb_umf_ergun(up, e));
}

/** ## The decreasing-velocity procedure in the column

We ramp $U$ in the column from twice the Wen–Yu value down to zero in 10 s,
record the plate pressure drop $\Delta p(U)$, and intersect the fixed-bed
branch (a line through the settled samples near the knee) with the fluidized
level (the mean $\Delta p$ where the bed floats, which is $W$). The bed's mean
packing there is $\varepsilon_{s,mf}$. We do it for each frictional model: the
frictional pressure decides how tightly the bed packs when the gas lets go of
it. The proposed model has no pressure at rest below
$\varepsilon_{s,max} - \delta = 0.62$, so the bed packs to $0.62 + (W/A_{pc})^{1/10}$;
Schaeffer's starts only at 0.63; S&S's critical-state pressure holds the bed
near 0.56.
*/
static double umf_column(const char *model, FILE *all) {
  char s1[64];
  snprintf(s1, sizeof s1, "friction.model=%s", model);
  const char *sets[2] = {s1, "column1d.cells=40"};
  vfb_scene *sc = lesson_scene(VFB_ROOT "/models/column1d/umf.scene", sets, 2);
  vfb_flow flow;
  vfb_column c;
  if (vfb_flow_from_scene(sc, &flow) || vfb_column_from_scene(sc, &flow, &c)) {
    fprintf(stderr, "%s\n", vfb_last_error());
    exit(1);
  }
  vfb_umf_params up;
  vfb_umf_from_scene(sc, &up);
  vfb_umf_result r;
  if (vfb_column_umf(&c, 2.0 * vfb_umf_wen_yu(&up), 10.0, &r)) {
    fprintf(stderr, "%s: %s\n", model, vfb_last_error());
    exit(1);
  }
  double ergun = vfb_umf_ergun(&up, r.eps_s_mf);
  printf("  %-11s  %.5f    %.4f     %.5f      %+5.2f %%   %ld\n", model, r.u_mf, r.eps_s_mf, ergun,
         100 * (r.u_mf / ergun - 1), r.stats.steps);
  fprintf(all, "# %s: U_mf = %.6g m/s\n", model, r.u_mf);
  for (int k = 0; k < r.npoints; k++) fprintf(all, "%.6g %.6g\n", r.u[k], r.dp[k] / c.weight);
  fprintf(all, "\n\n");
  double u = r.u_mf;
  vfb_umf_result_free(&r);
  vfb_scene_free(sc);
  return u;
}

int main(void) {
  vfb_scene *base = lesson_scene(VFB_ROOT "/models/column1d/umf.scene", NULL, 0);
  vfb_umf_params up;
  vfb_umf_from_scene(base, &up);
  printf("Ar = %.4g, Wen-Yu U_mf = %.5f m/s\n\n", vfb_archimedes(&up), vfb_umf_wen_yu(&up));
  ergun_table(&up);
  NOTEBOOK_OUTPUT();

  /** The correlation (0.046 m/s) is a fit to many powders and knows nothing
  of this bed's packing; Ergun gives the same 0.046 m/s at
  $\varepsilon_s \approx 0.617$, the packing it implies. The force balance is
  exact for a uniform packed bed, but needs the packing, and $U_{mf}$
  changes by a factor of two between 0.55 and 0.64.

  Now the column, once per frictional model; the $\Delta p(U)$ curves go to
  one table, `umf-models.dat`: */
  FILE *all =
      vfb_table_open("umf-models.dat", "dp/W against U while U is lowered, one block per model",
                     "U dp_over_weight");
  if (!all) return 1;
  const char *models[3] = {"schaeffer", "proposed", "srivastava"};
  double u[3];
  printf("the column (40 cells, 10 s ramp):\n"
         "  model        U_mf [m/s] eps_s,mf   Ergun there   difference  steps\n");
  for (int m = 0; m < 3; m++) u[m] = umf_column(models[m], all);
  fclose(all);
  printf("\nU/U_mf = 1.37 gives U = %.4f (schaeffer), %.4f (proposed), %.4f (srivastava) m/s\n",
         1.37 * u[0], 1.37 * u[1], 1.37 * u[2]);
  NOTEBOOK_OUTPUT();

  /** We plot the three curves, with Wen–Yu's value as a dotted line: */
  FILE *gp = vfb_gp_open(".", "umf-models", 800, 540, "font ',11'",
                         "dp/W against U for the three frictional models (notebook 03)");
  if (gp) {
    fprintf(gp,
            "set xlabel 'U [m/s]'\nset ylabel '{/Symbol D}p / W'\nset grid\nset key bottom right\n"
            "set yrange [0:1.2]\nset arrow from %g, graph 0 to %g, graph 1 nohead dt 3\n"
            "plot 'umf-models.dat' index 0 w l lw 2 t 'Schaeffer', '' index 1 w l lw 2 t "
            "'proposed', '' index 2 w l lw 2 t 'S\\&S'\n",
            vfb_umf_wen_yu(&up), vfb_umf_wen_yu(&up));
    fclose(gp);
    if (vfb_gnuplot_available() && vfb_gnuplot(".", "umf-models.gp"))
      fprintf(stderr, "gnuplot failed\n");
  }
  vfb_scene_free(base);
  NOTEBOOK_OUTPUT();

  /** ![Delta p / W against U while U is lowered, for the three frictional
  models; the dotted line is Wen-Yu](03-minimum-fluidization/umf-models.png)

  The column measures $U_{mf}$ where its own frictional model leaves the
  bed: Schaeffer lets it pack to 0.636 (0.039 m/s), the proposed model to
  0.626 (0.043 m/s), S&S only to 0.56 (0.075 m/s). The measured values agree
  with Ergun at the measured packing to within 1 % for Schaeffer and the
  proposed model; S&S is 2.8 % off, because its bed has no sharp knee: its
  frictional pressure grows continuously from 0.5, so it carries part of
  the bed already above $U_{mf}$ and keeps compacting as $U$ falls.

  So the three answers differ for three reasons: the correlation knows no
  packing, the force balance needs one, and the column makes its own. And
  "$U/U_{mf} = 1.37$" means a different gas velocity for each model. That
  is why `flow.u_mf_model = auto` measures $U_{mf}$ per scene: the
  comparison of models in Lesson 2 is at the same *excess* gas velocity, as
  in the paper. */
  return 0;
}

/** ## Exercises

1. Ramp faster (5 s, 2 s): when does the measured $U_{mf}$ start to depend
   on the ramp? Which model needs the slowest ramp, and why?
   *Hint:* look at the bed collapse after defluidization: the knee is read
   from $\Delta p(U)$ while the bed is still compacting.
   *What you should observe:* S&S, whose bed keeps compacting as U falls
   (it has no sharp knee), needs the slowest ramp. We measured (the
   second argument of `vfb_column_umf` in `umf_column`): Schaeffer's U_mf
   moves by 0.03 % from 10 s to 5 s and by 0.7 % at 2 s; the proposed
   model's by 0.7 % at 5 s and 4.8 % at 2 s; S&S's by 6.4 % at 5 s and
   10 % at 2 s, its bed then packed less (0.566 against 0.558). At 1 s
   Schaeffer's and S&S's fits fail: no settled sample is left on the
   fixed-bed branch, and the message says to ramp more slowly.
2. Use `friction.eps_s_max = 0.60` with the proposed model: predict the new
   $U_{mf}$ from the Ergun table, then measure it.
   *Hint:* a proposed bed at rest settles near
   $\varepsilon_{s,max} - \delta + (W/A_{pc})^{1/10} \approx 0.598$ here;
   read Ergun's $U_{mf}$ there (docs/closures.md section 8).
   *What you should observe:* we measured 5.62 cm/s at
   $\varepsilon_{s,mf} = 0.596$, well above the 4.25 cm/s of the default
   and within 1 % of Ergun's 5.58 cm/s at that packing.
3. Why does the fluidized branch of S&S sit at $\Delta p/W \approx 0.99$
   rather than 1?
   *Hint:* at rest Δp/W plus the plate's solids stress over W is 1; compare
   the two in series.dat.
   *What you should observe:* on the fluidized branch (U above 1.05 U_mf)
   we measured a mean Δp/W of 0.982 for S&S against 0.9997 and 0.9995 for
   Schaeffer and the proposed model: the plate still carries 1 to 2 % of
   the S&S bed through its frictional pressure, which is finite from
   $\varepsilon_{s,minf} = 0.5$ on (Lesson 1).

## See also

[Lesson 2](02-vibrated-column.c), src/column1d/umf.c, src/closures/umf.c.
*/
