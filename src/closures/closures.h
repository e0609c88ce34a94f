/**
 * # The closure library
 *
 * Pure functions of scalars in SI units: no globals, no allocation, guard
 * clauses for degenerate states with the named thresholds of core/constants.h.
 * One model per function, each with its equation and source in the header
 * comment of its definition; a dispatcher per family selects the model a
 * scene names (corrections belong in the dispatcher, never in a model).
 *
 * Families and files:
 *
 * | file                      | what                                           |
 * |---------------------------|------------------------------------------------|
 * | drag.c                    | Ergun, Wen-Yu, Gidaspow, Huilin-Gidaspow blend |
 * | radial.c                  | g0: Carnahan-Starling, Ma-Ahmadi               |
 * | kinetic.c                 | Lun et al. (1984) pressure, viscosities,       |
 * |                           | conductivity, dissipation, algebraic Theta     |
 * | friction_schaeffer.c      | Schaeffer (1987), MFiX form                    |
 * | friction_srivastava.c     | Srivastava & Sundaresan (2003), MFiX form      |
 * | friction_proposed.c       | critical-state model, SI Eq. S1                |
 * | friction.c                | Eqs. S2-S4 shared by S&S and proposed;         |
 * |                           | dispatcher; eps_s_cap                          |
 * | umf.c                     | U_mf: Wen-Yu, Ergun force balance; Ar, tau_p   |
 * | closures_scene.c          | parameter structs from a scene                 |
 *
 * Strain-rate convention (as MFiX): D = sym(grad u_s); the deviatoric
 * double-dot S:S = tr(D.D) - (tr D)^2/3 [1/s^2]; the shear rate
 * gamma_dot = sqrt(2 S:S) [1/s]. In simple shear du/dz = G: S:S = G^2/2 and
 * gamma_dot = G.
 */
#ifndef VFB_CLOSURES_H
#define VFB_CLOSURES_H

#include <math.h>
#include <stdbool.h>
#include <stdio.h>

/* x^y, by repeated squaring when y is a whole number from 0 to 64 (the
 * packing exponent n_pc = 10 of Table S3), else pow: the frictional
 * closures run in the solver's Newton loop, where libm's pow was 10 % of a
 * 4 mm two-fluid run (perf). Agrees with pow to a few ulp. (The S&S p_c keeps
 * pow: column1d's mass drift with S&S moved from 2.0e-11 to 2.2e-10 over 3 s
 * with these last-bit differences, against its test's 1e-10.) */
static inline double vfb_pow_whole(double x, double y) {
  if (y >= 0 && y <= 64 && y == (double)(int)y) {
    unsigned k = (unsigned)y;
    double r = 1.0, b = x;
    while (k) {
      if (k & 1u) r *= b;
      b *= b;
      k >>= 1;
    }
    return r;
  }
  return pow(x, y);
}

/* ---------------------------------------------------------------- drag */
typedef enum { VFB_DRAG_GIDASPOW, VFB_DRAG_GIDASPOW_BLEND } vfb_drag_model;

typedef struct {
  double d_p;   /* particle diameter [m] */
  double rho_g; /* gas density [kg/m^3] */
  double mu_g;  /* gas viscosity [Pa s] */
} vfb_drag_params;

/* Interphase momentum-exchange coefficient beta [kg/(m^3 s)]; the force on
 * the solids per unit volume is beta (u_g - u_s). `slip` = |u_g - u_s| [m/s]. */
double vfb_drag_ergun(const vfb_drag_params *p, double eps_g, double slip);
double vfb_drag_wen_yu(const vfb_drag_params *p, double eps_g, double slip);
double vfb_drag_gidaspow(const vfb_drag_params *p, double eps_g, double slip);
double vfb_drag_gidaspow_blend(const vfb_drag_params *p, double eps_g, double slip);
double vfb_drag_beta(vfb_drag_model model, const vfb_drag_params *p, double eps_g, double slip);
/* beta of n (eps_g, slip) pairs at once (the two-fluid solver's rows of
 * faces and cells): vfb_drag_beta's formulas; for Gidaspow without branches
 * and with Wen-Yu's two powers through libmvec (core/vmath.h: each within 1
 * ulp of pow), other models value by value. */
void vfb_drag_beta_n(vfb_drag_model model, const vfb_drag_params *p, int n, const double *eps_g,
                     const double *slip, double *beta);
/* Blend weight phi_gs of Huilin-Gidaspow (0: Ergun, 1: Wen-Yu). */
double vfb_drag_blend_weight(double eps_g);

/* ---------------------------------------------------- radial distribution */
typedef enum { VFB_RDF_CARNAHAN_STARLING, VFB_RDF_MA_AHMADI } vfb_rdf_model;
double vfb_g0_carnahan_starling(double eps_s);
double vfb_dg0_carnahan_starling(double eps_s);
double vfb_g0_ma_ahmadi(double eps_s);
double vfb_g0(vfb_rdf_model model, double eps_s);

