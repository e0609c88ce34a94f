/**
 * # The dem stage's view of a scene
 */
#ifndef VFB_DEM_SCENE_H
#define VFB_DEM_SCENE_H

#include "core/output.h"
#include "core/run.h"
#include "core/scene.h"
#include "core/vtk_xml.h"
#include "dem/dem.h"

#include <stddef.h>

/* Material and contact law from [material]. */
void vfb_dem_law_from_scene(const vfb_scene *sc, vfb_dem_law *law);
/* Particles to pour: dem.particles, or bed.height x bed.eps_s_init of the box. */
long vfb_dem_particle_count(const vfb_scene *sc);
/* The particle file's path (as given, else beside the scene). */
const char *vfb_dem_particle_path(const vfb_scene *sc, char *buf, size_t n);
/* The particles a run of the scene holds: 2 for dem.setup = pair, the
 * particle file's rows for file, else vfb_dem_particle_count. */
int vfb_dem_scene_capacity(const vfb_scene *sc, long *cap);
/* vfb_dem_init for the scene: its box (domain.*), lid, material, dem.dt and
 * dem.skin, room for cap particles. */
int vfb_dem_init_for_scene(const vfb_scene *sc, vfb_dem *s, int cap);
/* The scene's initial particles (dem.setup pour, lattice, file or pair) added
 * to s (made by vfb_dem_init for the scene's box), as `vfb run` places them. */
int vfb_dem_setup_from_scene(const vfb_scene *sc, vfb_dem *s);
/* Bed height (below it 99 % of the particle volume) and the bulk solids
 * fraction between 1.5 d above the floor and 1.5 d below that height, as the
 * dem stage's summary and series.dat give them. */
void vfb_dem_bed_stats(const vfb_dem *s, double *h_bed, double *eps_bulk);
/* eps_s of the particles on cells of dx (the cell-volume method; as many
 * cells as fit the box's width, rounded, and its height, rounded up), a
 * snapshot of the series with the given title. */
int vfb_dem_write_eps_s(const vfb_dem *s, vfb_series *series, double dx, const char *title);
/* Particle snapshot k of the run folder: particles/k.vtp (or .vtk with
 * output.format = vtk-legacy), its line in index (particles/index.txt) and
 * in the collection pvd when not NULL. */
int vfb_dem_write_snapshot(const vfb_dem *s, vfb_run *run, int k, FILE *index,
                           const vfb_out_format *fmt, FILE *pvd);
/* `vfb export liggghts` and `vfb import liggghts` (src/dem/liggghts.c). */
int vfb_dem_export_main(int argc, char **argv);
int vfb_dem_import_main(int argc, char **argv);

#endif
