/**
 * # `vfb closures`: the closures tabulated over eps_s, and Fig. 6G
 *
 * For the scene's material and the strain state of its `[closures]` section
 * (Fig. 6G: gamma_dot = 65 1/s, Theta = 1e-4 m^2/s^2, div u_s = -10 1/s, so
 * n = 1.03 by Eq. S3), we write
 *
 *   fig6g.dat     eps_s p_schaeffer p_srivastava p_proposed  (frictional p [Pa])
 *   fig6g.gp/png  the figure (log pressure axis; eps_s,minf, eps_s,max - delta
 *                 and eps_s,max marked)
 *   closures.dat  every closure at the same points (drag, kinetic theory,
 *                 mu_f and dp_f/deps_s of each model)
 *   closures-mu.gp/png  frictional viscosities
 *
 * In simple shear gamma_dot = sqrt(2 S:S), so S:S = gamma_dot^2 / 2.
 */
#include "closures/closures.h"

#include "closures/flow.h"
#include "core/cli.h"
#include "core/constants.h"
#include "core/output.h"
#include "core/run.h"
#include "core/stage.h"
#include "core/status.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static const vfb_friction_model models[3] = {VFB_FRICTION_SCHAEFFER, VFB_FRICTION_SRIVASTAVA,
                                             VFB_FRICTION_PROPOSED};

static int write_fig6g_gp(const char *dir, const vfb_friction_params *fp, double lo, double hi) {
  FILE *f =
      vfb_gp_open(dir, "fig6g", 900, 650, "enhanced font 'Sans,12'",
                  "Fig. 6G of Guo et al. (PNAS 2021): frictional solids pressure against eps_s\n"
                  "for the three models; written by `vfb closures`.");
  if (!f) return VFB_EIO;
  double em = fp->eps_s_max, emd = fp->eps_s_max - fp->delta, emin = fp->eps_s_minf;
  fprintf(
      f,
      "set logscale y\n"
      "set format y '10^{%%T}'\n"
      "set xrange [%g:%g]\n"
      "set yrange [1e-2:1e10]\n"
      "set xlabel 'solids fraction {/Symbol e}_s'\n"
      "set ylabel 'frictional solids pressure p_s^f (Pa)'\n"
      "set key top left box opaque\n"
      "set grid xtics ytics mytics lc rgb '#dddddd'\n"
      "eps_minf = %.10g; eps_md = %.10g; eps_max = %.10g\n"
      "set arrow 1 from eps_minf, graph 0 to eps_minf, graph 1 nohead dt 2 lc rgb 'gray30'\n"
      "set arrow 2 from eps_md, graph 0 to eps_md, graph 1 nohead dt 2 lc rgb 'gray30'\n"
      "set arrow 3 from eps_max, graph 0 to eps_max, graph 1 nohead dt 3 lc rgb 'gray30'\n"
      "set label 1 '{/Symbol e}_{s,minf}' at eps_minf, graph 0.04 offset 0.5,0\n"
      "set label 2 '{/Symbol e}_{s,max}-{/Symbol d}' at eps_md, graph 0.04 right offset -0.5,0\n"
      "set label 3 '{/Symbol e}_{s,max}' at eps_max, graph 0.10 offset 0.5,0\n"
      "pos(y) = (y > 0 ? y : 1/0)\n"
      "plot 'fig6g.dat' u 1:(pos($2)) w l lw 2.5 lc rgb '#1f77b4' t 'Schaeffer', \\\n"
      "     ''          u 1:(pos($3)) w l lw 2.5 lc rgb '#ff7f0e' t 'Srivastava-Sundaresan', \\\n"
      "     ''          u 1:(pos($4)) w l lw 2.5 lc rgb '#2ca02c' t 'proposed (Eq. S1)'\n",
      lo, hi, emin, emd, em);
  fclose(f);
  return VFB_SUCCESS;
}

static int write_mu_gp(const char *dir, double lo, double hi) {
  FILE *f = vfb_gp_open(dir, "closures-mu", 900, 650, "enhanced font 'Sans,12'",
                        "Frictional viscosity of the three models (columns of closures.dat),\n"
                        "written by `vfb closures`.");
  if (!f) return VFB_EIO;
  fprintf(f,
          "set logscale y\nset format y '10^{%%T}'\n"
          "set xrange [%g:%g]\nset yrange [1e-6:1e8]\n"
          "set xlabel 'solids fraction {/Symbol e}_s'\n"
          "set ylabel 'frictional viscosity {/Symbol m}_s^f (Pa s)'\n"
          "set key top left box opaque\n"
          "pos(y) = (y > 0 ? y : 1/0)\n"
          "plot 'closures.dat' u 1:(pos($10)) w l lw 2.5 t 'Schaeffer (capped at 100 Pa s)', \\\n"
          "     '' u 1:(pos($12)) w l lw 2.5 t 'Srivastava-Sundaresan', \\\n"
          "     '' u 1:(pos($14)) w l lw 2.5 t 'proposed'\n",
          lo, hi);
  fclose(f);
  return VFB_SUCCESS;
}

