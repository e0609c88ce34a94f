/**
 * # Bubble statistics as the experiments measure them
 *
 * The paper (SI, "Experiments") films the bed at 50 frames per second and, for
 * every frame, measures the number-averaged bubble diameter D_b, the rise
 * velocity u_b, the horizontal and vertical bubble distances lambda_H and
 * lambda_V, and the correlation coefficient between the frame and the frame
 * one pattern period later; frames are grouped into segments of 1000, each
 * quantity is averaged within a segment, and the result is the mean and the
 * standard deviation of the segment averages. This module measures a
 * simulation (eps_s snapshots) or a folder of camera frames in the same way.
 *
 * ## Data layout
 * A frame is an nx-by-nz grid of cells, x fastest, row j = 0 at the bottom
 * (z upwards, as in the VTK snapshots; PNG rows are flipped on reading).
 * `gas[i + nx*j]` is the "bubble-ness" of a cell: eps_g = 1 - eps_s for a
 * simulation, the normalized intensity (light bubbles) or one minus it (dark
 * bubbles) for a camera frame. A cell is gas where gas > threshold.
 *
 * ## Definitions (each one an option of vfb_bubble_opts)
 * - Bubble: a connected set of gas cells (8- or 4-connected, wrapping across x
 *   when periodic), of equivalent diameter at least `min_diameter` (and at
 *   least `min_area` cells when that is set), below the bed surface, not
 *   spanning every column (such a region is a band, a slug, counted apart). The
 *   surface is found column by column: scanning a column from the top down,
 *   the gas cells met before the first dense cell are freeboard, not bubble
 *   (a bubble that has opened into the freeboard is freeboard too).
 * - Void weight of a cell: w = (g - g_e) / (1 - g_e) clipped to [0, 1], g_e
 *   the emulsion level (the median gas value of the dense cells below the
 *   surface): the fraction of the cell that an empty void of the same excess
 *   gas would fill. Area averaging onto coarser cells keeps the sum of w, so
 *   a bubble's area A = dx dz sum w over its cells and the ring of dense cells
 *   around it (its smeared edge) is the same on every grid; its centroid and
 *   second moments are w-weighted too (each cell with its own moment
 *   dx^2/12, dz^2/12).
 * - D_b = sqrt(4 A / pi); number-averaged per frame, sd_D_b the standard
 *   deviation over the bubbles of the frame.
 * - Elongation sqrt(I_max / I_min) of the second moments; a bubble is compact
 *   when it is at most VFB_COMPACT_ELONGATION.
 * - u_b: rise speed (dz/dt) of the centroid between a frame and the next, for
 *   bubbles matched by mutual nearest neighbours within a largest jump; a
 *   bubble claimed by two (a split or a coalescence) ends its track.
 * - lambda_H: for each bubble, the horizontal distance (periodic where x is)
 *   to the nearest other bubble whose centroid height is within one diameter
 *   (D of the bubble itself) of its own; number-averaged over the bubbles
 *   that have one.
 * - lambda_V: for each bubble, the vertical distance to the nearest (in the
 *   plane) bubble centroid more than one diameter higher; number-averaged.
 * - r: Pearson coefficient of the bubble maps (binary: 1 inside a counted
 *   bubble, else 0; or grayscale: the gas value) of frame k and frame k+lag
 *   over the bed region; lag = two vibration periods by default (a
 *   triangular pattern repeats every second period), r_1t at one period.
 * - Structure: the same correlations of the maps of compact bubbles only
 *   (r2c, r1c), the lattice index r2c - r1c, and the fraction of the void
 *   area (bubbles and bands) in compact bubbles; vfb_structure_classify
 *   names the pattern by the frozen bounds below.
 * - Surface roughness: the sd across the columns of the bed surface height
 *   (the column-by-column surface, refined within its cells by the solids
 *   they hold).
 */
#ifndef VFB_ANALYSIS_BUBBLES_H
#define VFB_ANALYSIS_BUBBLES_H

#include "core/summary.h"

#include <stdbool.h>
#include <stddef.h>

/* One frame of "gas" values on a regular grid. */
typedef struct {
  int nx, nz;    /* cells (pixels) */
  double dx, dz; /* cell size [m] */
  double x0, z0; /* lower-left corner [m] */
  double time;   /* [s] */
  double *gas;   /* nx*nz values, x fastest, j = 0 at the bottom (owned) */
} vfb_frame;

