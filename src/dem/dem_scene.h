/**
 * # The dem stage's view of a scene
 */
#ifndef VFB_DEM_SCENE_H
#define VFB_DEM_SCENE_H

#include "core/scene.h"
#include "dem/dem.h"

#include <stddef.h>

/* Material and contact law from [material]. */
void vfb_dem_law_from_scene(const vfb_scene *sc, vfb_dem_law *law);
/* Particles to pour: dem.particles, or bed.height x bed.eps_s_init of the box. */
long vfb_dem_particle_count(const vfb_scene *sc);
/* The particle file's path (as given, else beside the scene). */
const char *vfb_dem_particle_path(const vfb_scene *sc, char *buf, size_t n);

#endif
