#include "closures/flow.h"

#include "closures/closures.h"
#include "core/constants.h"
#include "core/status.h"

#include <math.h>
#include <stdio.h>

int vfb_flow_from_scene(const vfb_scene *sc, vfb_flow *flow) {
  vfb_umf_params up;
  vfb_umf_from_scene(sc, &up);
  flow->eps_s_mf = NAN;
  if (vfb_scene_is(sc, "flow.u_mf_model", "wen_yu")) {
    flow->u_mf = vfb_umf_wen_yu(&up);
    snprintf(flow->u_mf_how, sizeof flow->u_mf_how, "wen_yu");
  } else if (vfb_scene_is(sc, "flow.u_mf_model", "ergun")) {
    flow->eps_s_mf = vfb_scene_num(sc, "bed.eps_s_init");
    flow->u_mf = vfb_umf_ergun(&up, flow->eps_s_mf);
    snprintf(flow->u_mf_how, sizeof flow->u_mf_how, "ergun at eps_s = %.4g", flow->eps_s_mf);
  } else if (vfb_scene_is(sc, "flow.u_mf_model", "value")) {
    flow->u_mf = vfb_scene_num(sc, "flow.u_mf_value");
    snprintf(flow->u_mf_how, sizeof flow->u_mf_how, "value");
  } else {
    VFB_TRY(vfb_umf_auto(sc, &flow->u_mf, &flow->eps_s_mf));
    snprintf(flow->u_mf_how, sizeof flow->u_mf_how, "measured");
  }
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
