/**
 * # Particle files: CSV in and out, VTK polydata snapshots
 *
 * CSV: a header line naming the columns `x y z vx vy vz d` (SI units),
 * separated by commas or blanks, then one particle a line; `#` lines are
 * comments. The run folder's `particles.csv` (the final state) reads back, so
 * a settled packing can be reused with `dem.insert = file`.
 *
 * VTK: legacy ASCII `DATASET POLYDATA` with one vertex per particle and
 * POINT_DATA `velocity` (vector), `radius`, `force_over_weight` (the sum of
 * the contact-force magnitudes on the particle over its weight m g), and a
 * TIME field, so that ParaView shows the force chains of SI Fig. S3 with a
 * Glyph filter scaled by radius. The same arrays as VTK XML polydata (.vtp,
 * the default output.format) in full precision, compressed.
 */
#include "dem/dem.h"

#include "core/status.h"
#include "core/vtk_xml.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

int vfb_dem_read_csv(const char *path, double **rows, int *n) {
  /* regular files only: a FIFO would block the open, /dev/zero never end */
  int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    VFB_ERROR(VFB_EINVAL, "%s: cannot open particle file: %s; allowed: a readable CSV file", path,
              strerror(errno));
  struct stat sb;
  if (fstat(fd, &sb) != 0 || !S_ISREG(sb.st_mode)) {
    close(fd);
    VFB_ERROR(VFB_EINVAL, "%s: the particle file is not a regular file; allowed: a CSV file", path);
  }
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  FILE *f = fdopen(fd, "r");
  if (!f) {
    close(fd);
    VFB_ERROR(VFB_ENOMEM, "dem: out of memory reading %s", path);
  }
  char line[1024];
  int cap = 1024, cnt = 0, lineno = 0, header = 0;
  double *buf = malloc((size_t)cap * 7 * sizeof(double));
  if (!buf) {
    fclose(f);
    VFB_ERROR(VFB_ENOMEM, "dem: out of memory reading %s", path);
  }
  while (fgets(line, sizeof line, f)) {
    lineno++;
    char *p = line;
    while (*p == ' ' || *p == '\t') p++;
    if (*p == '#' || *p == '\n' || *p == '\r' || *p == 0) continue;
    for (char *q = p; *q; q++)
      if (*q == ',') *q = ' ';
    if (!header) {
      char c[7][16];
      if (sscanf(p, "%15s %15s %15s %15s %15s %15s %15s", c[0], c[1], c[2], c[3], c[4], c[5],
                 c[6]) != 7 ||
          strcmp(c[0], "x") || strcmp(c[1], "y") || strcmp(c[2], "z") || strcmp(c[3], "vx") ||
          strcmp(c[4], "vy") || strcmp(c[5], "vz") || strcmp(c[6], "d")) {
        free(buf);
        fclose(f);
        VFB_ERROR(VFB_EINVAL,
                  "%s:%d: the header is not 'x y z vx vy vz d'; allowed: that header "
                  "line (commas or blanks)",
                  path, lineno);
      }
      header = 1;
      continue;
    }
    if (cnt == cap) {
      cap *= 2;
      double *nb = realloc(buf, (size_t)cap * 7 * sizeof(double));
      if (!nb) {
        free(buf);
        fclose(f);
        VFB_ERROR(VFB_ENOMEM, "dem: out of memory reading %s", path);
      }
      buf = nb;
    }
    double *r = buf + 7 * (size_t)cnt;
    char tail[8] = "";
    int got = sscanf(p, "%lf %lf %lf %lf %lf %lf %lf %7s", r, r + 1, r + 2, r + 3, r + 4, r + 5,
                     r + 6, tail);
    if (got != 7 || !(r[6] > 0) || !isfinite(r[0] + r[1] + r[2] + r[3] + r[4] + r[5] + r[6])) {
      free(buf);
      fclose(f);
      VFB_ERROR(VFB_EINVAL,
                "%s:%d: expected 7 finite numbers x y z vx vy vz d with d > 0; "
                "allowed: one particle per line",
                path, lineno);
    }
    cnt++;
  }
  fclose(f);
  if (!header) {
    free(buf);
    VFB_ERROR(VFB_EINVAL, "%s: no header line; allowed: 'x y z vx vy vz d'", path);
  }
  *rows = buf;
  *n = cnt;
  return VFB_SUCCESS;
}

