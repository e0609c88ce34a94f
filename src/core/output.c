#include "core/output.h"

#include "core/run.h"
#include "core/status.h"

#include <errno.h>
#include <limits.h>
#include <omp.h>
#include <stdarg.h>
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
  fclose(o);
  rename(tmp, path);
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

/* room for one "%.9g" number and its separator: -1.23456789e-308 and ' ' */
#define VTK_NUMBER_BYTES 24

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
  /* the numbers of a field are formatted into memory, each thread a block
     of rows through a stream of its own (a 1 mm snapshot of 8 fields is
     256,000 numbers: 48 ms on one thread), then written in row order: the
     same bytes on any number of threads */
  int nx = f->nx, nz = f->nz;
  size_t row_bytes = (size_t)nx * VTK_NUMBER_BYTES + 1;
  char *text = malloc(row_bytes * (size_t)(nz > 0 ? nz : 1));
  if (!text) {
    fclose(fp);
    VFB_ERROR(VFB_ENOMEM, "out of memory writing '%s'", path);
  }
  enum { MAX_BLOCKS = 64 };
  size_t used[MAX_BLOCKS];
  int ok = 1;
  for (int k = 0; k < f->nfields && ok; k++) {
    fprintf(fp, "SCALARS %s double 1\nLOOKUP_TABLE default\n", f->names[k]);
    const double *d = f->data[k];
    int blocks = n > 20000 ? omp_get_max_threads() : 1;
    if (blocks > MAX_BLOCKS) blocks = MAX_BLOCKS;
    int per = (nz + blocks - 1) / blocks;
#pragma omp parallel for schedule(static) num_threads(blocks) if (blocks > 1)
    for (int b = 0; b < blocks; b++) {
      int j0 = b * per < nz ? b * per : nz, j1 = j0 + per < nz ? j0 + per : nz;
      used[b] = 0;
      if (j1 <= j0) continue;
      FILE *ms = fmemopen(text + (size_t)j0 * row_bytes, (size_t)(j1 - j0) * row_bytes, "w");
      if (!ms) {
        used[b] = (size_t)-1;
        continue;
      }
      setvbuf(ms, NULL, _IOFBF, 1 << 16);
      for (int j = j0; j < j1; j++)
        for (int i = 0; i < nx; i++)
          fprintf(ms, "%.9g%c", d[(size_t)j * nx + i], i + 1 < nx ? ' ' : '\n');
      long len = ftell(ms);
      fclose(ms);
      used[b] = len < 0 ? (size_t)-1 : (size_t)len;
    }
    for (int b = 0; b < blocks && ok; b++) {
      if (used[b] == (size_t)-1)
        ok = 0;
      else
        fwrite(text + (size_t)(b * per) * row_bytes, 1, used[b], fp);
    }
  }
  free(text);
  if (!ok) {
    fclose(fp);
    VFB_ERROR(VFB_EIO, "cannot format '%s' in memory", path);
  }
  if (fclose(fp) != 0) VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(errno));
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

typedef struct {
  FILE *fp;
  const char *path;
  int line;
  char buf[4096];
} vtk_reader;

static char *vtk_line(vtk_reader *r) {
  while (fgets(r->buf, sizeof r->buf, r->fp)) {
    r->line++;
    char *p = r->buf;
    while (*p == ' ' || *p == '\t') p++;
    if (*p == '\n' || *p == '\r' || *p == 0) continue;
    return p;
  }
  return NULL;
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
  memset(f, 0, sizeof *f);
  vtk_reader r = {0};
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
          if (fscanf(r.fp, "%lf", &x) != 1) VTK_FAIL(&r, "bad field value");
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
        if (fscanf(r.fp, "%lf", &d[i]) != 1) VTK_FAIL(&r, "field %s: value %zu missing", name, i);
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
  char name[64], path[4200];
  snprintf(name, sizeof name, "%05d.vtk", s->count);
  snprintf(path, sizeof path, "%s/%s", s->dir, name);
  VFB_TRY(vfb_vtk_write(path, f, title));
  fprintf(s->index, "%s %.9g\n", name, f->time);
  fflush(s->index);
  s->count++;
  return VFB_SUCCESS;
}

void vfb_series_close(vfb_series *s) {
  if (s->index) fclose(s->index);
  s->index = NULL;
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
