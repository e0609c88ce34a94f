#include "core/output.h"

#include "core/run.h"
#include "core/status.h"
#include "core/vtk_xml.h"

#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

FILE *vfb_table_open(const char *path, const char *comment, const char *columns) {
  FILE *f = fopen(path, "w");
  if (!f) {
    vfb_error_set("cannot write '%s': %s", path, strerror(errno));
    return NULL;
  }
  if (comment) {
    const char *p = comment;
    while (*p) {
      size_t len = strcspn(p, "\n");
      fprintf(f, "# %.*s\n", (int)len, p);
      p += len;
      if (*p == '\n') p++;
    }
  }
  fprintf(f, "# %s\n", columns);
  return f;
}

FILE *vfb_table_truncate(const char *path, double t, int time_col, int *kept) {
  if (kept) *kept = 0;
  FILE *f = fopen(path, "r");
  if (!f) return fopen(path, "a");
  char tmp[4300], line[8192];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *o = fopen(tmp, "w");
  if (!o) {
    fclose(f);
    return NULL;
  }
  int n = 0;
  while (fgets(line, sizeof line, f)) {
    if (line[0] == '#') {
      fputs(line, o);
      continue;
    }
    const char *q = line;
    if (time_col == 1 && !(q = strchr(line, ' '))) continue;
    if (atof(q) <= t * (1 + 1e-12) + 1e-12) {
      fputs(line, o);
      n++;
    }
  }
  fclose(f);
  int werr = ferror(o);
  if (fclose(o) != 0 || werr || rename(tmp, path) != 0) {
    vfb_error_set("cannot write '%s': %s", tmp, strerror(errno ? errno : EIO));
    remove(tmp);
    return NULL;
  }
  if (kept) *kept = n;
  return fopen(path, "a");
}

FILE *vfb_gp_open(const char *dir, const char *name, int width_px, int height_px,
                  const char *term_opts, const char *comment, ...) {
  char path[PATH_MAX];
  if (snprintf(path, sizeof path, "%s/%s.gp", dir, name) >= (int)sizeof path) {
    vfb_error_set("figure script '%s/%s.gp': the path is too long", dir, name);
    return NULL;
  }
  if (width_px < 1 || height_px < 1) {
    vfb_error_set("figure '%s': size %dx%d pixels; allowed: positive width and height", path,
                  width_px, height_px);
    return NULL;
  }
  va_list ap, ap2;
  va_start(ap, comment);
  va_copy(ap2, ap);
  int len = vsnprintf(NULL, 0, comment, ap);
  va_end(ap);
  char *text = len >= 0 ? malloc((size_t)len + 1) : NULL;
  if (!text) {
    va_end(ap2);
    vfb_error_set("figure script '%s': cannot format its comment", path);
    return NULL;
  }
  vsnprintf(text, (size_t)len + 1, comment, ap2);
  va_end(ap2);
  FILE *f = fopen(path, "w");
  if (!f) {
    vfb_error_set("cannot write '%s': %s", path, strerror(errno));
    free(text);
    return NULL;
  }
  for (const char *p = text; *p;) {
    size_t n = strcspn(p, "\n");
    fprintf(f, "# %.*s\n", (int)n, p);
    p += n;
    if (*p == '\n') p++;
  }
  free(text);
  fprintf(f, "# edit and rerun in this folder: gnuplot %s.gp (draws %s.png)\n", name, name);
  fprintf(f, "set terminal pngcairo size %d,%d%s%s\n", width_px, height_px,
          term_opts && *term_opts ? " " : "", term_opts ? term_opts : "");
  fprintf(f, "set output '%s.png'\n", name);
  return f;
}

bool vfb_gnuplot_available(void) {
  return system("gnuplot -e 'set terminal pngcairo' >/dev/null 2>&1") == 0;
}