/* The region of a frame that is analysed, in cells: [i0, i1) x [j0, j1). */
typedef struct {
  int i0, i1, j0, j1;
} vfb_region;

/* The frozen definitions (src/analysis/README.md, "How the definitions were
 * chosen"): fixed on synthetic beds sampled at 4, 2 and 1 mm, never on a
 * model's run. */
#define VFB_GAS_THRESHOLD           0.55 /* gas where eps_g > this */
#define VFB_MIN_DIAMETER            3e-3 /* smallest bubble, equivalent diameter [m] */
#define VFB_COMPACT_ELONGATION      2.0  /* compact: sqrt(I_max / I_min) <= this */
#define VFB_LAYERS_COMPACT_FRACTION 0.5  /* layers: compact void fraction below */
#define VFB_STRUCTURED_R            0.4  /* a pattern repeats: r >= this */
#define VFB_LATTICE_INDEX           0.3  /* lattice: r2c - r1c >= this */

typedef struct {
  double threshold;    /* gas where value > threshold (eps_g: VFB_GAS_THRESHOLD) [-] */
  int connectivity;    /* 8 or 4 */
  double min_diameter; /* smallest bubble, equivalent diameter [m] (VFB_MIN_DIAMETER) */
  double min_area;     /* and at least this many gas cells (0: no bound) */
  bool periodic_x;     /* components and distances wrap across x */
  bool find_surface;   /* exclude the freeboard (column-by-column surface) */
  bool region_set;     /* analyse `region` only (else the whole frame) */
  double region[4];    /* x_min, x_max, z_min, z_max [m]: the cells whose
                           centres lie inside; x wraps only when it spans
                           every column */
  bool grayscale_map;  /* correlate the gas values instead of binary maps */
  int lag;             /* frames in one pattern period (0: unknown) */
  int lag_1t;          /* frames in one vibration period (0: unknown) */
  int segment;         /* frames per segment (1000) */
  double max_jump;     /* largest centroid jump between frames [m]; <= 0: the
                           bubble's own diameter */
} vfb_bubble_opts;

/* The defaults above (lag and lag_1t 0). */
void vfb_bubble_opts_default(vfb_bubble_opts *o);

/* One detected bubble. */
typedef struct {
  double x, z;       /* centroid [m] (x in [x0, x0 + nx dx) when periodic) */
  double area;       /* [m^2] */
  double d_eq;       /* sqrt(4 area / pi) [m] */
  int ncells;        /* gas cells */
  int label;         /* index into the label map (1-based) */
  int track;         /* track id (-1 until tracked) */
  double u_rise;     /* dz/dt to the matched bubble of the next frame [m/s], NAN */
  double elongation; /* sqrt(I_max / I_min) of the w-weighted second moments */
} vfb_bubble;

typedef struct {
  int n, cap;
  vfb_bubble *b;
  int bands;         /* gas regions across the whole width (slugs), not bubbles */
  double band_area;  /* their void area [m^2] (w-weighted) */
  double emulsion;   /* the emulsion gas level g_e of the frame */
  double surface_sd; /* sd across x of the bed surface height [m] (NAN: none) */
} vfb_bubble_list;

void vfb_bubble_list_free(vfb_bubble_list *l);

/* Detection workspace: the label map of the last frame (0 = not a bubble,
 * k >= 1 = bubble k-1 of the list), the mask, the surface. */
typedef struct {
  int nx, nz;
  int *label;  /* nx*nz */
  int *parent; /* union-find forest */
  unsigned char *mask;
  int *surface; /* per column: first freeboard row (nz: none) */
  double *vals; /* scratch: nx*nz values */
} vfb_bubble_work;

void vfb_bubble_work_free(vfb_bubble_work *w);

/* The cells of the bed region of `f` (the whole frame without a region);
 * VFB_EINVAL when the region holds no cell. */
int vfb_bubble_region(const vfb_frame *f, const vfb_bubble_opts *o, vfb_region *rg);
/* Detect the bubbles of `f`; `out` is overwritten. */
int vfb_bubbles_detect(const vfb_frame *f, const vfb_bubble_opts *o, vfb_bubble_work *w,
                       vfb_bubble_list *out);

