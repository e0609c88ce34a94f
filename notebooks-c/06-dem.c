/** # Lesson 6: the particles themselves (soft-sphere DEM)

The two-fluid model of lessons 4 and 5 treats the bed as a continuum. Guo et
al. (PNAS 2021) also ran *discrete* simulations (CFD-DEM, SI Table S2):
every bead is a sphere that moves by Newton's laws and touches its
neighbours through a contact law. vfb's dem stage is a compact version of
that: spheres with Hertz-Mindlin contacts in the form LIGGGHTS uses, a
velocity-Verlet integrator, linked cells with Verlet lists, a slab that is
periodic in x with walls at the bottom and in the depth, and the oscillating
gravity of the vibrated plate.

In this lesson we (1) collide two beads and see the contact law at work,
(2) see why the time step must be a small fraction of the Rayleigh time,
(3) let one bead settle in still gas to its terminal velocity, and (4) pour
a small slab and weigh it on its walls. Fig. S3 itself takes minutes and is
made by `make figures-dem-figS3`.
*/
#include "analysis/bubbles.h"
#include "closures/closures.h"
#include "core/constants.h"
#include "core/output.h"
#include "core/run.h"
#include "core/scene.h"
#include "core/stage.h"
#include "stages/registry.h"
#include "core/status.h"
#include "../tests/dem_settling.h"
#include "dem/dem.h"
#include "lesson.h"
#include "notebook.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;
static void check(int ok, const char *what) {
  printf("%s %s\n", ok ? "ok  " : "FAIL", what);
  if (!ok) failures++;
}

/** ## 1. Contact mechanics

Two spheres of radius $R$ that overlap by $\delta$ push each other apart
with the Hertz force; LIGGGHTS (`model hertz tangential history`) adds a
dashpot whose strength follows from the restitution coefficient $e$:
$$F_n = \tfrac43 Y^*\sqrt{R^*\delta}\,\delta - \gamma_n v_n,\qquad
\gamma_n = -2\sqrt{5/6}\,\beta\sqrt{2Y^*\sqrt{R^*\delta}\,m^*},\qquad
\beta = \frac{\ln e}{\sqrt{\ln^2 e + \pi^2}},$$
with $Y^* = E/(2(1-\nu^2))$, $R^* = R/2$, $m^* = m/2$ for equal beads. The
tangential force is a spring on the accumulated tangential displacement,
capped by Coulomb's $\mu |F_n|$. Table S2 beads are very soft
($E = 10^6$ Pa, about 1/70000 of real glass) so that the time step can be
large. We collide two of them head-on at the plate speed $2\pi f A = 0.25$
m/s and record the force against the overlap. */
static vfb_dem_law table_s2(double e) {
  vfb_dem_law law = {
      .young = 1e6, .poisson = 0.22, .restitution = e, .friction = 0.35, .rho_p = 2500};
  vfb_dem_law_init(&law);
  return law;
}

static const double D = 238e-6; /* bead diameter [m] */

/* Head-on collision at relative speed v with time step dt; returns e measured,
 * the contact duration, and (when f != NULL) writes delta and F_n. */
static void collide(double e, double v, double dt, double *e_out, double *t_out, FILE *f) {
  vfb_dem_law law = table_s2(e);
  vfb_dem s;
  if (vfb_dem_init(&s, 2, 0.01, 0.004, 0.004, false, &law, dt, 0.2 * D)) exit(1);
  s.g = 0;
  double xa[3] = {0.005 - 0.51 * D, 0.002, 0.002}, xb[3] = {0.005 + 0.51 * D, 0.002, 0.002};
  double va[3] = {0.5 * v, 0, 0}, vb[3] = {-0.5 * v, 0, 0};
  vfb_dem_add(&s, xa, va, D);
  vfb_dem_add(&s, xb, vb, D);
  vfb_dem_forces(&s);
  double t_on = -1;
  *t_out = NAN; /* no contact ended (not reached for these speeds) */
  for (long k = 0; k < 100000000; k++) {
    vfb_dem_step(&s);
    double delta = D - (s.x[3] - s.x[0]);
    if (delta > 0 && t_on < 0) t_on = s.time;
    if (delta > 0 && f) fprintf(f, "%.6g %.6g\n", delta / D * 100, -s.fc[3] * 1e3);
    if (delta <= 0 && t_on > 0) {
      *t_out = s.time - t_on;
      break;
    }
  }
  *e_out = (s.v[3] - s.v[0]) / v;
  vfb_dem_free(&s);
}

/* The eps_s field of a run's last snapshot as "x z eps_s" rows (gnuplot
 * `with image`), in mm; returns its time (NAN when unreadable). */
