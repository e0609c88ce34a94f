/**
 * # Closure parameters from a scene
 */
#include "closures/closures.h"
#include "closures/flow.h"

#include "core/constants.h"
#include "core/scene.h"

#include <math.h>
#include <stdio.h>

void vfb_drag_from_scene(const vfb_scene *sc, vfb_drag_model *model, vfb_drag_params *p) {
  *model = vfb_scene_is(sc, "drag.model", "gidaspow_blend") ? VFB_DRAG_GIDASPOW_BLEND
                                                            : VFB_DRAG_GIDASPOW;
  p->d_p = vfb_scene_num(sc, "material.d_p");
  p->rho_g = vfb_scene_num(sc, "gas.rho_g");
  p->mu_g = vfb_scene_num(sc, "gas.mu_g");
}

void vfb_kinetic_from_scene(const vfb_scene *sc, vfb_kinetic_params *p) {
  p->d_p = vfb_scene_num(sc, "material.d_p");
  p->rho_s = vfb_scene_num(sc, "material.rho_p");
  p->e = vfb_scene_num(sc, "material.restitution");
  p->rdf = vfb_scene_is(sc, "kinetic.radial", "ma_ahmadi") ? VFB_RDF_MA_AHMADI
                                                           : VFB_RDF_CARNAHAN_STARLING;
}

void vfb_friction_from_scene(const vfb_scene *sc, vfb_friction_model *model,
                             vfb_friction_params *p) {
  const char *m = vfb_scene_str(sc, "friction.model");
  *model = m[0] == 's'   ? (m[1] == 'c' ? VFB_FRICTION_SCHAEFFER : VFB_FRICTION_SRIVASTAVA)
           : m[0] == 'p' ? VFB_FRICTION_PROPOSED
                         : VFB_FRICTION_NONE;
  p->eps_s_max = vfb_scene_num(sc, "friction.eps_s_max");
  p->eps_s_minf = vfb_scene_num(sc, "friction.eps_s_minf");
  p->a_pc = vfb_scene_num(sc, "friction.a_pc");
  p->n_pc = vfb_scene_num(sc, "friction.n_pc");
  p->delta = vfb_scene_num(sc, "friction.delta");
  p->fr = vfb_scene_num(sc, "friction.fr");
  p->r = vfb_scene_num(sc, "friction.r");
  p->s = vfb_scene_num(sc, "friction.s");
  p->n_compaction = vfb_scene_num(sc, "friction.n_compaction");
  p->phi = vfb_scene_num(sc, "material.phi_deg") * M_PI / 180.0;
  p->t1_sharpness = vfb_scene_num(sc, "friction.t1_sharpness");
  p->mu_max = vfb_scene_num(sc, "friction.mu_max");
  p->zeta_min = vfb_scene_num(sc, "friction.zeta_min");
  p->d_p = vfb_scene_num(sc, "material.d_p");
  p->rho_p = vfb_scene_num(sc, "material.rho_p");
  p->schaeffer_onset_minf = vfb_scene_is(sc, "friction.schaeffer_onset", "eps_s_minf");
}

void vfb_umf_from_scene(const vfb_scene *sc, vfb_umf_params *p) {
  p->d_p = vfb_scene_num(sc, "material.d_p");
  p->rho_p = vfb_scene_num(sc, "material.rho_p");
  p->rho_g = vfb_scene_num(sc, "gas.rho_g");
  p->mu_g = vfb_scene_num(sc, "gas.mu_g");
  p->g = VFB_G0_EARTH;
}

double vfb_bed_weight_per_area(const vfb_scene *sc) {
  return (vfb_scene_num(sc, "material.rho_p") - vfb_scene_num(sc, "gas.rho_g")) *
         vfb_scene_num(sc, "bed.eps_s_init") * VFB_G0_EARTH * vfb_scene_num(sc, "bed.height");
}

void vfb_closures_print_derived(const vfb_scene *sc, FILE *f) {
  vfb_umf_params up;
  vfb_umf_from_scene(sc, &up);
  vfb_vibration vib;
  vfb_vibration_from_scene(sc, &vib);
  vfb_friction_model fm;
  vfb_friction_params fp;
  vfb_friction_from_scene(sc, &fm, &fp);
  double eps = vfb_scene_num(sc, "bed.eps_s_init");
  double w = vfb_bed_weight_per_area(sc);
  fprintf(f, "\nderived numbers:\n");
  fprintf(f, "  %-34s %12.6g  %s\n", "Archimedes number Ar", vfb_archimedes(&up), "-");
  fprintf(f, "  %-34s %12.6g  %s\n", "U_mf Wen-Yu", vfb_umf_wen_yu(&up), "m/s");
  fprintf(f, "  %-34s %12.6g  %s (at eps_s = %g)\n", "U_mf Ergun force balance",
          vfb_umf_ergun(&up, eps), "m/s", eps);
  fprintf(f, "  %-34s %12.6g  %s\n", "particle relaxation time tau_p",
          vfb_particle_relaxation_time(&up), "s");
  fprintf(f, "  %-34s %12.6g  %s\n", "terminal velocity (single particle)",
          vfb_terminal_velocity(&up), "m/s");
  fprintf(f, "  %-34s %12.6g  %s\n", "Gamma = (2 pi f)^2 A / g", vfb_vibration_gamma(&vib), "-");
  fprintf(f, "  %-34s %12.6g  %s\n", "peak plate speed 2 pi f A",
          2 * M_PI * vib.frequency * vib.amplitude, "m/s");
  fprintf(f, "  %-34s %12.6g  %s\n", "bed weight per area", w, "Pa");
  if (fm != VFB_FRICTION_NONE)
    fprintf(f, "  %-34s %12.6g  %s (p_f at rest = 10 x bed weight)\n", "eps_s_cap",
            vfb_friction_eps_s_cap(fm, &fp, w, 10.0), "-");
  vfb_flow flow;
  if (!vfb_scene_is(sc, "flow.u_mf_model", "auto") && vfb_flow_from_scene(sc, &flow) == 0) {
    fprintf(f, "  %-34s %12.6g  %s (%s)\n", "U_mf used", flow.u_mf, "m/s", flow.u_mf_how);
    fprintf(f, "  %-34s %12.6g  %s\n", "U (or U_avg)", flow.u, "m/s");
  }
}

void vfb_closures_print_switches(const vfb_scene *sc, FILE *f) {
  vfb_vibration vib;
  vfb_vibration_from_scene(sc, &vib);
  fprintf(f, "\nphysics switched on:\n");
  fprintf(f, "  stage       %s\n", vfb_scene_str(sc, "run.stage"));
  if (vib.amplitude > 0)
    fprintf(f, "  vibration   yes: f = %g Hz, A = %g m, Gamma = %.3g\n", vib.frequency,
            vib.amplitude, vfb_vibration_gamma(&vib));
  else
    fprintf(f, "  vibration   no\n");
  double u = vfb_scene_num(sc, "flow.u"), k = vfb_scene_num(sc, "flow.u_over_umf");
  if (u > 0 || k > 0 || !vfb_scene_is(sc, "flow.mode", "constant"))
    fprintf(f, "  gas flow    yes: %s\n", vfb_scene_str(sc, "flow.mode"));
  else
    fprintf(f, "  gas flow    no (U = 0)\n");
  fprintf(f, "  friction    %s\n", vfb_scene_str(sc, "friction.model"));
  fprintf(f, "  Theta       %s\n", vfb_scene_str(sc, "kinetic.theta"));
  fprintf(f, "  drag        %s\n", vfb_scene_str(sc, "drag.model"));
}