int vfb_gnuplot(const char *dir, const char *script) {
  pid_t pid = fork();
  if (pid < 0) VFB_ERROR(VFB_EIO, "cannot start gnuplot: %s", strerror(errno));
  if (pid == 0) {
    if (chdir(dir) != 0) _exit(126);
    execlp("gnuplot", "gnuplot", script, (char *)NULL);
    _exit(127);
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) VFB_ERROR(VFB_EIO, "waiting for gnuplot: %s", strerror(errno));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
      VFB_ERROR(VFB_EIO, "gnuplot is not installed (run scripts/install-deps)");
    VFB_ERROR(VFB_EIO, "gnuplot %s/%s failed (exit %d)", dir, script,
              WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  }
  return VFB_SUCCESS;
}

/* ---------------------------------------------------------------------- */
/* VTK                                                                     */

/* "%.9g" (see output.h). The powers 10^0 .. 10^27 are exact in long double
 * (5^27 < 2^64), so v 10^k is one rounding of the exact product. */
int vfb_format_g9(char *buf, double v) {
#if LDBL_MANT_DIG >= 64
  static const long double ten_to[28] = {1e0L,  1e1L,  1e2L,  1e3L,  1e4L,  1e5L,  1e6L,
                                         1e7L,  1e8L,  1e9L,  1e10L, 1e11L, 1e12L, 1e13L,
                                         1e14L, 1e15L, 1e16L, 1e17L, 1e18L, 1e19L, 1e20L,
                                         1e21L, 1e22L, 1e23L, 1e24L, 1e25L, 1e26L, 1e27L};
  if (v == 0) { /* zeros are common (walls, the freeboard): "0" or "-0" */
    char *o = buf;
    if (signbit(v)) *o++ = '-';
    *o++ = '0';
    *o = 0;
    return (int)(o - buf);
  }
  double a = fabs(v);
  if (a >= 1e-19 && a < 1e35) { /* false for inf and NaN */
    uint64_t bits;
    memcpy(&bits, &a, sizeof bits);
    int binary_exponent = (int)(bits >> 52) - 1023; /* a = m 2^b, 1 <= m < 2 (a is normal) */
    /* the decimal exponent floor(log10 a), or one below it */
    int e = (int)floor(binary_exponent * 0.30102999566398120);
    long double s = 0;
    bool scaled = false;
    for (int fix = 0; fix < 3; fix++) {
      int k = 8 - e;
      if (k < -27 || k > 27) break;
      s = k >= 0 ? (long double)a * ten_to[k] : (long double)a / ten_to[-k];
      if (s >= 1e9L)
        e++;
      else if (s < 1e8L)
        e--;
      else {
        scaled = true;
        break;
      }
    }
    unsigned long digits = scaled ? (unsigned long)s : 0;
    long double frac = s - (long double)digits;
    if (scaled && fabsl(frac - 0.5L) >= 1e-6L) {
      if (frac > 0.5L) digits++;
      if (digits == 1000000000UL) {
        digits = 100000000UL;
        e++;
      }
      char d[9];
      for (int q = 8; q >= 0; q--, digits /= 10) d[q] = (char)('0' + digits % 10);
      int last = 8; /* the last digit kept: %g drops trailing zeros */
      while (last > 0 && d[last] == '0') last--;
      char *o = buf;
      if (v < 0) *o++ = '-';
      if (e < -4 || e >= 9) { /* d.ddddddddde+XX */
        *o++ = d[0];
        if (last > 0) {
          *o++ = '.';
          memcpy(o, d + 1, (size_t)last);
          o += last;
        }
        *o++ = 'e';
        *o++ = e < 0 ? '-' : '+';
        int ae = abs(e);
        if (ae >= 100) *o++ = (char)('0' + ae / 100);
        *o++ = (char)('0' + ae / 10 % 10);
        *o++ = (char)('0' + ae % 10);
      } else if (e >= 0) { /* ddd.dddddd */
        memcpy(o, d, (size_t)e + 1);
        o += e + 1;
        if (last > e) {
          *o++ = '.';
          memcpy(o, d + e + 1, (size_t)(last - e));
          o += last - e;
        }
      } else { /* 0.000ddddddddd */
        *o++ = '0';
        *o++ = '.';
        for (int z = 0; z < -e - 1; z++) *o++ = '0';
        memcpy(o, d, (size_t)last + 1);
        o += last + 1;
      }
      *o = 0;
      return (int)(o - buf);
    }
  }
#endif
  return snprintf(buf, VFB_G9_BYTES, "%.9g", v);
}