int vfb_dem_write_csv(const vfb_dem *s, const char *path) {
  FILE *f = fopen(path, "w");
  if (!f) VFB_ERROR(VFB_EIO, "%s: cannot write: %s", path, strerror(errno));
  /* in the original order (the engine may have sorted the particles by cell) */
  int *at = malloc((size_t)s->n * sizeof(int) + 1);
  if (!at) {
    fclose(f);
    VFB_ERROR(VFB_ENOMEM, "%s: out of memory", path);
  }
  bool perm = true;
  for (int i = 0; i < s->n; i++) at[i] = -1;
  for (int i = 0; i < s->n; i++) {
    if (s->id[i] < 0 || s->id[i] >= s->n || at[s->id[i]] >= 0) perm = false;
    if (perm) at[s->id[i]] = i;
  }
  if (!perm)
    for (int i = 0; i < s->n; i++) at[i] = i;
  fprintf(f, "# vfb dem particles at t = %.9g s (SI units)\nx,y,z,vx,vy,vz,d\n", s->time);
  for (int k = 0; k < s->n; k++) {
    int i = at[k];
    const double *x = s->x + 3 * i, *v = s->v + 3 * i;
    fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", x[0], x[1], x[2], v[0], v[1], v[2],
            2 * s->r[i]);
  }
  free(at);
  if (fclose(f)) VFB_ERROR(VFB_EIO, "%s: write failed", path);
  return VFB_SUCCESS;
}

int vfb_dem_write_vtk(const vfb_dem *s, const char *path) {
  FILE *f = fopen(path, "w");
  if (!f) VFB_ERROR(VFB_EIO, "%s: cannot write: %s", path, strerror(errno));
  fprintf(f, "# vtk DataFile Version 3.0\nvfb dem particles\nASCII\nDATASET POLYDATA\n");
  fprintf(f, "FIELD FieldData 1\nTIME 1 1 double\n%.9g\n", s->time);
  fprintf(f, "POINTS %d double\n", s->n);
  for (int i = 0; i < s->n; i++)
    fprintf(f, "%.7g %.7g %.7g\n", s->x[3 * i], s->x[3 * i + 1], s->x[3 * i + 2]);
  fprintf(f, "VERTICES %d %d\n", s->n, 2 * s->n);
  for (int i = 0; i < s->n; i++) fprintf(f, "1 %d\n", i);
  fprintf(f, "POINT_DATA %d\nVECTORS velocity double\n", s->n);
  for (int i = 0; i < s->n; i++)
    fprintf(f, "%.6g %.6g %.6g\n", s->v[3 * i], s->v[3 * i + 1], s->v[3 * i + 2]);
  fprintf(f, "SCALARS radius double 1\nLOOKUP_TABLE default\n");
  for (int i = 0; i < s->n; i++) fprintf(f, "%.6g\n", s->r[i]);
  fprintf(f, "SCALARS force_over_weight double 1\nLOOKUP_TABLE default\n");
  double g = s->g > 0 ? s->g : 9.81;
  for (int i = 0; i < s->n; i++) fprintf(f, "%.5g\n", s->fc_sum[i] / (s->m[i] * g));
  if (fclose(f)) VFB_ERROR(VFB_EIO, "%s: write failed", path);
  return VFB_SUCCESS;
}

