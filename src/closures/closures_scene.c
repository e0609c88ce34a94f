/**
 * # Closure parameters from a scene
 */
#include "closures/closures.h"

#include "core/constants.h"
#include "core/scene.h"

#include <math.h>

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
