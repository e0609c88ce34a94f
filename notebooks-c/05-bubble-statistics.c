/** # Lesson 5: measuring bubbles the way the experiments do

Guo et al. (PNAS 2021) film their vibrated bed at 50 frames per second and
describe structured bubbling by five numbers: the bubble diameter $D_b$, the
rise velocity $u_b$, the horizontal and the vertical bubble distances
$\lambda_H$ and $\lambda_V$, and a *correlation coefficient* that says how
well the bubble pattern repeats. Their SI ("Experiments") says how the
numbers are averaged: every frame is measured, the 9000 frames of a
3-minute film are split into 9 segments of 1000 frames, each quantity is
averaged within a segment, and the table reports the mean ± standard
deviation of the 9 segment averages. The exact definitions of the five
numbers are in the main paper, not in our sources, so vfb makes each choice
explicit and an option of `vfb analyze`.

In this lesson we build a synthetic bed whose answers we know, measure it
step by step with the functions of `src/analysis/bubbles.h`, and then run
the whole analysis as `vfb analyze` does. Then we measure a two-fluid
(tfm2d) run of the paper's vibrated bed the same way, and show the commands
for a folder of camera frames.
*/
#include "analysis/bubbles.h"
#include "core/output.h"
#include "core/run.h"
#include "core/stage.h"
#include "stages/registry.h"
#include "core/status.h"
#include "lesson.h"
#include "notebook.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Copy a file (the run's figure next to the lesson's own). */
static void copy_file(const char *from, const char *to) {
  FILE *a = fopen(from, "rb"), *b = a ? fopen(to, "wb") : NULL;
  char buf[65536];
  size_t n;
  while (b && (n = fread(buf, 1, sizeof buf, a)) > 0) fwrite(buf, 1, n, b);
  if (a) fclose(a);
  if (b) fclose(b);
}

static void check(int st) {
  if (st != VFB_SUCCESS) {
    fprintf(stderr, "%s\n", vfb_last_error());
    exit(1);
  }
}