int vfb_vtk_write(const char *path, const vfb_field2d *f, const char *title) {
  FILE *fp = fopen(path, "w");
  if (!fp) VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(errno));
  fprintf(fp, "# vtk DataFile Version 3.0\n");
  fprintf(fp, "%.200s t=%.9g\n", title ? title : "vfb", f->time);
  fprintf(fp, "ASCII\nDATASET STRUCTURED_POINTS\n");
  fprintf(fp, "FIELD FieldData 1\nTIME 1 1 double\n%.17g\n", f->time);
  fprintf(fp, "DIMENSIONS %d %d 1\n", f->nx + 1, f->nz + 1);
  fprintf(fp, "SPACING %.17g %.17g 1\n", f->dx, f->dz);
  fprintf(fp, "ORIGIN %.17g %.17g 0\n", f->x0, f->z0);
  size_t n = (size_t)f->nx * (size_t)f->nz;
  fprintf(fp, "CELL_DATA %zu\n", n);
  /* the numbers of a field are formatted into memory, rows in parallel
     (vfb_format_g9: a 1 mm snapshot of 8 fields is 256,000 numbers), then
     written in row order: the same bytes on any number of threads */
  int nx = f->nx, nz = f->nz;
  size_t row_bytes = (size_t)nx * (VFB_G9_BYTES + 1) + 1;
  char *text = malloc(row_bytes * (size_t)(nz > 0 ? nz : 1));
  size_t *row_len = malloc(sizeof *row_len * (size_t)(nz > 0 ? nz : 1));
  if (!text || !row_len) {
    free(text);
    free(row_len);
    fclose(fp);
    VFB_ERROR(VFB_ENOMEM, "out of memory writing '%s'", path);
  }
  for (int k = 0; k < f->nfields; k++) {
    fprintf(fp, "SCALARS %s double 1\nLOOKUP_TABLE default\n", f->names[k]);
    const double *d = f->data[k];
#pragma omp parallel for schedule(static) if (n > 20000)
    for (int j = 0; j < nz; j++) {
      char *row = text + (size_t)j * row_bytes, *o = row;
      const double *dj = d + (size_t)j * nx;
      for (int i = 0; i < nx; i++) {
        o += vfb_format_g9(o, dj[i]);
        *o++ = i + 1 < nx ? ' ' : '\n';
      }
      row_len[j] = (size_t)(o - row);
    }
    for (int j = 0; j < nz; j++) fwrite(text + (size_t)j * row_bytes, 1, row_len[j], fp);
  }
  free(text);
  free(row_len);
  int werr = ferror(fp) ? (errno ? errno : EIO) : 0;
  if (fclose(fp) != 0 && !werr) werr = errno ? errno : EIO;
  if (werr) VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(werr));
  return VFB_SUCCESS;
}

void vfb_vtk_free(vfb_field2d *f) {
  for (int k = 0; k < f->nfields && k < 8; k++) {
    free(f->data[k]);
    f->data[k] = NULL;
  }
  f->nfields = 0;
}

int vfb_field_index(const vfb_field2d *f, const char *name) {
  for (int k = 0; k < f->nfields; k++)
    if (!strcmp(f->names[k], name)) return k;
  return -1;
}