/* Number-averaged diameter and its sd over a list (NAN when empty; sd NAN
 * with fewer than two bubbles). */
void vfb_bubbles_diameter(const vfb_bubble_list *l, double *d_mean, double *d_sd);
/* lambda_H and lambda_V of a frame (NAN when no bubble has a partner). */
void vfb_bubbles_spacing(const vfb_bubble_list *l, double width, bool periodic_x, double *lambda_h,
                         double *lambda_v);
/* Match `prev` to `next` (mutual nearest, within max_jump, one-to-one); sets
 * prev->b[i].u_rise and propagates track ids (new ids from *next_track).
 * Returns the number of matches. */
int vfb_bubbles_track(vfb_bubble_list *prev, vfb_bubble_list *next, double dt, double width,
                      bool periodic_x, double max_jump, int *next_track);
/* Pearson coefficient of two maps of n values (NAN when either is constant). */
double vfb_map_correlation(const double *a, const double *b, size_t n);
/* Elongation sqrt(I_max / I_min) of a second-moment tensor (1: round). */
double vfb_elongation(double ixx, double izz, double ixz);

/* ---- The whole analysis of a sequence of frames ---- */

/* A source of frames: a run folder's snapshots or a folder of PNGs. */
typedef struct vfb_frame_source vfb_frame_source;

/* fields/index.txt of RUN_DIR (falls back to fields/ *.vtk sorted). */
int vfb_source_open_run(const char *run_dir, vfb_frame_source **out);
/* DIR/ *.png sorted by name; time = k / fps; pixel size px [m]; bubbles light
 * or dark; intensity normalized by the bit depth's full scale. */
int vfb_source_open_png(const char *dir, double fps, double px, bool bubble_light,
                        vfb_frame_source **out);
int vfb_source_count(const vfb_frame_source *s);
/* Read frame k into f (f->gas reallocated). Errors: `FILE: ...`, VFB_EINVAL. */
int vfb_source_read(vfb_frame_source *s, int k, vfb_frame *f);
const char *vfb_source_name(const vfb_frame_source *s, int k);
/* Time of frame k from the index (or k / fps), NAN when only the file says. */
double vfb_source_time(const vfb_frame_source *s, int k);
void vfb_source_close(vfb_frame_source *s);
/* Drop the frames before time t0 [s] (the start-up transient); returns how many. */
int vfb_source_skip_before(vfb_frame_source *s, double t0);
void vfb_frame_free(vfb_frame *f);

/* Per-frame statistics (NAN where missing). */
typedef struct {
  double time;
  int count, bands;
  double d_b, sd_d_b, u_b, lambda_h, lambda_v, r, r_1t;
} vfb_frame_stats;

/* Per-frame structure and surface (NAN where missing). */
typedef struct {
  double r_c, r_1t_c;      /* correlations of the compact-bubble maps at lag, lag_1t */
  double compact_fraction; /* void area in compact bubbles / all void area */
  double surface_sd;       /* sd across x of the bed surface height [m] */
} vfb_frame_structure;

/* Mean and sd over the segments of one quantity. */
typedef struct {
  double mean, sd;
} vfb_seg_stat;

typedef struct {
  int frames, segments;
  vfb_seg_stat d_b, sd_d_b, rel_sd_d_b, u_b, lambda_h, lambda_v, r, r_1t, count, bands;
  vfb_seg_stat r_c, r_1t_c, lattice_index, compact_fraction, surface_sd;
  int any_bubble, any_compact, any_void; /* frames with a bubble, a compact one, any void */
} vfb_bubble_summary;

/* The pattern named by the frozen bounds: "none" (no void in any frame, or
 * the compact correlations unknown), "layers" (compact_fraction below
 * VFB_LAYERS_COMPACT_FRACTION), "lattice" (r2c >= VFB_STRUCTURED_R and
 * r2c - r1c >= VFB_LATTICE_INDEX), "columns" (r2c and r1c >= VFB_STRUCTURED_R,
 * r2c - r1c below VFB_LATTICE_INDEX), else "irregular". */
const char *vfb_structure_classify(const vfb_bubble_summary *s);

/* Segment statistics of `n` frames (segments of o->segment frames; fewer
 * frames than that: one segment); the structure fields NAN. */