/** ## A bed with known bubbles

Our synthetic bed is an emulsion of solids fraction $\varepsilon_s = 0.55$
up to a flat surface at 100 mm, with an empty freeboard above. Circular voids
of diameter $D = 8$ mm rise at $u = 0.1$ m/s. One row of five bubbles leaves
$z = 10$ mm every vibration period $T = 1/f$ ($f = 5$ Hz), and successive rows
sit at alternating positions, half a spacing apart: a triangular lattice.
So the answers are
$$D_b = 8\ \mathrm{mm},\quad \lambda_H = L/5 = 20\ \mathrm{mm},\quad
  \lambda_V = u/f = 20\ \mathrm{mm},\quad u_b = 0.1\ \mathrm{m/s},$$
and the pattern repeats after *two* periods (after one, the rows have
swapped positions). With 50 frames per second a period is $N_T = 10$ frames
and the pattern period $N_P = 20$ frames. The cells are 0.5 mm, like a fine
two-fluid grid or a coarse camera. We write the snapshots as a run folder,
as legacy VTK (`fields/NNNNN.vtk` and `fields/index.txt`; the stages write
VTK XML, `fields/NNNNN.vti`, by default, and `vfb analyze` reads either). */
int main(void) {
  const int quick = getenv("VFB_NOTEBOOK_TEST") != NULL;
  const int frames = quick ? 40 : 200;
  vfb_synthetic_bed bed;
  vfb_synthetic_default(&bed);
  check(vfb_synthetic_run(&bed, frames, "lattice"));
  printf("synthetic lattice: %d frames of %d x %d cells, D = %g mm, lambda_H = %g mm, "
         "u = %g m/s, lambda_V = u/f = %g mm\n",
         frames, bed.nx, bed.nz, 1e3 * bed.diameter, 1e3 * bed.lambda_h, bed.u_rise,
         1e3 * bed.u_rise / bed.frequency);
  NOTEBOOK_OUTPUT();

  /** ## One frame, step by step

  We read one snapshot back. A simulation gives $\varepsilon_s$; we look at
  the gas fraction $\varepsilon_g = 1 - \varepsilon_s$, so that "bubble" is
  always "value above a threshold" (for camera frames the value is the
  normalized intensity, or one minus it when bubbles are dark). */
  vfb_frame_source *src = NULL;
  check(vfb_source_open_run("lattice", &src));
  vfb_frame f = {0};
  check(vfb_source_read(src, 7, &f));
  NOTEBOOK_OUTPUT();

  /** **Threshold.** A cell is gas where $\varepsilon_g > 0.55$ (an emulsion
  at minimum fluidization has $\varepsilon_g \approx 0.42$–$0.45$, a bubble
  close to 1). The value was fixed on synthetic beds sampled at 4, 2 and 1 mm
  (src/analysis/README.md): low enough that a 6 mm bubble smeared over 4 mm
  cells still crosses it, well above the emulsion.

  **Freeboard.** Above the bed surface everything is gas too, and it is
  not a bubble. We find the surface column by column: scanning a column
  from the top down, the gas cells met before the first dense cell are
  freeboard. A bubble that has opened into the freeboard is connected to it
  and is dropped with it.

  **Connected components.** Gas cells that touch (8 neighbours by default,
  4 as an option) form one bubble. We label them with a union-find forest:
  each cell is joined to its already visited neighbours, and, because the
  simulated bed is periodic in $x$, the last column is joined to the first,
  so a bubble cut by the boundary counts once, with its whole area.
  **Size.** Each cell holds the void weight
  $w = (\varepsilon_g - \varepsilon_{g,e})/(1 - \varepsilon_{g,e})$ (clipped to
  0..1, $\varepsilon_{g,e}$ the emulsion level, the median of the dense
  cells): the fraction of the cell an empty void with the same excess gas
  would fill. A bubble's area $A$ is $\sum w\,\Delta x\,\Delta z$ over its
  cells and the ring of cells around it (its smeared edge): averaging a fine
  field onto coarser cells keeps that sum, so $A$ means the same on every
  grid. Its equivalent diameter is $D = \sqrt{4A/\pi}$; the frame's $D_b$ is
  the number average. Regions with $D$ below 3 mm are noise and dropped. */
  vfb_bubble_opts o;
  vfb_bubble_opts_default(&o);
  vfb_bubble_work w = {0};
  vfb_bubble_list l = {0};
  check(vfb_bubbles_detect(&f, &o, &w, &l));
  double d_b, sd_d_b, lambda_h, lambda_v;
  vfb_bubbles_diameter(&l, &d_b, &sd_d_b);
  printf("\nframe 7 (t = %.2f s): %d bubbles, bed surface at z = %.1f mm\n", f.time, l.n,
         1e3 * (f.z0 + w.surface[0] * f.dz));
  printf("  first bubbles:   x [mm]   z [mm]   cells   D [mm]\n");
  for (int k = 0; k < l.n && k < 6; k++)
    printf("               %8.2f %8.2f %7d %8.3f\n", 1e3 * l.b[k].x, 1e3 * l.b[k].z, l.b[k].ncells,
           1e3 * l.b[k].d_eq);
  printf("  D_b = %.3f mm (true 8), sigma_Db/D_b = %.3f\n", 1e3 * d_b, sd_d_b / d_b);
  NOTEBOOK_OUTPUT();

  /** The measured $D_b$ is 8.14 mm, 1.7 % above the true 8 mm: a disc of
  16 cells across drawn on a grid (a cell counts when its centre is inside)
  holds a few more cells than $\pi D^2/4$. This pixelation error falls as the
  bubble spans more cells; at 3 cells across it would be tens of per cent,
  which is one reason for the minimum area.

  **Distances.** For each bubble, $\lambda_H$ is the horizontal distance to
  the nearest other bubble whose centroid is within one bubble diameter in
  height (its row), across the periodic boundary too; $\lambda_V$ is the
  vertical distance to the nearest bubble centroid more than one diameter
  higher (in the row above). Bubbles with no such partner (alone in a row,
  or in the top row) do not count; a frame where none has one gets `nan`,
  never 0. */
  vfb_bubbles_spacing(&l, f.nx * f.dx, o.periodic_x, &lambda_h, &lambda_v);
  printf("  lambda_H = %.2f mm (true 20), lambda_V = %.2f mm (true 20)\n", 1e3 * lambda_h,
         1e3 * lambda_v);
  NOTEBOOK_OUTPUT();

  /** **Rise velocity.** We match each bubble of a frame to the next frame's
  by mutual nearest neighbours, within a largest jump (by default the
  bubble's own diameter: at 50 fps a bubble moves 2 mm, its neighbours are
  20 mm away). A bubble claimed by two (a split or a coalescence) ends its
  track. The rise speed is $u = \Delta z/\Delta t$ of the centroid, and $u_b$
  the number average over the matched bubbles. */
  vfb_frame g = {0};
  vfb_bubble_list l2 = {0};
  check(vfb_source_read(src, 8, &g));
  check(vfb_bubbles_detect(&g, &o, &w, &l2));
  int next_track = 0;
  int matched =
      vfb_bubbles_track(&l, &l2, g.time - f.time, f.nx * f.dx, o.periodic_x, 0, &next_track);
  double u_sum = 0;
  for (int k = 0; k < l.n; k++)
    if (isfinite(l.b[k].u_rise)) u_sum += l.b[k].u_rise;
  printf("  frames 7 -> 8: %d of %d bubbles matched, u_b = %.4f m/s (true 0.1)\n", matched, l.n,
         u_sum / matched);
  NOTEBOOK_OUTPUT();

  /** ## The correlation coefficient

  The experiments call a bed *structured* when its bubble pattern repeats.
  We measure that with the Pearson coefficient between the bubble map of
  frame $k$ (1 inside a counted bubble, 0 elsewhere) and that of frame
  $k + N$, over the bed region:
  $$r_N = \frac{\sum_c (a_c - \bar a)(b_c - \bar b)}
               {\sqrt{\sum_c (a_c - \bar a)^2 \sum_c (b_c - \bar b)^2}}.$$
  Below we compute $r_N$ for every lag $N$ from 1 to 30 frames, averaged
  over the frames, and plot it: the correlogram. */
  const int nlag = 30, nuse = frames - nlag;
  size_t ncell = (size_t)f.nx * f.nz;
  double **maps = calloc((size_t)frames, sizeof *maps);
  for (int k = 0; k < frames; k++) {
    vfb_frame h = {0};
    vfb_bubble_list lh = {0};
    check(vfb_source_read(src, k, &h));
    check(vfb_bubbles_detect(&h, &o, &w, &lh));
    maps[k] = malloc(ncell * sizeof **maps);
    for (size_t c = 0; c < ncell; c++) maps[k][c] = w.label[c] > 0;
    vfb_bubble_list_free(&lh);
    vfb_frame_free(&h);
  }
  FILE *cg = vfb_table_open("correlogram.dat",
                            "mean Pearson coefficient of the bubble maps of frames k and k+lag",
                            "lag_frames lag_periods r_lattice");
  printf("\ncorrelogram of the lattice (50 fps, 5 Hz: 10 frames per period)\n");
  for (int lag = 1; lag <= nlag && nuse > 0; lag++) {
    double s = 0;
    for (int k = 0; k < nuse; k++) s += vfb_map_correlation(maps[k], maps[k + lag], ncell);
    fprintf(cg, "%d %.3f %.4f\n", lag, lag / 10.0, s / nuse);
    if (lag % 5 == 0) printf("  lag %2d frames: r = %+.3f\n", lag, s / nuse);
  }
  fclose(cg);
  NOTEBOOK_OUTPUT();

  /** At one period (10 frames) the rows are at the same heights but half a
  spacing aside: $r \approx -0.1$. At two periods (20 frames) the lattice is
  back: $r$ is almost 1. It falls short of 1 only in the frames where a row
  is released or removed between the two maps. That is why the default
  pattern lag is $N_P = 2\,f_{\rm camera}/f$. `vfb analyze` reports it as
  `correlation`, and the coefficient at one period as `correlation_1t`; both
  lags are options (`--lag`, `--lag-1t`), and so is correlating the gray
  values instead of the binary map (`--map grayscale`).

  We write the plot as an editable gnuplot script beside its data. */
  FILE *gp = vfb_gp_open(".", "correlogram", 700, 420, NULL,
                         "pattern correlation against lag (notebook 05)");
  check(gp ? VFB_SUCCESS : VFB_EIO);
  fprintf(gp, "set xlabel 'lag (vibration periods)'\nset ylabel 'correlation coefficient r'\n"
              "set yrange [-0.4:1.05]\nset grid\nset key bottom right\n"
              "plot 'correlogram.dat' using 2:3 with linespoints pt 7 title 'triangular "
              "lattice'\n");
  fclose(gp);
  if (vfb_gnuplot_available()) check(vfb_gnuplot(".", "correlogram.gp"));
  for (int k = 0; k < frames; k++) free(maps[k]);
  free(maps);
  NOTEBOOK_OUTPUT();

  /** ![Correlogram: r against the lag](05-bubble-statistics/correlogram.png)

  ## The whole analysis, with segments

  `vfb analyze RUN_DIR` does all of the above for every frame and writes
  `bubbles.dat` (one row per frame), `tracks.dat`, `bubbles.md` and a figure
  of one frame with the counted bubbles outlined and numbered. Then it splits
  the frames into segments (1000 by default, as in the paper; here 20),
  averages each quantity per segment, and reports mean ± sd over the
  segments, in summary.txt and in the layout of the paper's Table 1. */
  vfb_source_close(src);
  check(vfb_source_open_run("lattice", &src));
  o.lag = 20;
  o.lag_1t = 10;
  o.segment = 20;
  vfb_analysis_output out = {
      ".", "summary.txt", 7, vfb_gnuplot_available(), 5, "synthetic triangular lattice"};
  vfb_bubble_summary sum;
  check(vfb_analyze(src, &o, &out, &sum));
  vfb_source_close(src);
  printf("\nlattice, %d frames in %d segments:\n", sum.frames, sum.segments);
  printf("  D_b = %.3f ± %.3f mm, u_b = %.4f ± %.4f m/s, lambda_H = %.2f ± %.2f mm, "
         "lambda_V = %.2f ± %.2f mm\n  correlation = %.3f ± %.3f, at one period %.3f\n",
         1e3 * sum.d_b.mean, 1e3 * sum.d_b.sd, sum.u_b.mean, sum.u_b.sd, 1e3 * sum.lambda_h.mean,
         1e3 * sum.lambda_h.sd, 1e3 * sum.lambda_v.mean, 1e3 * sum.lambda_v.sd, sum.r.mean,
         sum.r.sd, sum.r_1t.mean);
  FILE *md = fopen("bubbles.md", "r");
  char line[1024];
  printf("\nbubbles.md:\n");
  while (md && fgets(line, sizeof line, md))
    if (line[0] == '|') printf("  %s", line);
  if (md) fclose(md);
  NOTEBOOK_OUTPUT();

  /** ![Frame 7 with the counted bubbles outlined and numbered; the green
  line is the bed surface found column by column](05-bubble-statistics/bubbles_frame.png)

  ## The same bubbles, placed at random

  To see that the correlation coefficient measures *structure* and not the
  mere presence of bubbles, we keep the bubbles (same size, number and
  speed) but place them at random at the start of every period. $D_b$ and
  $u_b$ hardly change; the correlation at the pattern period falls near 0. */
  bed.pattern = VFB_PATTERN_RANDOM;
  check(vfb_synthetic_run(&bed, frames, "random"));
  check(vfb_source_open_run("random", &src));
  vfb_analysis_output out_r = {"random", "random/summary.txt", -1, false, 5, "random bubbles"};
  check(vfb_analyze(src, &o, &out_r, &sum));
  vfb_source_close(src);
  printf("\nrandom placement: D_b = %.3f mm, u_b = %.4f m/s, correlation = %.3f (lattice: "
         "near 1)\n",
         1e3 * sum.d_b.mean, sum.u_b.mean, sum.r.mean);
  NOTEBOOK_OUTPUT();

  /** ## On a two-fluid run

  Now a simulation. We run the Fig. S5 bed with the proposed frictional
  model, in its purely 2D variant (no front and back walls; the paper's
  quasi-2D setup, `figS5-proposed.scene`, is measured on three grids in
  src/tfm2d/README.md), at classroom resolution (4 mm cells, 50 x 40) for 5 s, as
  `vfb run models/tfm2d/figS5-proposed-2d.scene --set grid.dx=0.004 --set
  run.t_end=5` would (about a minute on two cores), and measure it as
  `vfb analyze RUN --from 2` does: the first 2 s are the start-up
  transient, the frequency and the periodic boundary come from the run's
  `scene.resolved`, and the snapshots come every `output.interval` = 0.02 s
  (50 per second, the camera's rate). 3 s are 150 frames: one segment. (Under
  `make test` this part is skipped to keep the test short.) */
  if (quick) {
    printf("\n(test mode: the tfm2d run and its analysis are skipped)\n");
  } else {
    const char *sets[] = {"grid.dx=0.004", "run.t_end=5", "output.interval=0.02"};
    check(lesson_run(VFB_ROOT "/models/tfm2d/figS5-proposed-2d.scene", sets, 3,
                     "tfm2d-figS5-proposed"));
    /* The former definitions in cells, the frozen defaults, and a higher
       threshold: we measure with each and print them. */
    const char *variants[3][4] = {{"--min-area", "7.07", "--threshold", "0.8"},
                                  {"--min-diameter", "0.003", "--threshold", "0.55"},
                                  {"--min-diameter", "0.003", "--threshold", "0.7"}};
    const char *outs[3] = {"tfm2d-a", "tfm2d-figS5-proposed", "tfm2d-c"};
    for (int k = 0; k < 3; k++) {
      char *args[] = {"analyze",
                      "tfm2d-figS5-proposed",
                      "--from",
                      "2",
                      "--out",
                      (char *)outs[k],
                      (char *)variants[k][0],
                      (char *)variants[k][1],
                      (char *)variants[k][2],
                      (char *)variants[k][3],
                      k == 1 ? "--figure-frame" : "--no-figure",
                      k == 1 ? "100" : NULL,
                      NULL};
      if (vfb_analysis_commands[0].main(k == 1 ? 12 : 11, args) != 0) return 1;
    }
    printf("\ntfm2d figS5-proposed at 4 mm, t = 2..5 s (151 frames, one segment):\n");
    printf("%-16s %7s %6s %6s %7s %6s %6s %6s %6s %6s %9s %6s\n", "min size", "eps_g >", "count",
           "D_b mm", "u_b m/s", "l_H mm", "l_V mm", "r(2T)", "r2c", "r1c", "structure", "rough");
    for (int k = 0; k < 3; k++) {
      const char *keys[11] = {"bubbles_per_frame",    "d_b_mm",       "u_b_m_s",
                              "lambda_h_mm",          "lambda_v_mm",  "correlation",
                              "r2_compact",           "r1_compact",   "structure",
                              "surface_roughness_mm", "analysis_note"};
      char path[128], v[11][256], size[32];
      snprintf(path, sizeof path, "%s/summary.txt", outs[k]);
      for (int j = 0; j < 11; j++)
        if (vfb_summary_read(path, keys[j], v[j], sizeof v[j])) snprintf(v[j], sizeof v[j], "-");
      snprintf(size, sizeof size, "%s %s", k ? "D >=" : "cells >=", k ? "3 mm" : variants[k][1]);
      printf("%-16s %7s %6.5s %6.5s %7.5s %6.5s %6.5s %6.5s %6.5s %6.5s %9s %6.4s\n", size,
             variants[k][3], v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9]);
      if (strcmp(v[10], "all quantities measured")) printf("    note: %s\n", v[10]);
    }
    copy_file("tfm2d-figS5-proposed/bubbles_frame.png", "tfm2d-figS5-proposed-frame.png");
  }
  NOTEBOOK_OUTPUT();

  /** ![One snapshot of the two-fluid bed (proposed model, 4 mm) with its
  bubbles outlined](05-bubble-statistics/tfm2d-figS5-proposed-frame.png)

  With the former definitions in cells (a circle of three cells across,
  $\varepsilon_g > 0.8$) the 4 mm bed has no bubble at all: they are only two
  or three cells across, and their cores rarely pass 0.8; the note under the
  row says so instead of printing bare `nan`. The defaults (a void-weighted
  diameter of at least 3 mm, $\varepsilon_g > 0.55$) were fixed on
  synthetic beds sampled at 4, 2 and 1 mm, where they give the same $D_b$,
  $\lambda_H$ and $\lambda_V$ on each grid; here they find about five
  bubbles per frame. Compare $\lambda_V$ with $u_b/f$: one row of bubbles
  leaves the plate per cycle when the two agree. The `structure` column reads
  the maps of compact (round) bubbles: at this resolution they repeat after
  one period ($r_{1c} \ge r_{2c}$), aligned columns rather than the paper's
  triangular lattice. Use a finer grid (`grid.dx = 0.002` or 0.001) before
  setting these numbers beside the experiment.

  ## On camera frames

  A folder of camera frames (grayscale PNG, 8 or 16 bit) needs the frame
  rate, the pixel size and the frequency:

      vfb analyze --frames DIR --fps 50 --px 1e-4 --frequency 5 \
                  --bubbles light --region 0,0.2,0.01,0.12 --out DIR-analysis

  A region of gas that spans the whole width (a slug, or the horizontal
  voidage bands that a two-fluid bed started without any horizontal
  disturbance forms) is not a bubble: `vfb analyze` counts it apart, as
  `bands_per_frame`.

  Every definition above is an option (`vfb analyze --help`): the threshold,
  4- or 8-connectivity, the minimum area, periodic x, the surface cut, the
  bed region, the lags, binary or grayscale maps, the segment size and the
  largest tracking jump. When the numbers matter, vary them and report how
  much the result moves.

  ## Exercises
  1. Halve the resolution (`bed.dx = 1e-3`, `bed.nx = 100`, `bed.nz = 120`),
     then halve it again (2 mm, 4 mm), and watch the pixelation error of
     $D_b$.
     *Hint:* an 8 mm void is then 8 cells across instead of 16; what it
     holds depends on where its centre sits on the grid (here on a cell
     corner, and the rows rise a whole number of cells per frame).
     *What you should observe:* we measured $D_b$ = 8.137 mm at 0.5 mm and
     again at 1 mm (52 cells, exactly a quarter of the 208 at 0.5 mm: the
     same +1.7 %), then 7.82 mm at 2 mm and 7.71 mm at 4 mm (−2.3 % and
     −3.7 %, the void two cells across; these are means over the frames'
     bubbles, and a single bubble is off by more). λ_H and λ_V, measured
     between centroids,
     stay at 20.00 mm and $u_b$ at 0.1000 m/s on every grid.
  2. Set the threshold to 0.99 and to 0.3: which statistic breaks first,
     and why?
     *Hint:* the synthetic voids are empty (ε_g = 1) and the emulsion around
     them is at ε_g = 0.45.
     *What you should observe:* we measured: at 0.99 nothing changes
     ($D_b$ 8.137 mm, correlation 0.995, as at 0.55: the voids have sharp
     edges; a simulation's smooth bubbles would shrink); at 0.3 the
     emulsion itself is "gas", everything joins the freeboard, no bubble is
     left and every statistic is `nan`, the correlation too.
  3. Give the lattice a lag of 15 frames: what does $r$ say?
     *Hint:* 15 frames are 1.5 vibration periods.
     *What you should observe:* $r = -0.08$, as at one period (10 frames;
     the correlogram above prints it at lag 15): after a period and a half
     each row sits half a row spacing above where a row was, so the two
     maps do not overlap at all; two bubble maps without overlap give
     $r = -p/(1 - p)$, $p$ the share of the bed in bubbles, here about 0.08.

  ## See also
  `src/analysis/README.md` (the command, its options and outputs),
  `src/analysis/bubbles.h` (the definitions in code), the SI of Guo et al.
  (2021), section "Experiments".
  */
  vfb_bubble_list_free(&l);
  vfb_bubble_list_free(&l2);
  vfb_bubble_work_free(&w);
  vfb_frame_free(&f);
  vfb_frame_free(&g);
  return 0;
}