static double last_eps_map(const char *run_dir, const char *out) {
  char path[512], line[256], file[128] = "", name[128];
  double t = NAN, tt;
  snprintf(path, sizeof path, "%s/fields/index.txt", run_dir);
  FILE *f = fopen(path, "r");
  if (!f) return NAN;
  while (fgets(line, sizeof line, f))
    if (line[0] != '#' && sscanf(line, "%127s %lf", name, &tt) == 2) {
      snprintf(file, sizeof file, "%s", name);
      t = tt;
    }
  fclose(f);
  snprintf(path, sizeof path, "%s/fields/%s", run_dir, file);
  vfb_field2d fld;
  if (!file[0] || vfb_vtk_read(path, &fld)) return NAN;
  int k = vfb_field_index(&fld, "eps_s");
  FILE *o = fopen(out, "w");
  if (k < 0 || !o) {
    if (o) fclose(o);
    vfb_vtk_free(&fld);
    return NAN;
  }
  for (int j = 0; j < fld.nz; j++) {
    for (int i = 0; i < fld.nx; i++)
      fprintf(o, "%.4g %.4g %.4g\n", (i + 0.5) * fld.dx * 1e3, (j + 0.5) * fld.dz * 1e3,
              fld.data[k][(size_t)j * fld.nx + i]);
    fprintf(o, "\n");
  }
  fclose(o);
  vfb_vtk_free(&fld);
  return t;
}