int vfb_dem_write_vtp(const vfb_dem *s, const char *path, const vfb_out_format *fmt) {
  size_t n = (size_t)s->n;
  double *fow = malloc(n * sizeof *fow + 1);
  if (!fow) VFB_ERROR(VFB_ENOMEM, "%s: out of memory", path);
  double g = s->g > 0 ? s->g : 9.81;
  for (size_t i = 0; i < n; i++) fow[i] = s->fc_sum[i] / (s->m[i] * g);
  vfb_vtp_data d;
  memset(&d, 0, sizeof d);
  d.time = s->time;
  d.n = s->n;
  d.points = s->x;
  d.narrays = 3;
  const char *names[3] = {"velocity", "radius", "force_over_weight"};
  const int ncomp[3] = {3, 1, 1};
  double *data[3] = {s->v, s->r, fow};
  for (int k = 0; k < 3; k++) {
    snprintf(d.names[k], sizeof d.names[k], "%s", names[k]);
    d.ncomp[k] = ncomp[k];
    d.data[k] = data[k];
  }
  int st = vfb_vtp_write(path, &d, fmt);
  free(fow);
  return st;
}

static int read_vtp(const char *path, double **xzrf, int *n, double *time) {
  vfb_vtp_data d;
  VFB_TRY(vfb_vtp_read(path, &d));
  int ir = vfb_vtp_index(&d, "radius"), iw = vfb_vtp_index(&d, "force_over_weight");
  if (ir < 0 || iw < 0 || d.ncomp[ir] != 1 || d.ncomp[iw] != 1) {
    vfb_vtp_free(&d);
    VFB_ERROR(VFB_EINVAL,
              "%s: not a vfb dem particle snapshot; allowed: PointData radius and "
              "force_over_weight",
              path);
  }
  double *buf = malloc((size_t)(d.n > 0 ? d.n : 1) * 4 * sizeof(double));
  if (!buf) {
    vfb_vtp_free(&d);
    VFB_ERROR(VFB_ENOMEM, "%s: out of memory", path);
  }
  for (int i = 0; i < d.n; i++) {
    buf[4 * i] = d.points[3 * i];
    buf[4 * i + 1] = d.points[3 * i + 2];
    buf[4 * i + 2] = d.data[ir][i];
    buf[4 * i + 3] = d.data[iw][i];
  }
  *xzrf = buf;
  *n = d.n;
  *time = d.time;
  vfb_vtp_free(&d);
  return VFB_SUCCESS;
}

int vfb_dem_read_vtk(const char *path, double **xzrf, int *n, double *time) {
  if (vfb_path_is_vtp(path)) return read_vtp(path, xzrf, n, time);
  FILE *f = fopen(path, "r");
  if (!f) VFB_ERROR(VFB_EIO, "%s: cannot open: %s", path, strerror(errno));
  char line[512];
  int np = -1;
  double t = NAN;
  double *buf = NULL;
  while (fgets(line, sizeof line, f)) {
    if (!strncmp(line, "TIME", 4)) {
      if (fgets(line, sizeof line, f)) t = atof(line);
    } else if (sscanf(line, "POINTS %d", &np) == 1) {
      free(buf); /* a second POINTS line replaces the first */
      buf = malloc((size_t)(np > 0 ? np : 1) * 4 * sizeof(double));
      if (!buf) break;
      for (int i = 0; i < np; i++) {
        double y;
        if (fscanf(f, "%lf %lf %lf", buf + 4 * i, &y, buf + 4 * i + 1) != 3) {
          np = -2;
          break;
        }
      }
    } else if (buf && !strncmp(line, "SCALARS radius", 14)) {
      if (!fgets(line, sizeof line, f)) break;
      for (int i = 0; i < np; i++)
        if (fscanf(f, "%lf", buf + 4 * i + 2) != 1) np = -2;
    } else if (buf && !strncmp(line, "SCALARS force_over_weight", 25)) {
      if (!fgets(line, sizeof line, f)) break;
      for (int i = 0; i < np; i++)
        if (fscanf(f, "%lf", buf + 4 * i + 3) != 1) np = -2;
    }
  }
  fclose(f);
  if (!buf || np < 0) {
    free(buf);
    VFB_ERROR(VFB_EINVAL, "%s: not a vfb dem particle snapshot; allowed: particles/NNNNN.vtk",
              path);
  }
  *xzrf = buf;
  *n = np;
  *time = t;
  return VFB_SUCCESS;
}