int vfb_closures_tabulate(const vfb_scene *sc, const char *dir, int make_figures);
int vfb_closures_tabulate(const vfb_scene *sc, const char *dir, int make_figures) {
  vfb_friction_model model;
  vfb_friction_params fp;
  vfb_kinetic_params kp;
  vfb_drag_model dm;
  vfb_drag_params dp;
  vfb_friction_from_scene(sc, &model, &fp);
  vfb_kinetic_from_scene(sc, &kp);
  vfb_drag_from_scene(sc, &dm, &dp);
  double gamma_dot = vfb_scene_num(sc, "closures.gamma_dot");
  vfb_strain st = {0.5 * gamma_dot * gamma_dot, vfb_scene_num(sc, "closures.div_u_s"),
                   vfb_scene_num(sc, "closures.theta")};
  double lo = vfb_scene_num(sc, "closures.eps_s_from"), hi = vfb_scene_num(sc, "closures.eps_s_to");
  long n = vfb_scene_int(sc, "closures.points");
  double slip = vfb_scene_num(sc, "closures.slip");

  char path[PATH_MAX], comment[1024];
  snprintf(comment, sizeof comment,
           "Fig. 6G (Guo et al., PNAS 2021, SI): frictional solids pressure p_s^f [Pa]\n"
           "inputs: gamma_dot = %g 1/s (S:S = gamma_dot^2/2), Theta = %g m^2/s^2, div u_s = %g "
           "1/s, rho_p = %g kg/m^3, d_p = %g m, phi = %g deg\n"
           "Table S3: eps_s_max = %g, eps_s_minf = %g, A_pc = %g Pa, n_pc = %g, delta = %g",
           gamma_dot, st.theta, st.div_u_s, fp.rho_p, fp.d_p, fp.phi * 180 / M_PI, fp.eps_s_max,
           fp.eps_s_minf, fp.a_pc, fp.n_pc, fp.delta);
  snprintf(path, sizeof path, "%s/fig6g.dat", dir);
  FILE *f6 = vfb_table_open(path, comment, "eps_s p_schaeffer p_srivastava p_proposed");
  if (!f6) return VFB_EIO;
  snprintf(path, sizeof path, "%s/closures.dat", dir);
  snprintf(comment, sizeof comment,
           "closures of vfb at the strain state of fig6g.dat; drag at |slip| = %g m/s; SI units\n"
           "g0: %s; beta: %s; p_kin, mu_kin (beta = 0), mu_b, k_s (beta = 0), dissipation at "
           "Theta",
           slip, kp.rdf == VFB_RDF_MA_AHMADI ? "Ma-Ahmadi" : "Carnahan-Starling",
           dm == VFB_DRAG_GIDASPOW ? "Gidaspow" : "Gidaspow blend");
  FILE *fc = vfb_table_open(path, comment,
                            "eps_s g0 beta p_kin mu_kin mu_b k_s dissipation "
                            "p_schaeffer mu_schaeffer p_srivastava mu_srivastava p_proposed "
                            "mu_proposed dpdeps_schaeffer dpdeps_srivastava dpdeps_proposed");
  if (!fc) {
    fclose(f6);
    return VFB_EIO;
  }
  for (long i = 0; i < n; i++) {
    double eps = lo + (hi - lo) * (double)i / (double)(n - 1);
    vfb_friction_out o[3];
    for (int m = 0; m < 3; m++) o[m] = vfb_friction(models[m], &fp, eps, &st);
    fprintf(f6, "%.6f %.12e %.12e %.12e\n", eps, o[0].p_f, o[1].p_f, o[2].p_f);
    fprintf(fc, "%.6f %.8e %.8e %.8e %.8e %.8e %.8e %.8e", eps, vfb_g0(kp.rdf, eps),
            vfb_drag_beta(dm, &dp, 1.0 - eps, slip), vfb_lun_pressure(&kp, eps, st.theta),
            vfb_lun_shear_viscosity(&kp, eps, st.theta, 0.0),
            vfb_lun_bulk_viscosity(&kp, eps, st.theta), vfb_lun_conductivity(&kp, eps, st.theta, 0),
            vfb_lun_dissipation(&kp, eps, st.theta));
    for (int m = 0; m < 3; m++) fprintf(fc, " %.8e %.8e", o[m].p_f, o[m].mu_f);
    for (int m = 0; m < 3; m++) fprintf(fc, " %.8e", o[m].dp_f_deps);
    fprintf(fc, "\n");
  }
  fclose(f6);
  fclose(fc);
  VFB_TRY(write_fig6g_gp(dir, &fp, lo, hi));
  VFB_TRY(write_mu_gp(dir, lo, hi));
  if (make_figures) {
    VFB_TRY(vfb_gnuplot(dir, "fig6g.gp"));
    VFB_TRY(vfb_gnuplot(dir, "closures-mu.gp"));
  }
  return VFB_SUCCESS;
}

