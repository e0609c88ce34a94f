/**
 * # Output: tables, gnuplot figures, VTK snapshots, progress
 *
 * ## Tables
 * Plain text that gnuplot reads as it is: `#` comment lines, then one `#`
 * line naming the columns separated by spaces, then rows of numbers.
 *
 * ## Figures
 * A figure is an editable gnuplot script `NAME.gp` (pngcairo) written beside
 * its data; `vfb_gp_open(dir, "NAME", ...)` starts it (comment, terminal,
 * output), `vfb_gnuplot(dir, "NAME.gp")` runs it in `dir`, so the script uses
 * plain relative names (`plot 'fig6g.dat' ...`). Users edit and re-run it with
 * `gnuplot NAME.gp`.
 *
 * ## Field snapshots (one format for every stage)
 * The default is VTK XML ImageData (.vti, zlib-compressed, with a fields.pvd
 * collection: src/core/vtk_xml.h, `output.format = vti`). The legacy format,
 * `output.format = vtk-legacy`, for reading by eye:
 * Legacy VTK, ASCII, `DATASET STRUCTURED_POINTS`, with the cells of an
 * nx-by-nz grid stored as CELL_DATA: `DIMENSIONS nx+1 nz+1 1`,
 * `SPACING dx dz 1`, `ORIGIN x0 z0 0`; x is horizontal (periodic where the
 * scene says), z vertical, upwards from the distributor; the second VTK axis
 * (y) is our z. Before the dimensions, a field-data block holds the time:
 *
 *     FIELD FieldData 1
 *     TIME 1 1 double
 *     0.52
 *
 * Then `CELL_DATA nx*nz` and one `SCALARS name double 1` block per field
 * (eps_s always; p_s, theta, u_s_x, u_s_z, u_g_x, u_g_z where a stage has
 * them), x fastest. ParaView opens the files directly; `fields/index.txt` lists
 * `file time` per snapshot.
 */
#ifndef VFB_OUTPUT_H
#define VFB_OUTPUT_H

#include <stdbool.h>
#include <stdio.h>

/* Open a table for writing; `columns` is "a b c", `comment` may be NULL or
 * hold several lines (each written with a leading "# "). */
FILE *vfb_table_open(const char *path, const char *comment, const char *columns);
/* A run resumed at time t: keep the comment lines and the rows of the table
 * whose time (column time_col: 0 the first, 1 the second, as in a "file time"
 * index) is <= t, count the kept rows into *kept (may be NULL), and reopen the
 * table for appending (a missing table is created). NULL if it cannot. */
FILE *vfb_table_truncate(const char *path, double t, int time_col, int *kept);

/* Open the figure script DIR/NAME.gp for NAME.png and write its preamble:
 * `comment` (a printf format; one or several lines, each written as "# ...";
 * say what the figure shows and which command wrote it), the line
 * "# edit and rerun in this folder: gnuplot NAME.gp (draws NAME.png)",
 * `set terminal pngcairo size WIDTH,HEIGHT TERM_OPTS` and
 * `set output 'NAME.png'`. `term_opts` is the rest of the terminal line, e.g.
 * "font ',11'" or "enhanced font 'Sans,12'"; NULL or "" for gnuplot's
 * defaults. The caller writes the plot commands, closes the file and runs it
 * with vfb_gnuplot(dir, "NAME.gp"). NULL (the reason recorded, see
 * vfb_last_error) when the file cannot be written. */
FILE *vfb_gp_open(const char *dir, const char *name, int width_px, int height_px,
                  const char *term_opts, const char *comment, ...)
    __attribute__((format(printf, 6, 7)));
/* Run `gnuplot script` inside `dir`; VFB_EIO when gnuplot fails or is absent. */
int vfb_gnuplot(const char *dir, const char *script);
/* True when a gnuplot with the pngcairo terminal is on PATH. */
bool vfb_gnuplot_available(void);

/* ---- VTK structured points ---- */
typedef struct {
  int nx, nz;    /* cells */
  double dx, dz; /* cell size [m] */
  double x0, z0; /* origin of the lower-left corner [m] */
  double time;   /* simulated time [s] */
  int nfields;
  char names[8][32]; /* field names */
  double *data[8];   /* nx*nz values each, x fastest (owned by the caller
                        when writing, by the struct after vfb_vtk_read) */
} vfb_field2d;

/* The characters snprintf(buf, n, "%.9g", v) writes (round to nearest, the
 * C library's default), without the C library's multi-precision conversion:
 * the nine digits are those of v 10^k in long double, where the product is
 * within 1e-10 of a unit of the last digit, so the rounding is printf's
 * wherever v 10^k is not within 1e-6 of a half-way point. There, and for
 * |v| outside [1e-19, 1e35), infinities and NaN, it calls snprintf.
 * buf holds at least VFB_G9_BYTES; returns the length (no terminating 0
 * counted). The VTK snapshots use it: a 1 mm snapshot is 256,000 numbers. */
#define VFB_G9_BYTES 24
int vfb_format_g9(char *buf, double v);
int vfb_vtk_write(const char *path, const vfb_field2d *f, const char *title);
/* Read a file written by vfb_vtk_write (or any legacy ASCII structured-points
 * file with cell scalars); a path ending in .vti is read by vfb_vti_read
 * (src/core/vtk_xml.h). Errors are `FILE:LINE: ...`, VFB_EINVAL. */
int vfb_vtk_read(const char *path, vfb_field2d *f);
void vfb_vtk_free(vfb_field2d *f);
/* Index of a field by name, -1 if absent. */
int vfb_field_index(const vfb_field2d *f, const char *name);

/* ---- Snapshot series: fields/NNNNN.vtk + fields/index.txt ----
 * vfb_series_open writes legacy files; vfb_series_open_format
 * (src/core/vtk_xml.h) the scene's output.format (.vti and fields.pvd). */
typedef struct {
  char dir[4096];
  int count;
  FILE *index;
  /* VTK XML snapshots (src/core/vtk_xml.h, vfb_series_open_format) */
  bool xml, float32;
  int compression;
  FILE *pvd; /* fields.pvd */
} vfb_series;

int vfb_series_open(vfb_series *s, const char *dir, bool append);
int vfb_series_write(vfb_series *s, const vfb_field2d *f, const char *title);
void vfb_series_close(vfb_series *s);
/* The snapshot of an index (fields/index.txt, particles/index.txt: `NAME
 * TIME` lines, `#` comments) nearest to time t: its file name into `name`,
 * its time into *t_found (the first of equally near ones). -1 when the index
 * cannot be opened, -2 when it lists no snapshot, 0 found; no message (the
 * caller says what the index is). */
int vfb_snapshot_nearest(const char *index, double t, char *name, size_t n, double *t_found);

/* ---- Progress line on a terminal ---- */
typedef struct {
  double wall0, last_print, t0, t_end;
  bool enabled;
} vfb_progress;

void vfb_progress_start(vfb_progress *p, double t0, double t_end, bool enabled);
/* Print "t = x s (p %), speed, ETA" at most 4 times a second. */
void vfb_progress_update(vfb_progress *p, double t, const char *extra);
void vfb_progress_end(vfb_progress *p);

#endif
