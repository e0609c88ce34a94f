/**
 * # Driving: oscillating gravity and the gas inflow U(t)
 *
 * Vibration is modelled as the SI does, by oscillating gravity in the plate
 * frame: g(t) = 9.81 + (2 pi f)^2 A sin(2 pi f t) (magnitude, downwards).
 * The gas enters the distributor at U(t):
 *   constant  U = u
 *   ramp      U goes linearly from u_start to u over [0, t_end]
 *   pulsed    U = U_avg - U_amp sin(2 pi f_flow t)   (SI, Fig. S6)
 * Velocities may be given as multiples of U_mf; U_mf is Wen-Yu, Ergun at
 * bed.eps_s_init, a number, or measured (auto). The closures give the first
 * three; a measured U_mf is a stage's (the column1d decreasing-U procedure):
 * the stage's parameters measure it and hand the number to
 * vfb_flow_from_scene_umf (vfb_column1d_flow_from_scene does both). The
 * closures call into no stage.
 */
#ifndef VFB_FLOW_H
#define VFB_FLOW_H

#include "core/scene.h"

typedef enum { VFB_FLOW_CONSTANT, VFB_FLOW_RAMP, VFB_FLOW_PULSED } vfb_flow_mode;

typedef struct {
  vfb_flow_mode mode;
  double u_mf;       /* [m/s] */
  double eps_s_mf;   /* packing at U_mf where measured (NAN otherwise) */
  char u_mf_how[64]; /* "wen_yu", "ergun at eps_s = 0.55", "value", "measured" */
  double u;          /* U, or U_avg when pulsed, or the ramp's end [m/s] */
  double u_start;    /* ramp start [m/s] */
  double u_amp;      /* pulsation amplitude [m/s] */
  double f_flow;     /* pulsation frequency [Hz] */
  double t_end;      /* ramp duration [s] */
} vfb_flow;

typedef struct {
  double frequency; /* [Hz] */
  double amplitude; /* [m] */
} vfb_vibration;

/* Resolve the scene's flow with the U_mf of flow.u_mf_model = wen_yu, ergun
 * or value. VFB_EINVAL with a message (auto included: a stage measures it). */
int vfb_flow_from_scene(const vfb_scene *sc, vfb_flow *flow);
/* The scene's flow at a U_mf given by the caller (eps_s_mf: its packing, NAN
 * when not measured; how: as u_mf_how says it). */
int vfb_flow_from_scene_umf(const vfb_scene *sc, double u_mf, double eps_s_mf, const char *how,
                            vfb_flow *flow);
double vfb_flow_u(const vfb_flow *flow, double t);
void vfb_vibration_from_scene(const vfb_scene *sc, vfb_vibration *vib);
/* g(t) [m/s^2]; 9.81 without vibration. */
double vfb_gravity(const vfb_vibration *vib, double t);
/* Gamma = (2 pi f)^2 A / g. */
double vfb_vibration_gamma(const vfb_vibration *vib);

#endif