/**
 * ## `vfb run` for `[run] stage = closures`
 * Tabulates as above into the run folder and reports, at the scene's
 * bed.eps_s_init and strain state, each model's p_f; each model's eps_cap
 * for the scene's bed; U_mf by Wen-Yu and by Ergun. A sweep over friction
 * constants (`vfb sweep --vary friction.delta=...`) then shows how sensitive
 * each number is.
 */
static int closures_run(const vfb_scene *sc, vfb_run *run, const vfb_run_options *opt) {
  (void)opt;
  int st = vfb_closures_tabulate(sc, vfb_run_dir(run), 1);
  if (st) {
    vfb_run_fail(run, vfb_last_error());
    return st;
  }
  vfb_friction_model model;
  vfb_friction_params fp;
  vfb_friction_from_scene(sc, &model, &fp);
  double gamma_dot = vfb_scene_num(sc, "closures.gamma_dot");
  vfb_strain s = {0.5 * gamma_dot * gamma_dot, vfb_scene_num(sc, "closures.div_u_s"),
                  vfb_scene_num(sc, "closures.theta")};
  double eps = vfb_scene_num(sc, "bed.eps_s_init"), w = vfb_bed_weight_per_area(sc);
  vfb_run_summary_num(run, "eps_s", eps);
  vfb_run_summary_num(run, "bed_weight_per_area_pa", w);
  for (int m = 0; m < 3; m++) {
    char key[64];
    snprintf(key, sizeof key, "p_f_%s", vfb_friction_name(models[m]));
    vfb_run_summary_num(run, key, vfb_friction(models[m], &fp, eps, &s).p_f);
    snprintf(key, sizeof key, "mu_f_%s", vfb_friction_name(models[m]));
    vfb_run_summary_num(run, key, vfb_friction(models[m], &fp, eps, &s).mu_f);
    snprintf(key, sizeof key, "eps_s_cap_%s", vfb_friction_name(models[m]));
    vfb_run_summary_num(run, key, vfb_friction_eps_s_cap(models[m], &fp, w, 10.0));
  }
  vfb_run_summary_num(run, "eps_s_cap", vfb_friction_eps_s_cap(model, &fp, w, 10.0));
  vfb_umf_params up;
  vfb_umf_from_scene(sc, &up);
  vfb_run_summary_num(run, "u_mf_wen_yu", vfb_umf_wen_yu(&up));
  vfb_run_summary_num(run, "u_mf_ergun", vfb_umf_ergun(&up, eps));
  vfb_run_log(run, "closures tabulated in %s (fig6g.dat, closures.dat, fig6g.png)",
              vfb_run_dir(run));
  return VFB_SUCCESS;
}

const vfb_stage vfb_stage_closures = {"closures", closures_run, NULL, NULL, NULL};

/* `vfb closures SCENE`: the tables and figures into --out DIR, no run folder. */
static const char usage_closures[] =
    "usage: vfb closures SCENE [--set section.key=value]... [--out DIR]\n"
    "  Tabulate the closures over eps_s for the scene's parameters ([closures] section):\n"
    "  DIR/fig6g.dat (eps_s p_schaeffer p_srivastava p_proposed), DIR/closures.dat,\n"
    "  DIR/fig6g.gp and fig6g.png. DIR defaults to runs/<scene name>/.\n";

static int cmd_closures(int argc, char **argv) {
  vfb_cli_opts o;
  int st = vfb_cli_parse(argc, argv, "so", &o, usage_closures);
  if (st) return st;
  if (o.help) {
    fputs(usage_closures, stdout);
    return 0;
  }
  if ((st = vfb_cli_need_scene(&o, usage_closures))) return st;
  vfb_scene *sc;
  if ((st = vfb_cli_load_scene(&o, &sc))) return st;
  char dir[PATH_MAX];
  if (o.out)
    snprintf(dir, sizeof dir, "%s", o.out);
  else
    snprintf(dir, sizeof dir, "runs/%s", vfb_scene_name(sc));
  st = vfb_mkdir_p(dir);
  if (!st) st = vfb_closures_tabulate(sc, dir, 1);
  vfb_scene_free(sc);
  if (st) {
    vfb_error_print();
    return 1;
  }
  printf("wrote %s/fig6g.dat, fig6g.gp, fig6g.png, closures.dat\n", dir);
  return 0;
}

const vfb_command vfb_closures_commands[] = {
    {"closures", "tabulate the closures over eps_s (Fig. 6G)", cmd_closures},
    {NULL, NULL, NULL},
};

/* `vfb check` of a closures scene: the derived numbers and the switches. */
static void closures_check(const vfb_scene *sc, FILE *out) {
  vfb_closures_print_derived(sc, out);
  vfb_closures_print_switches(sc, out);
}

static const char *const closures_sections[] = {
    "run", "material", "gas", "drag", "kinetic", "friction", "bed", "closures", NULL};

const vfb_stage_entry vfb_stage_entry_closures = {
    "closures",        &vfb_stage_closures, vfb_closures_commands,
    closures_sections, closures_check,      false};