/* line: the line of the last character read (for FILE:LINE), counting the
 * data lines that vtk_number reads too; nl: that character was a newline
 * (the next one starts line + 1). */
typedef struct {
  FILE *fp;
  const char *path;
  int line;
  bool nl;
  char buf[4096];
} vtk_reader;

static char *vtk_line(vtk_reader *r) {
  while (fgets(r->buf, sizeof r->buf, r->fp)) {
    size_t n = strlen(r->buf);
    if (r->nl) r->line++; /* a line longer than buf goes on without a new number */
    r->nl = n > 0 && r->buf[n - 1] == '\n';
    while (n > 0 && (r->buf[n - 1] == '\n' || r->buf[n - 1] == '\r')) r->buf[--n] = 0;
    char *p = r->buf;
    while (*p == ' ' || *p == '\t') p++;
    if (*p == '\n' || *p == '\r' || *p == 0) continue;
    return p;
  }
  return NULL;
}

/* The next number of a data block into *x (false if there is none): the
 * blanks and newlines before it are counted, so that an error names the
 * line of the bad value. */
static bool vtk_number(vtk_reader *r, double *x) {
  int c;
  while ((c = getc(r->fp)) != EOF && isspace(c)) {
    if (r->nl) r->line++;
    r->nl = c == '\n';
  }
  if (c == EOF) return false;
  if (r->nl) r->line++;
  r->nl = false;
  ungetc(c, r->fp);
  return fscanf(r->fp, "%lf", x) == 1;
}

#define VTK_FAIL(r, ...)                                                                           \
  do {                                                                                             \
    char m_[1024];                                                                                 \
    snprintf(m_, sizeof m_, __VA_ARGS__);                                                          \
    vfb_error_set("%s:%d: %s", (r)->path, (r)->line, m_);                                          \
    fclose((r)->fp);                                                                               \
    vfb_vtk_free(f);                                                                               \
    return VFB_EINVAL;                                                                             \
  } while (0)

