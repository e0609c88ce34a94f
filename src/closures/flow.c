/**
 * # The driving from a scene: U(t) and g(t)
 *
 * U_mf comes from the closure the scene names (Wen-Yu, Ergun, a number);
 * a measured U_mf (auto) is a stage's: the stage hands the number to
 * vfb_flow_from_scene_umf.
 */
#include "closures/flow.h"

#include "closures/closures.h"
#include "core/constants.h"
#include "core/status.h"

#include <math.h>
#include <stdio.h>

int vfb_flow_from_scene(const vfb_scene *sc, vfb_flow *flow) {
  vfb_umf_params up;
  vfb_umf_from_scene(sc, &up);
  if (vfb_scene_is(sc, "flow.u_mf_model", "wen_yu"))
    return vfb_flow_from_scene_umf(sc, vfb_umf_wen_yu(&up), NAN, "wen_yu", flow);
  if (vfb_scene_is(sc, "flow.u_mf_model", "ergun")) {
    double eps_s = vfb_scene_num(sc, "bed.eps_s_init");
    char how[64];
    snprintf(how, sizeof how, "ergun at eps_s = %.4g", eps_s);
    return vfb_flow_from_scene_umf(sc, vfb_umf_ergun(&up, eps_s), eps_s, how, flow);
  }
  if (vfb_scene_is(sc, "flow.u_mf_model", "value"))
    return vfb_flow_from_scene_umf(sc, vfb_scene_num(sc, "flow.u_mf_value"), NAN, "value", flow);
  return vfb_scene_fail(sc, "flow.u_mf_model",
                        "u_mf_model = auto is measured by a stage, not given by a closure (the "
                        "stage's parameters resolve it: vfb_column1d_flow_from_scene); allowed "
                        "here: wen_yu, ergun, value");
}

int vfb_flow_from_scene_umf(const vfb_scene *sc, double u_mf, double eps_s_mf, const char *how,
                            vfb_flow *flow) {
  flow->u_mf = u_mf;
  flow->eps_s_mf = eps_s_mf;
  snprintf(flow->u_mf_how, sizeof flow->u_mf_how, "%s", how);
  const char *mode = vfb_scene_str(sc, "flow.mode");
  flow->mode = mode[0] == 'r'   ? VFB_FLOW_RAMP
               : mode[0] == 'p' ? VFB_FLOW_PULSED
                                : VFB_FLOW_CONSTANT;
  double k = vfb_scene_num(sc, "flow.u_over_umf");
  flow->u = k > 0 ? k * flow->u_mf : vfb_scene_num(sc, "flow.u");
  double ka = vfb_scene_num(sc, "flow.u_amp_over_umf");
  flow->u_amp = ka > 0 ? ka * flow->u_mf : vfb_scene_num(sc, "flow.u_amp");
  flow->u_start = vfb_scene_num(sc, "flow.u_start_over_umf") * flow->u_mf;
  flow->f_flow = vfb_scene_num(sc, "flow.frequency");
  flow->t_end = vfb_scene_num(sc, "run.t_end");
  return VFB_SUCCESS;
}

double vfb_flow_u(const vfb_flow *flow, double t) {
  switch (flow->mode) {
  case VFB_FLOW_CONSTANT: return flow->u;
  case VFB_FLOW_RAMP: {
    double s = flow->t_end > 0 ? t / flow->t_end : 1.0;
    s = s < 0 ? 0 : s > 1 ? 1 : s;
    return flow->u_start + (flow->u - flow->u_start) * s;
  }
  case VFB_FLOW_PULSED: {
    double u = flow->u - flow->u_amp * sin(2.0 * M_PI * flow->f_flow * t);
    return u; /* may be negative when U_amp > U_avg: gas drawn back */
  }
  }
  return flow->u;
}

void vfb_vibration_from_scene(const vfb_scene *sc, vfb_vibration *vib) {
  vib->frequency = vfb_scene_num(sc, "vibration.frequency");
  vib->amplitude = vfb_scene_num(sc, "vibration.amplitude");
}

double vfb_gravity(const vfb_vibration *vib, double t) {
  if (!(vib->amplitude > 0)) return VFB_G0_EARTH;
  double w = 2.0 * M_PI * vib->frequency;
  return VFB_G0_EARTH + w * w * vib->amplitude * sin(w * t);
}

double vfb_vibration_gamma(const vfb_vibration *vib) {
  double w = 2.0 * M_PI * vib->frequency;
  return w * w * vib->amplitude / VFB_G0_EARTH;
}