/* ------------------------------------------------------- kinetic theory */
typedef struct {
  double d_p;   /* [m] */
  double rho_s; /* [kg/m^3] */
  double e;     /* restitution coefficient [-] */
  vfb_rdf_model rdf;
} vfb_kinetic_params;

double vfb_lun_pressure(const vfb_kinetic_params *p, double eps_s, double theta);
double vfb_lun_dpressure_deps(const vfb_kinetic_params *p, double eps_s, double theta);
/* both at once (the same numbers): returns p_kin, *dp_deps its slope */
double vfb_lun_pressure_slope(const vfb_kinetic_params *p, double eps_s, double theta,
                              double *dp_deps);
/* Shear viscosity mu_kin [Pa s]; beta: drag coefficient (0 for none). */
double vfb_lun_shear_viscosity(const vfb_kinetic_params *p, double eps_s, double theta,
                               double beta);
/* Bulk viscosity eta mu_b = (4/3)(1+e) rho_s d_p eps_s^2 g0 sqrt(Theta/pi) [Pa s]. */
double vfb_lun_bulk_viscosity(const vfb_kinetic_params *p, double eps_s, double theta);
/* Granular conductivity k_s [kg/(m s)]. */
double vfb_lun_conductivity(const vfb_kinetic_params *p, double eps_s, double theta, double beta);
/* Collisional dissipation gamma [W/m^3]. */
double vfb_lun_dissipation(const vfb_kinetic_params *p, double eps_s, double theta);
/* Local-equilibrium (algebraic) Theta [m^2/s^2] from tr D and tr(D.D). */
double vfb_theta_algebraic(const vfb_kinetic_params *p, double eps_s, double tr_d, double tr_d2);

/* ------------------------------------------------------ frictional stress */
typedef enum {
  VFB_FRICTION_NONE,
  VFB_FRICTION_SCHAEFFER,
  VFB_FRICTION_SRIVASTAVA,
  VFB_FRICTION_PROPOSED
} vfb_friction_model;

typedef struct {
  double eps_s_max;          /* eps_s,max [-] (Table S3: 0.63) */
  double eps_s_minf;         /* eps_s,minf [-] (0.5) */
  double a_pc;               /* A_pc [Pa] (1e24) */
  double n_pc;               /* n_pc [-] (10) */
  double delta;              /* delta [-] (0.01) */
  double fr;                 /* S&S Fr [Pa] (0.05) */
  double r, s;               /* S&S exponents [-] (2, 5) */
  double n_compaction;       /* n for div u_s < 0 [-] (1.03) */
  double phi;                /* angle of internal friction [rad] */
  double t1_sharpness;       /* k of t1 = (2/pi) atan(k (eps_s - eps_s,minf)) [-] (1e4) */
  double mu_max;             /* Schaeffer viscosity cap [Pa s] (100) */
  double zeta_min;           /* floor of zeta = sqrt(S:S + Theta/d_p^2) [1/s] */
  double d_p;                /* [m] */
  double rho_p;              /* [kg/m^3] */
  bool schaeffer_onset_minf; /* Schaeffer starts at eps_s,minf (OpenFOAM), not eps_s,max */
} vfb_friction_params;

typedef struct {
  double p_f;       /* frictional pressure [Pa] */
  double mu_f;      /* frictional shear viscosity [Pa s] */
  double dp_f_deps; /* d p_f / d eps_s at fixed strain [Pa] */
  double p_c;       /* critical pressure p_c (S&S, proposed) or P* (Schaeffer) [Pa] */
} vfb_friction_out;

/* The local strain state a frictional model sees. */
typedef struct {
  double sds;     /* S:S, deviatoric [1/s^2] */
  double div_u_s; /* tr D [1/s] */
  double theta;   /* granular temperature [m^2/s^2] */
} vfb_strain;

/* Packing pressures and their slopes d/deps_s (written to *dp if non-NULL). */
double vfb_p_star_schaeffer(const vfb_friction_params *p, double eps_s, double *dp);
double vfb_p_c_srivastava(const vfb_friction_params *p, double eps_s, double *dp);
double vfb_p_c_proposed(const vfb_friction_params *p, double eps_s, double gamma_dot, double *dp);
/* the same for n cells (arrays; dp required), the arctangents through
 * libmvec (core/vmath.h: within 1 ulp of atan): the two-fluid solver's rows */
void vfb_p_c_proposed_n(const vfb_friction_params *p, int n, const double *eps_s,
                        const double *gamma_dot, double *pc, double *dp);
/* Eqs. S2-S4: p_f, mu_f from p_c and the strain state (S&S and proposed). */
vfb_friction_out vfb_friction_critical_state(const vfb_friction_params *p, double p_c, double dp_c,
                                             const vfb_strain *st);
