/**
 * # VTK XML snapshots: ImageData (.vti), PolyData (.vtp), collections (.pvd)
 *
 * The default snapshot format of every stage (`output.format = vti`; the
 * legacy ASCII files of src/core/output.h stay as `output.format =
 * vtk-legacy`). One file per snapshot, VTK XML version 1.0, `byte_order` of
 * the host, `header_type="UInt64"`, every array `format="appended"` in one
 * `<AppendedData encoding="raw">` block after the XML text:
 *
 * - compressed (`output.compression = rle`, the default, or `zlib`):
 *   `compressor="vtkZLibDataCompressor"`; an array is cut into blocks of
 *   32768 bytes, each a separate zlib stream, preceded by the UInt64 header
 *   [number of blocks, block size, size of the last block if it is partial
 *   (else 0), compressed size of each block]; the blocks of a large file
 *   are compressed in parallel (OpenMP), the bytes do not depend on the
 *   number of threads. `rle` is deflate's run-length strategy (zlib's
 *   Z_RLE, level 1): on a figS5 snapshot 3 % larger than `zlib` (deflate's
 *   default strategy and level 6) at a third to a half of its time, since
 *   LZ77 finds few matches in doubles; any zlib inflate reads either;
 * - `output.compression = none`: no compressor; a UInt64 byte count, then
 *   the raw values.
 *
 * Values are Float64 (`output.precision = float64`, the default: a snapshot
 * reads back to the bit) or Float32 (`float32`: half the bytes, 7 digits).
 * The simulated time is the FieldData array `TimeValue` (Float64, always),
 * which ParaView shows as the dataset's time.
 *
 * ImageData: the cells of the nx-by-nz grid of a vfb_field2d:
 * `WholeExtent="0 nx 0 nz 0 0"`, `Origin="x0 z0 0"`, `Spacing="dx dz 1"`,
 * one CellData array per field (x fastest), the same names and layout as the
 * legacy files. PolyData (DEM particles): `Points` (the centres), one vertex
 * per particle (`Verts`: Int64 connectivity and offsets), PointData arrays.
 *
 * A collection `NAME.pvd` lists the snapshots of a series with their times
 * (`<DataSet timestep="t" part="0" file="00001.vti"/>`, the times written as
 * in index.txt, "%.9g"), so that ParaView, pyvista or meshio open the whole
 * series in one step. It is complete after every snapshot (the closing tags
 * are rewritten each time), and rebuilt from index.txt on a restart.
 */
#ifndef VFB_VTK_XML_H
#define VFB_VTK_XML_H

#include "core/output.h"

#include <stdbool.h>
#include <stdio.h>

struct vfb_scene;

/* output.compression */
enum { VFB_Z_NONE = 0, VFB_Z_RLE = 1, VFB_Z_ZLIB = 2 };

/* How a stage writes its snapshots (keys output.format, output.precision,
 * output.compression). */
typedef struct {
  bool xml;        /* true: .vti / .vtp + .pvd; false: legacy ASCII .vtk */
  bool float32;    /* Float32 instead of Float64 values */
  int compression; /* VFB_Z_RLE, VFB_Z_ZLIB, VFB_Z_NONE */
} vfb_out_format;

/* The scene's output.format, output.precision and output.compression. */
void vfb_out_format_from_scene(const struct vfb_scene *sc, vfb_out_format *fmt);

/* True when `path` ends in ".vti" (".vtp"): the readers dispatch on it. */
bool vfb_path_is_vti(const char *path);
bool vfb_path_is_vtp(const char *path);

/* Write f as DIR/NAME.vti; `title` (may be NULL) goes into an XML comment.
 * Every failed write is reported (VFB_EIO with the path and the reason). */
int vfb_vti_write(const char *path, const vfb_field2d *f, const char *title,
                  const vfb_out_format *fmt);
/* Read an ImageData file with cell arrays written by vfb_vti_write (appended
 * raw data, zlib-compressed or not, Float64 or Float32; 2D extents). Errors
 * are `FILE: what is wrong; allowed: ...`, VFB_EINVAL. Free with
 * vfb_vtk_free. */
int vfb_vti_read(const char *path, vfb_field2d *f);

/* ---- PolyData (particles) ---- */
#define VFB_VTP_MAX_ARRAYS 8
typedef struct {
  double time;
  int n;          /* points */
  double *points; /* 3 n */
  int narrays;
  char names[VFB_VTP_MAX_ARRAYS][32];
  int ncomp[VFB_VTP_MAX_ARRAYS];
  double *data[VFB_VTP_MAX_ARRAYS]; /* n ncomp each (owned by the caller when
                                       writing, by the struct after reading) */
} vfb_vtp_data;

int vfb_vtp_write(const char *path, const vfb_vtp_data *d, const vfb_out_format *fmt);
int vfb_vtp_read(const char *path, vfb_vtp_data *d);
void vfb_vtp_free(vfb_vtp_data *d);
/* Index of a point array by name, -1 if absent. */
int vfb_vtp_index(const vfb_vtp_data *d, const char *name);

/* ---- Collections ---- */
/* Open PATH (a .pvd) for writing and list the entries of the index file
 * `index_path` ("file time" lines; NULL or a missing file: none) whose file
 * names end in `ext` (".vti"). Returns the open file (its position before the
 * closing tags), NULL with the reason recorded when it cannot. */
FILE *vfb_pvd_open(const char *path, const char *index_path, const char *ext);
/* Add one entry and rewrite the closing tags; VFB_EIO when a write fails. */
int vfb_pvd_add(FILE *pvd, const char *file, double time);
/* Close; VFB_EIO when the last write fails. */
int vfb_pvd_close(FILE *pvd);

/* ---- Series (fields/NNNNN.vti + fields/index.txt + fields/fields.pvd) ---- */
/* vfb_series_open, then (fmt->xml) snapshots as .vti and the collection
 * DIR/fields.pvd (rebuilt from DIR/index.txt when appending). */
int vfb_series_open_format(vfb_series *s, const char *dir, bool append, const vfb_out_format *fmt);
/* The .vti branch of vfb_series_write. */
int vfb_series_write_xml(vfb_series *s, const vfb_field2d *f, const char *title);

#endif