int main(void) {
  const int quick = getenv("VFB_NOTEBOOK_TEST") != NULL;
  vfb_dem_law law = table_s2(0.97);
  double m = 2500 * M_PI / 6 * D * D * D;
  FILE *f = vfb_table_open("collision.dat", "head-on collision at 0.25 m/s, e = 0.5 and 0.97",
                           "delta_pct F_n_mN");
  double e97, t97, e50, t50;
  collide(0.97, 0.25, 1e-7, &e97, &t97, f);
  fprintf(f, "\n\n");
  collide(0.5, 0.25, 1e-7, &e50, &t50, f);
  fclose(f);
  double t_h = vfb_dem_hertz_time(0.5 * m, 0.25 * D, law.y_star, 0.25);
  printf("e = 0.97: measured %.4f, contact %.3g s (Hertz theory %.3g s)\n", e97, t97, t_h);
  printf("e = 0.50: measured %.4f, contact %.3g s\n", e50, t50);
  check(fabs(e97 - 0.97) < 0.005 && fabs(e50 - 0.5) < 0.005, "restitution within 0.005 of e");
  check(fabs(t97 / t_h - 1) < 0.05, "contact time within 5 % of Hertz");
  NOTEBOOK_OUTPUT();

  /** The loop in the force-overlap plane is the energy the dashpot takes: a
  thin loop at e = 0.97, a fat one at e = 0.5. The overlap reaches ~3 % of
  the diameter at this modest speed, because the beads are soft. The force is
  slightly negative just before the beads part: the dashpot pulls (LIGGGHTS
  without `limitForce`). */
  FILE *gp = vfb_gp_open(".", "collision", 800, 500, NULL,
                         "normal force against overlap of a head-on collision (notebook 06)");
  if (gp) {
    fprintf(gp, "set xlabel 'overlap / d (%%)'\nset ylabel 'normal force (mN)'\nset grid\n"
                "plot 'collision.dat' index 0 with lines lw 2 title 'e = 0.97', "
                "'' index 1 with lines lw 2 title 'e = 0.5'\n");
    fclose(gp);
  }
  if (vfb_gnuplot_available()) check(vfb_gnuplot(".", "collision.gp") == 0, "collision.png");
  NOTEBOOK_OUTPUT();

  /** ![Force against overlap during a head-on collision](06-dem/collision.png)

  ## 2. The time step

  A contact lasts $t_H \approx 2.87\,(m^{*2}/(R^* Y^{*2} v))^{1/5}$, 82 µs
  at 0.25 m/s, and the integrator must resolve it. The usual yardstick is the
  Rayleigh time of a surface wave across a particle,
  $t_R = \pi R\sqrt{\rho/G}/(0.1631\nu + 0.8766)$, 32 µs for these beads;
  Table S2's $\Delta t = 2\times10^{-6}$ s is 6 % of it. vfb refuses a scene
  whose dt exceeds `dem.dt_max_rayleigh` (0.2) of $t_R$. Let us measure what
  a coarser step does to the restitution of one collision. */
  double t_r = vfb_dem_rayleigh_time(0.5 * D, 2500, 1e6, 0.22);
  printf("\nRayleigh time %.3g s; Table S2 dt = 2e-6 s is %.3f t_R\n", t_r, 2e-6 / t_r);
  printf("%10s %10s %12s\n", "dt/t_R", "e", "t_c/t_H");
  const double fracs[] = {0.01, 0.05, 0.1, 0.2, 0.4};
  double e_first = 0, e_last = 0;
  for (int k = 0; k < 5; k++) {
    double e, t;
    collide(0.97, 0.25, fracs[k] * t_r, &e, &t, NULL);
    printf("%10.2f %10.5f %12.4f\n", fracs[k], e, t / t_h);
    if (k == 0) e_first = e;
    e_last = e;
  }
  check(fabs(e_first - 0.97) < 0.002, "fine step: e = 0.97");
  printf("at 0.4 t_R the restitution is off by %.3f\n", e_last - 0.97);
  NOTEBOOK_OUTPUT();

  /** A binary collision is forgiving: even at 0.4 t_R (about 6 steps a
  contact) the restitution is off by only ~0.001, and the duration by a few
  per cent (it is measured in whole steps). The time step is limited by the
  dense bed instead, where every bead has ~6 enduring contacts and a coarse
  step lets the stiff springs ring and pump energy; at 6 % of t_R the
  weight balance of section 4 closes to 0.1 %. The trade made by Table S2 is
  the stiffness: $t_R \propto E^{-1/2}$, so a softer bead allows a larger
  step, at the price of larger overlaps ($\delta \propto E^{-2/5}$ at a
  given impact speed) and slower elastic waves. `make figures-dem-tradeoff`
  measures it on a vibrated slab:

  ![The DEM trade-off: the error in bed height and in contact forces against
  dt and stiffness](../figures/dem-tradeoff.png)

  ## 3. Coupling with the gas

  In CFD-DEM the gas is solved on cells of a few particle diameters (1 mm
  here); each cell's solids fraction comes from the particles (vfb: each
  particle's volume goes to the cell of its centre), and each particle feels
  the drag of the two-fluid coefficient $\beta$ shared among the particles
  of its cell, plus the pressure gradient:
  $$\mathbf F_d = \frac{\beta V_p}{\varepsilon_s}(\mathbf u_g - \mathbf v_p),\qquad
    \mathbf F_p = -V_p\nabla p.$$
  A lone bead falling in still air must reach the terminal velocity of the
  drag law. The bead is the one tests/test_dem.c checks
  (`test_settling_in_gas`): one 1 mm gas cell of still air around it, its
  drag recomputed every step, in
  [tests/dem_settling.h](../tests/dem_settling.h), which both include; here
  it falls for 1.5 s and writes its velocity to `settling.dat`. (In a bed,
  `dem.gas = coupled` solves the gas on the tfm2d grid with the particles'
  drag returned to it: CFD-DEM; see src/dem/README.md.) */
  {
    FILE *fs = vfb_table_open("settling.dat", "one bead settling in still air", "t_s v_m_per_s");
    dem_settling bead;
    check(dem_settle_bead(&law, D, 1.5, fs, &bead) == 0, "settling run");
    fclose(fs);
    vfb_umf_params up = {.d_p = D, .rho_p = 2500, .rho_g = 1.2, .mu_g = 1.8e-5, .g = VFB_G0_EARTH};
    double vt = vfb_terminal_velocity(&up);
    printf("\nsettling bead: %.4f m/s after 1.5 s; Wen-Yu terminal velocity %.4f m/s\n",
           bead.v_down, vt);
    check(fabs(bead.v_down / vt - 1) < 0.02, "terminal velocity within 2 %");
  }
  NOTEBOOK_OUTPUT();

  /** ## 4. A settled slab on its walls

  We pour beads at random into a 2 mm deep slab and let them settle. At rest
  the floor and the two side walls must carry the weight together; the side
  walls take a share through friction (the Janssen effect), which grows with
  the depth of the bed relative to the 2 mm gap. */
  {
    int n = quick ? 150 : 600;
    vfb_dem s;
    vfb_dem_law lw = table_s2(0.97);
    if (vfb_dem_init(&s, n, 2.5e-3, 2e-3, 0.03, false, &lw, 2e-6, 0.15 * D)) return 1;
    double h_ins = n * M_PI / 6 * D * D * D / (2.5e-3 * 2e-3 * 0.25);
    vfb_dem_insert_random(&s, n, D, 0, 0, h_ins, 1, 0.02 * D);
    vfb_dem_forces(&s);
    double t_end = quick ? 0.04 : 0.08, window = 0.01, bottom = 0, walls = 0, tw = 0;
    while (s.time < t_end) {
      vfb_dem_step(&s);
      if (s.time > t_end - window) {
        bottom -= s.wall_force[0][2] * s.dt;
        walls -= (s.wall_force[1][2] + s.wall_force[2][2]) * s.dt;
        tw += s.dt;
      }
    }
    double w = 0;
    for (int i = 0; i < s.n; i++) w += s.m[i] * VFB_G0_EARTH;
    printf("\nslab of %d beads: floor %.4f W, side walls %.4f W, together %.4f W\n", s.n,
           bottom / tw / w, walls / tw / w, (bottom + walls) / tw / w);
    check(fabs((bottom + walls) / tw / w - 1) < 0.02, "floor + walls carry the weight");
    vfb_dem_free(&s);
  }
  NOTEBOOK_OUTPUT();

  /** ## 5. Fig. S3

  `models/dem/figS3.scene` vibrates a 10,000-bead slab at f = 5 Hz, A = 8 mm
  with U = 1.39 U_mf, the gas coupled (CFD-DEM on the tfm2d gas solver, 1 mm
  cells), and `vfb dem-figure` draws the beads coloured by the sum of their
  contact forces over their weight at eight phases of two cycles
  (`make figures-dem-figS3`, figures/figS3.png): the force chains that carry
  the bed light up while the plate pushes it and fade when the bed is thrown
  up.

  ![Fig. S3: the beads coloured by their contact force over their weight at
  eight phases of two cycles](../figures/figS3.png)

  ## 6. The DEM beside the two-fluid model, on the same bed

  Both stages write $\varepsilon_s$ snapshots in the same format
  (`fields/NNNNN.vti`; the DEM by the cell-volume method on `grid.dx`
  cells), so `vfb analyze` measures both the same way. We run the same bed
  twice: the figS3 slab (8 mm wide, 7 mm of beads, 1 mm cells, f = 5 Hz,
  A = 8 mm, U = 1.39 U_mf of Wen-Yu) as 10,000 beads and as the two-fluid
  model with the proposed frictional closure, for 50 ms of settling and one
  vibration cycle (1.25e9 particle-steps: 2 min of CPU on one core, about
  1.5 min on two idle cores; the two-fluid run takes seconds). Under `make
  test` both shrink to a 2 mm wide slab and 12 ms (a few seconds). */
  {
    const char *w = quick ? "domain.width=0.002" : "domain.width=0.008";
    const char *n = quick ? "dem.particles=2500" : "dem.particles=10000";
    const char *t = quick ? "run.t_end=0.012" : "run.t_end=0.25";
    const char *oi = quick ? "output.interval=0.004" : "output.interval=0.01";
    const char *dem_sets[] = {w, n, t, oi, "dem.particle_snapshots=false"};
    const char *tfm_sets[] = {w,
                              t,
                              oi,
                              "domain.height=0.03",
                              "bed.height=0.007",
                              "grid.dx=1e-3",
                              "vibration.amplitude=8e-3",
                              "flow.u_over_umf=1.39",
                              "flow.u_mf_model=wen_yu"};
    check(lesson_run(VFB_ROOT "/models/dem/figS3.scene", dem_sets, 5, "dem-bed") == 0,
          "DEM run of the bed");
    check(lesson_run(VFB_ROOT "/models/tfm2d/figS5-proposed-2d.scene", tfm_sets, 9, "tfm2d-bed") ==
              0,
          "two-fluid run of the same bed");
    double t_dem = last_eps_map("dem-bed", "eps-dem.dat");
    double t_tfm = last_eps_map("tfm2d-bed", "eps-tfm2d.dat");
    check(isfinite(t_dem) && isfinite(t_tfm), "eps_s maps of both runs");
    FILE *g = vfb_gp_open(".", "eps-maps", 900, 560, "font 'sans,11'",
                          "eps_s maps of the same bed, DEM and two-fluid (notebook 06)");
    if (g) {
      fprintf(g,
              "set multiplot layout 1,2\nset cbrange [0:0.65]\nset palette defined "
              "(0 'white', 0.3 '#9ecae1', 0.65 '#08306b')\nset size ratio -1\n"
              "set xlabel 'x (mm)'\nset ylabel 'z (mm)'\nset yrange [0:15]\n"
              "set title 'DEM (cell-volume eps_s), t = %.3g s'\n"
              "plot 'eps-dem.dat' with image notitle\n"
              "set title 'two-fluid (proposed), t = %.3g s'\n"
              "plot 'eps-tfm2d.dat' with image notitle\nunset multiplot\n",
              t_dem, t_tfm);
      fclose(g);
    }
    if (vfb_gnuplot_available()) check(vfb_gnuplot(".", "eps-maps.gp") == 0, "eps-maps.png");
    /* bubble statistics of both, as `vfb analyze RUN --from 0.05 --out DIR` */
    const char *from = quick ? "0" : "0.05";
    const char *runs[2] = {"dem-bed", "tfm2d-bed"}, *outs[2] = {"dem-bubbles", "tfm2d-bubbles"};
    printf("\nbubble statistics (vfb analyze, default definitions, from t = %s s):\n", from);
    printf("%10s %10s %8s %8s %9s %9s\n", "model", "frames", "count", "D_b mm", "u_b m/s",
           "eps_s max");
    for (int k = 0; k < 2; k++) {
      char *args[] = {"analyze", (char *)runs[k], "--from",      (char *)from,
                      "--out",   (char *)outs[k], "--no-figure", NULL};
      check(vfb_analysis_commands[0].main(7, args) == 0, "vfb analyze");
      char path[128], v[4][32];
      const char *keys[4] = {"frames", "bubbles_per_frame", "d_b_mm", "u_b_m_s"};
      snprintf(path, sizeof path, "%s/summary.txt", outs[k]);
      for (int j = 0; j < 4; j++)
        if (vfb_summary_read(path, keys[j], v[j], sizeof v[j])) snprintf(v[j], sizeof v[j], "-");
      char ms[32] = "-";
      snprintf(path, sizeof path, "%s/summary.txt", runs[k]);
      vfb_summary_read(path, k ? "max_eps_s" : "eps_s_bulk_mean", ms, sizeof ms);
      printf("%10s %10.6s %8.5s %8.5s %9.5s %9.6s\n", k ? "two-fluid" : "DEM", v[0], v[1], v[2],
             v[3], ms);
    }
  }
  NOTEBOOK_OUTPUT();

  /** ![eps_s of the same bed, DEM (left) and two-fluid (right), at the end
  of the run](06-dem/eps-maps.png)

  What to look for (full mode, t = 0.25 s): the two-fluid bed has expanded
  to ~9 mm with a loose, cellular interior, while the DEM bed sits at ~7 mm,
  packed. The DEM bed is grainy: a 1 mm cell of a 2 mm deep slab
  holds only ~60 beads, so the cell-volume $\varepsilon_s$ jumps by a bead's
  share (~1.7 %) and the surface is ragged; the two-fluid bed is smooth. The
  DEM bed is also looser (it packs at ~0.56-0.58 between walls 8 beads apart,
  against the continuum's cap of 0.63), which is why its U_mf is higher than
  Wen-Yu's: `vfb run models/dem/umf.scene` measures it by decreasing U as the
  paper did (about 6 cm/s against Wen-Yu's 4.6; Ergun at the DEM's packing
  gives 7.4). At U = 1.39 U_mf of Wen-Yu the DEM bed is therefore barely
  fluidized while the two-fluid bed is, and neither shows bubbles in a slab
  this narrow (33 beads, 8 cells): the bubble table above is the method,
  not a result. To compare bubbles, widen both (`domain.width = 0.04`, a
  50,000-bead DEM: about 10 min a cycle on two cores) and run several cycles.

  ## Exercises
  1. Run `models/dem/umf.scene` with `--set dem.umf_levels=20` and compare
     the knee with Ergun at the packing the run reports.
     *Hint:* with 10 levels only two steps lie on the fixed-bed line; the
     knee is where that line meets the plateau.
     *What you should observe:* we measured U_mf = 6.5 cm/s with 10 levels
     (2 steps on the fixed-bed line) and 5.4 cm/s with 20 (3 steps), both
     well below Ergun's 7.4 cm/s at the measured packing, 0.563 (the fixed
     bed's drag is above Ergun's: src/dem/README.md). More levels in the
     same 0.4 s make each step 20 ms short, so the knee moves by a
     centimetre per second instead of firming up: lengthen `run.t_end` with
     the levels.
  2. Set U to 1.39 of the *measured* DEM U_mf (`flow.u_mf_model = value`,
     `flow.u_mf_value = 0.06`) and run section 6 again: does the DEM bed
     bubble now?
     *Hint:* with Wen–Yu's 4.6 cm/s, U = 1.39 U_mf is only about 1.07 of the
     DEM bed's own U_mf.
     *What you should observe:* the excess gas velocity U − U_mf that feeds
     bubbles is about six times that of the Wen–Yu run (2.3 against
     0.4 cm/s): look for it in the voids below the surface of the ε_s maps
     and in `bubbles_per_frame`.
  */
  printf("\n%d check(s) failed\n", failures);
  NOTEBOOK_OUTPUT();
  return failures ? 1 : 0;
}