/* The same in two parts, for a solver that evaluates p_f at many packings
 * of one strain state (a Newton on eps_s): the strain part of Eqs. S2-S4
 * (zeta, n, X and p_f/p_c = X^(n-1), capped), then p_f, mu_f, dp_f/deps_s
 * from p_c with it; the two together give exactly vfb_friction_critical_state. */
typedef struct {
  double zeta;    /* sqrt(S:S + Theta/d_p^2), floored at zeta_min [1/s] */
  double n;       /* exponent of Eq. S3 [-] */
  double x;       /* X of Eq. S2 (< 0: strong dilation, no friction) [-] */
  double ratio;   /* p_f / p_c [-] */
  double sin_phi; /* sin of the angle of internal friction [-] */
  bool capped;    /* ratio at its cap (n/(n-1))^(n-1): mu_f = 0 */
} vfb_cs_strain;
vfb_cs_strain vfb_critical_state_strain(const vfb_friction_params *p, const vfb_strain *st);
/* The strain part of n cells (arrays of S:S, div u_s, Theta), the powers
 * X^(n-1) through libmvec (core/vmath.h: each within 1 ulp of pow): the
 * two-fluid solver's rows. */
void vfb_critical_state_strain_n(const vfb_friction_params *p, int n, const double *sds,
                                 const double *div_u_s, const double *theta, vfb_cs_strain *out);
vfb_friction_out vfb_friction_critical_state_at(double p_c, double dp_c, const vfb_cs_strain *c);
/* p_c (S&S: packing only; proposed: packing and gamma_dot = sqrt(2 S:S)) of
 * a critical-state model, and its slope in *dp; 0 for the other models. */
double vfb_critical_pressure(vfb_friction_model model, const vfb_friction_params *p, double eps_s,
                             double gamma_dot, double *dp);
/* The three models. */
vfb_friction_out vfb_friction_schaeffer(const vfb_friction_params *p, double eps_s,
                                        const vfb_strain *st);
vfb_friction_out vfb_friction_srivastava(const vfb_friction_params *p, double eps_s,
                                         const vfb_strain *st);
vfb_friction_out vfb_friction_proposed(const vfb_friction_params *p, double eps_s,
                                       const vfb_strain *st);
/* Dispatcher. */
vfb_friction_out vfb_friction(vfb_friction_model model, const vfb_friction_params *p, double eps_s,
                              const vfb_strain *st);
const char *vfb_friction_name(vfb_friction_model model);
/* eps_cap: the packing at which p_f of a bed at rest (no strain, Theta = 0)
 * reaches `factor` times `weight_per_area` [Pa]; NAN for the model none. */
double vfb_friction_eps_s_cap(vfb_friction_model model, const vfb_friction_params *p,
                              double weight_per_area, double factor);

/* ------------------------------------------------- minimum fluidization */
typedef struct {
  double d_p, rho_p, rho_g, mu_g; /* [m], [kg/m^3], [kg/m^3], [Pa s] */
  double g;                       /* gravity [m/s^2] */
} vfb_umf_params;

/* Archimedes number Ar = rho_g (rho_p - rho_g) g d_p^3 / mu_g^2 [-]. */
double vfb_archimedes(const vfb_umf_params *p);
double vfb_umf_wen_yu(const vfb_umf_params *p);
double vfb_umf_ergun(const vfb_umf_params *p, double eps_s_mf);
/* Stokes relaxation time tau_p = rho_p d_p^2 / (18 mu_g) [s]. */
double vfb_particle_relaxation_time(const vfb_umf_params *p);
/* Terminal velocity from the Wen-Yu single-particle drag at eps_g = 1 [m/s]. */
double vfb_terminal_velocity(const vfb_umf_params *p);

/* -------------------------------------------------- from a scene */
struct vfb_scene;
void vfb_drag_from_scene(const struct vfb_scene *sc, vfb_drag_model *model, vfb_drag_params *p);
void vfb_kinetic_from_scene(const struct vfb_scene *sc, vfb_kinetic_params *p);
void vfb_friction_from_scene(const struct vfb_scene *sc, vfb_friction_model *model,
                             vfb_friction_params *p);
void vfb_umf_from_scene(const struct vfb_scene *sc, vfb_umf_params *p);
/* Bed weight per area, buoyancy included: (rho_p - rho_g) eps_s g H [Pa]. */
double vfb_bed_weight_per_area(const struct vfb_scene *sc);
/* `vfb check`, "derived numbers:": Ar, U_mf (Wen-Yu, Ergun, the one used),
 * tau_p, the terminal velocity, Gamma, the bed weight, eps_s_cap. */
void vfb_closures_print_derived(const struct vfb_scene *sc, FILE *f);
/* `vfb check`, "physics switched on:": the stage, vibration, gas flow, the
 * frictional model, Theta, the drag. */
void vfb_closures_print_switches(const struct vfb_scene *sc, FILE *f);

#endif