int vfb_vtk_read(const char *path, vfb_field2d *f) {
  if (vfb_path_is_vti(path)) return vfb_vti_read(path, f);
  memset(f, 0, sizeof *f);
  vtk_reader r = {0};
  r.nl = true; /* the first character is on line 1 */
  r.path = path;
  r.fp = fopen(path, "r");
  if (!r.fp)
    VFB_ERROR(VFB_EINVAL, "%s: cannot open: %s; allowed: a readable legacy VTK file", path,
              strerror(errno));
  char *l = vtk_line(&r);
  if (!l || strncmp(l, "# vtk DataFile", 14))
    VTK_FAIL(&r, "not a legacy VTK file; allowed: a first line '# vtk DataFile Version x.x'");
  if (!vtk_line(&r)) VTK_FAIL(&r, "missing title line");
  l = vtk_line(&r);
  if (!l || strncmp(l, "ASCII", 5)) VTK_FAIL(&r, "unsupported encoding; allowed: ASCII");
  l = vtk_line(&r);
  if (!l || !strstr(l, "STRUCTURED_POINTS"))
    VTK_FAIL(&r, "unsupported dataset; allowed: DATASET STRUCTURED_POINTS");
  int dims[3] = {0, 0, 0};
  double sp[3] = {1, 1, 1}, org[3] = {0, 0, 0};
  bool have_time = false;
  size_t ncell = 0;
  while ((l = vtk_line(&r))) {
    if (!strncmp(l, "FIELD", 5)) {
      int narr = 0;
      if (sscanf(l, "FIELD %*s %d", &narr) != 1) VTK_FAIL(&r, "bad FIELD line");
      for (int a = 0; a < narr; a++) {
        char name[64];
        int nc = 0, nt = 0;
        l = vtk_line(&r);
        if (!l || sscanf(l, "%63s %d %d", name, &nc, &nt) != 3) VTK_FAIL(&r, "bad field array");
        for (int v = 0; v < nc * nt; v++) {
          double x;
          if (!vtk_number(&r, &x)) VTK_FAIL(&r, "bad field value");
          if (!strcmp(name, "TIME") && v == 0) {
            f->time = x;
            have_time = true;
          }
        }
      }
    } else if (!strncmp(l, "DIMENSIONS", 10)) {
      if (sscanf(l, "DIMENSIONS %d %d %d", &dims[0], &dims[1], &dims[2]) != 3 || dims[0] < 2 ||
          dims[1] < 2 || dims[2] != 1)
        VTK_FAIL(&r, "bad DIMENSIONS; allowed: 'DIMENSIONS nx+1 nz+1 1' with nx, nz >= 1");
    } else if (!strncmp(l, "SPACING", 7)) {
      if (sscanf(l, "SPACING %lf %lf %lf", &sp[0], &sp[1], &sp[2]) != 3 || !(sp[0] > 0) ||
          !(sp[1] > 0))
        VTK_FAIL(&r, "bad SPACING; allowed: three positive numbers");
    } else if (!strncmp(l, "ORIGIN", 6)) {
      if (sscanf(l, "ORIGIN %lf %lf %lf", &org[0], &org[1], &org[2]) != 3)
        VTK_FAIL(&r, "bad ORIGIN");
    } else if (!strncmp(l, "CELL_DATA", 9)) {
      if (sscanf(l, "CELL_DATA %zu", &ncell) != 1) VTK_FAIL(&r, "bad CELL_DATA");
      if (!dims[0]) VTK_FAIL(&r, "CELL_DATA before DIMENSIONS");
      f->nx = dims[0] - 1;
      f->nz = dims[1] - 1;
      if (ncell != (size_t)f->nx * (size_t)f->nz)
        VTK_FAIL(&r, "CELL_DATA %zu does not match DIMENSIONS (%d x %d cells)", ncell, f->nx,
                 f->nz);
    } else if (!strncmp(l, "SCALARS", 7)) {
      char name[64];
      if (!ncell) VTK_FAIL(&r, "SCALARS before CELL_DATA");
      if (sscanf(l, "SCALARS %63s", name) != 1) VTK_FAIL(&r, "bad SCALARS line");
      if (f->nfields >= 8) VTK_FAIL(&r, "more than 8 fields");
      l = vtk_line(&r);
      if (!l || strncmp(l, "LOOKUP_TABLE", 12)) VTK_FAIL(&r, "missing LOOKUP_TABLE");
      double *d = malloc(ncell * sizeof *d);
      if (!d) VTK_FAIL(&r, "out of memory");
      snprintf(f->names[f->nfields], sizeof f->names[0], "%.31s", name);
      f->data[f->nfields++] = d;
      for (size_t i = 0; i < ncell; i++)
        if (!vtk_number(&r, &d[i])) VTK_FAIL(&r, "field %s: value %zu missing", name, i);
    } else if (!strncmp(l, "POINT_DATA", 10)) {
      VTK_FAIL(&r, "POINT_DATA is not supported; allowed: CELL_DATA");
    } else {
      VTK_FAIL(&r, "unexpected line '%.40s'", l);
    }
  }
  if (!f->nfields) VTK_FAIL(&r, "no SCALARS field; allowed: at least eps_s");
  if (!have_time) VTK_FAIL(&r, "no TIME field-data; allowed: FIELD FieldData 1 / TIME 1 1 double");
  f->dx = sp[0];
  f->dz = sp[1];
  f->x0 = org[0];
  f->z0 = org[1];
  fclose(r.fp);
  return VFB_SUCCESS;
}

/* ---------------------------------------------------------------------- */
/* Series                                                                  */

