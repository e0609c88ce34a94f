/**
 * # tfm2d parameters from a scene
 */
#include "tfm2d/tfm2d.h"

#include "column1d/column1d.h"
#include "core/constants.h"
#include "core/status.h"

#include <math.h>
#include <string.h>

int vfb_tfm2d_params_from_scene(const vfb_scene *sc, vfb_tfm2d_params *P) {
  memset(P, 0, sizeof *P);
  P->h = vfb_scene_num(sc, "grid.dx");
  P->width = vfb_scene_num(sc, "domain.width");
  P->height = vfb_scene_num(sc, "domain.height");
  P->nx = (int)lround(P->width / P->h);
  P->nz = (int)lround(P->height / P->h);
  if (P->nx < 2 || P->nz < 4)
    VFB_ERROR(VFB_EINVAL, "tfm2d: the grid %d x %d is too small; allowed: nx >= 2, nz >= 4", P->nx,
              P->nz);
  P->rho_s = vfb_scene_num(sc, "material.rho_p");
  P->rho_g = vfb_scene_num(sc, "gas.rho_g");
  P->mu_g = vfb_scene_num(sc, "gas.mu_g");
  vfb_drag_from_scene(sc, &P->drag, &P->dragp);
  vfb_kinetic_from_scene(sc, &P->kin);
  vfb_friction_from_scene(sc, &P->friction, &P->fric);
  VFB_TRY(vfb_column1d_flow_from_scene(sc, &P->flow));
  vfb_vibration_from_scene(sc, &P->vib);
  P->bed_height = vfb_scene_num(sc, "bed.height");
  P->eps_s_init = vfb_scene_num(sc, "bed.eps_s_init");
  P->dt_max = vfb_scene_is_auto(sc, "tfm2d.dt_max") ? 1e-4 * P->h / 1e-3
                                                    : vfb_scene_num(sc, "tfm2d.dt_max");
  P->dt_min = vfb_scene_num(sc, "tfm2d.dt_min");
  P->dt_init = fmin(vfb_scene_num(sc, "tfm2d.dt_init"), P->dt_max);
  P->cfl = vfb_scene_num(sc, "tfm2d.cfl");
  P->dt_compaction = vfb_scene_num(sc, "tfm2d.dt_compaction");
  P->compaction_reject = vfb_scene_num(sc, "tfm2d.compaction_reject");
  P->outer_iterations = (int)vfb_scene_int(sc, "tfm2d.outer_iterations");
  P->newton_iterations = (int)vfb_scene_int(sc, "tfm2d.newton_iterations");
  P->mg_rtol = vfb_scene_num(sc, "tfm2d.mg_rtol");
  P->mg_rtol_inner = vfb_scene_num(sc, "tfm2d.mg_rtol_inner");
  P->newton_linear_rtol = vfb_scene_num(sc, "tfm2d.newton_linear_rtol");
  P->newton_tol = vfb_scene_num(sc, "tfm2d.newton_tol");
  P->mg_max_iter = (int)vfb_scene_int(sc, "tfm2d.mg_max_iter");
  P->mg_cycle = vfb_scene_str(sc, "tfm2d.gas_cycle")[0] == 'W' ? 2 : 1;
  P->mg_w_depth = (int)vfb_scene_int(sc, "tfm2d.gas_w_depth");
  P->outlet_total_pressure = vfb_scene_is(sc, "tfm2d.outlet_backflow", "total_pressure");
  P->mu_s_max = vfb_scene_num(sc, "tfm2d.mu_s_max");
  P->theta_max = vfb_scene_num(sc, "tfm2d.theta_max");
  P->init_noise = vfb_scene_num(sc, "tfm2d.init_noise");
  P->seed = (unsigned long)vfb_scene_int(sc, "run.seed");
  const char *lim = vfb_scene_str(sc, "tfm2d.limiter");
  P->limiter = lim[0] == 's'   ? VFB_LIMITER_SUPERBEE
               : lim[0] == 'v' ? VFB_LIMITER_VAN_LEER
                               : VFB_LIMITER_UPWIND;
  P->implicit_solids_pressure = vfb_scene_bool(sc, "tfm2d.implicit_solids_pressure");
  P->implicit_viscous = vfb_scene_bool(sc, "tfm2d.implicit_viscous");
  P->weight_per_area = vfb_bed_weight_per_area(sc);
  /* the cap's stress: eps_cap_factor bed weights, but at least
     tfm2d.eps_cap_stress_min. A shallow bed landing on the plate presses it
     with more than ten of its small weights (lesson 06's 7 mm bed, W = 94
     Pa: 11.7 W at the plate at t = 0.2256 s, where the cap of 10 W stopped
     the run with every step rejected down to dt_min; the solver holds the
     packing below a cap of 30 W or more). Deeper beds keep their cap to
     the bit (the same call). */
  double factor = vfb_scene_num(sc, "tfm2d.eps_cap_factor");
  double stress_min = vfb_scene_num(sc, "tfm2d.eps_cap_stress_min");
  double cap = factor * P->weight_per_area >= stress_min
                   ? vfb_friction_eps_s_cap(P->friction, &P->fric, P->weight_per_area, factor)
                   : vfb_friction_eps_s_cap(P->friction, &P->fric, stress_min, 1.0);
  P->theta_pde = vfb_scene_is(sc, "kinetic.theta", "pde");
  P->theta_init = vfb_scene_num(sc, "kinetic.theta_init");
  P->wall_friction = !vfb_scene_is(sc, "tfm2d.wall_friction", "none");
  P->wall_jj = vfb_scene_is(sc, "tfm2d.wall_friction", "johnson_jackson");
  P->specularity = vfb_scene_num(sc, "tfm2d.wall_specularity");
  P->e_wall = vfb_scene_num(sc, "tfm2d.wall_restitution");
  P->wall_gas_friction = P->wall_friction && vfb_scene_bool(sc, "tfm2d.wall_gas_friction");
  P->tan_phi_w = tan(vfb_scene_num(sc, "material.phi_w_deg") * M_PI / 180.0);
  P->depth = vfb_scene_num(sc, "domain.depth");
  P->wall_slip = vfb_scene_num(sc, "tfm2d.wall_slip_velocity");
  P->eps_s_cap = isfinite(cap) ? cap : P->fric.eps_s_max;
  return VFB_SUCCESS;
}