void vfb_bubble_summarize(const vfb_frame_stats *st, int n, int segment, vfb_bubble_summary *sum);
/* Then the structure fields from the same frames' structure values. */
void vfb_structure_summarize(const vfb_frame_structure *x, int n, int segment,
                             vfb_bubble_summary *sum);

typedef struct {
  const char *out_dir;     /* where bubbles.dat, tracks.dat, bubbles.md, the figure go */
  const char *summary;     /* summary.txt to update (keys added or replaced) */
  int figure_frame;        /* frame drawn in bubbles_frame.png (-1: the middle one) */
  bool figure;             /* write the figure (needs gnuplot) */
  double frequency;        /* vibration frequency for the table [Hz] (NAN: unknown) */
  const char *source_desc; /* one line for the headers */
} vfb_analysis_output;

/* Read every frame, measure, write the outputs. On bad input (a frame that
 * cannot be read, frames of different sizes) nothing is written and
 * VFB_EINVAL returned. */
int vfb_analyze(vfb_frame_source *src, const vfb_bubble_opts *o, const vfb_analysis_output *out,
                vfb_bubble_summary *sum);

/* The keys of summary.txt are added with vfb_summary_update (src/core/summary.h). */

/* ---- Synthetic beds (tests, lesson, figure) ---- */
typedef enum {
  VFB_PATTERN_LATTICE, /* rows alternate by lambda_H / 2 each period (repeat: 2T) */
  VFB_PATTERN_COLUMNS, /* every row at the same x (repeat: T) */
  VFB_PATTERN_LAYERS,  /* alternating rows of flat lens-shaped voids (repeat: 2T) */
  VFB_PATTERN_RANDOM   /* the lattice's bubbles placed at random each period */
} vfb_pattern;

typedef struct {
  int nx, nz;        /* cells */
  double dx;         /* cell size [m] (square cells) */
  double bed_height; /* z of the bed surface [m]; above it eps_s = 0 */
  double eps_s_bed;  /* solids fraction of the emulsion */
  double diameter;   /* bubble diameter [m] */
  double lambda_h;   /* horizontal spacing in a row [m] */
  double u_rise;     /* rise speed [m/s] */
  double frequency;  /* one row released per period [Hz] */
  double z_release;  /* height where rows appear [m] */
  double z_vanish;   /* height where bubbles are removed [m] */
  double fps;        /* frames per second */
  vfb_pattern pattern;
  unsigned long seed;
  /* Layers: rows of layer_per_row elliptic lenses of width layer_width and
   * height layer_width / layer_aspect, alternating by half their spacing. */
  double layer_width;  /* [m] */
  double layer_aspect; /* width / height */
  int layer_per_row;
  /* Profile and sampling (the defaults: sharp voids of eps_s 0, each cell
   * the value at its centre). */
  double eps_s_void;        /* solids fraction inside a void */
  double edge;              /* width of the smooth edge (cosine ramp) [m]; 0: sharp */
  int subsamples;           /* each cell the mean of subsamples^2 point values (1: centre) */
  double surface_amplitude; /* bed surface z = bed_height + A sin(2 pi x / L) [m] */
} vfb_synthetic_bed;

void vfb_synthetic_default(vfb_synthetic_bed *s);
/* The bed of the grid study: 100 x 120 mm in cells of dx (a divisor of
 * 100 mm), D = 6 mm, lambda_H = 100/6 mm, u = 0.1 m/s (lambda_V = 20 mm at
 * 5 Hz), voids of eps_s 0.05 in an emulsion of 0.58 with a 1 mm cosine edge,
 * each cell the mean of point values at most 0.125 mm apart. */
void vfb_synthetic_grid(vfb_synthetic_bed *s, double dx, vfb_pattern pattern);
const char *vfb_pattern_name(vfb_pattern p);
/* eps_s of the synthetic bed at time t into eps_s[nx*nz] (x fastest). */
void vfb_synthetic_eps_s(const vfb_synthetic_bed *s, double t, double *eps_s);
/* Write `frames` snapshots into RUN_DIR/fields (vfb_series) and a minimal
 * scene.resolved and summary.txt. */
int vfb_synthetic_run(const vfb_synthetic_bed *s, int frames, const char *run_dir);

#endif