int vfb_series_open(vfb_series *s, const char *dir, bool append) {
  memset(s, 0, sizeof *s);
  snprintf(s->dir, sizeof s->dir, "%s", dir);
  VFB_TRY(vfb_mkdir_p(dir));
  char path[4200];
  snprintf(path, sizeof path, "%s/index.txt", dir);
  if (append) {
    FILE *old = fopen(path, "r");
    if (old) {
      char line[512];
      while (fgets(line, sizeof line, old))
        if (line[0] != '#') s->count++;
      fclose(old);
    }
  }
  s->index = fopen(path, append ? "a" : "w");
  if (!s->index) VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(errno));
  if (!append || s->count == 0) fprintf(s->index, "# file time_s\n");
  return VFB_SUCCESS;
}

int vfb_series_write(vfb_series *s, const vfb_field2d *f, const char *title) {
  if (s->xml) return vfb_series_write_xml(s, f, title);
  char name[64], path[4200];
  snprintf(name, sizeof name, "%05d.vtk", s->count);
  snprintf(path, sizeof path, "%s/%s", s->dir, name);
  VFB_TRY(vfb_vtk_write(path, f, title));
  if (fprintf(s->index, "%s %.9g\n", name, f->time) < 0 || fflush(s->index) != 0)
    VFB_ERROR(VFB_EIO, "cannot write '%s/index.txt': %s", s->dir, strerror(errno ? errno : EIO));
  s->count++;
  return VFB_SUCCESS;
}

void vfb_series_close(vfb_series *s) {
  if (s->index) fclose(s->index);
  s->index = NULL;
  if (s->pvd) vfb_pvd_close(s->pvd);
  s->pvd = NULL;
}

/* ---------------------------------------------------------------------- */
/* Progress                                                                */

void vfb_progress_start(vfb_progress *p, double t0, double t_end, bool enabled) {
  p->wall0 = vfb_wall_time();
  p->last_print = 0;
  p->t0 = t0;
  p->t_end = t_end;
  p->enabled = enabled && isatty(STDERR_FILENO);
}

static void fmt_duration(double s, char *buf, size_t n) {
  if (!(s >= 0) || s > 1e7)
    snprintf(buf, n, "--");
  else if (s < 120)
    snprintf(buf, n, "%.0f s", s);
  else if (s < 7200)
    snprintf(buf, n, "%.1f min", s / 60);
  else
    snprintf(buf, n, "%.1f h", s / 3600);
}

void vfb_progress_update(vfb_progress *p, double t, const char *extra) {
  if (!p->enabled) return;
  double now = vfb_wall_time();
  if (now - p->last_print < 0.25) return;
  p->last_print = now;
  double el = now - p->wall0, done = t - p->t0, total = p->t_end - p->t0;
  double speed = el > 0 ? done / el : 0; /* simulated s per wall s */
  char eta[32];
  fmt_duration(speed > 0 ? (total - done) / speed : -1, eta, sizeof eta);
  fprintf(stderr, "\r  t = %.4f s  %5.1f %%  %.3g sim-s/wall-s  ETA %s  %s\033[K", t,
          total > 0 ? 100 * done / total : 100.0, speed, eta, extra ? extra : "");
  fflush(stderr);
}

void vfb_progress_end(vfb_progress *p) {
  if (p->enabled) fprintf(stderr, "\n");
  p->enabled = false;
}

int vfb_snapshot_nearest(const char *index, double t, char *name, size_t n, double *t_found) {
  FILE *f = fopen(index, "r");
  if (!f) return -1;
  char line[512], best[256] = "";
  double best_t = INFINITY;
  while (fgets(line, sizeof line, f)) {
    if (line[0] == '#') continue;
    char file[256];
    double tt;
    if (sscanf(line, "%255s %lf", file, &tt) == 2 && fabs(tt - t) < fabs(best_t - t)) {
      best_t = tt;
      snprintf(best, sizeof best, "%s", file);
    }
  }
  fclose(f);
  if (!best[0]) return -2;
  snprintf(name, n, "%s", best);
  *t_found = best_t;
  return 0;
}
