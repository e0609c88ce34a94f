/**
 * # Frame sources: a run folder's eps_s snapshots, a folder of PNG frames
 *
 * A run folder lists its snapshots in fields/index.txt (`file time` per line,
 * written by vfb_series_*); we read eps_s from each file with vfb_vtk_read (a
 * legacy .vtk, or a .vti by its name) and turn it into eps_g = 1 - eps_s. A
 * frame folder holds grayscale PNGs (8 or 16 bit; palette, RGB and alpha
 * are converted to gray), read with libpng
 * in name order; row 0 of a PNG is the top of the picture, so we flip it to
 * put j = 0 at the bottom. The intensity is normalized by the full scale of
 * the bit depth (255 or 65535); for dark bubbles the value is 1 - I/I_max,
 * so that "bubble" is always "value above the threshold".
 */
#include "analysis/bubbles.h"

#include "core/output.h"
#include "core/status.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <png.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef enum { SRC_RUN, SRC_PNG } source_kind;

struct vfb_frame_source {
  source_kind kind;
  int n;
  char **paths;
  double *times;
  double fps, px;
  bool bubble_light;
};

void vfb_frame_free(vfb_frame *f) {
  free(f->gas);
  f->gas = NULL;
}

int vfb_source_count(const vfb_frame_source *s) { return s->n; }

const char *vfb_source_name(const vfb_frame_source *s, int k) {
  return k >= 0 && k < s->n ? s->paths[k] : "";
}

double vfb_source_time(const vfb_frame_source *s, int k) {
  return k >= 0 && k < s->n ? s->times[k] : NAN;
}

int vfb_source_skip_before(vfb_frame_source *s, double t0) {
  int k0 = 0;
  while (k0 < s->n && isfinite(s->times[k0]) && s->times[k0] < t0) k0++;
  for (int k = 0; k < k0; k++) free(s->paths[k]);
  memmove(s->paths, s->paths + k0, (size_t)(s->n - k0) * sizeof *s->paths);
  memmove(s->times, s->times + k0, (size_t)(s->n - k0) * sizeof *s->times);
  s->n -= k0;
  return k0;
}

void vfb_source_close(vfb_frame_source *s) {
  if (!s) return;
  for (int k = 0; k < s->n; k++) free(s->paths[k]);
  free(s->paths);
  free(s->times);
  free(s);
}

static int source_push(vfb_frame_source *s, const char *path, double time, int *cap) {
  if (s->n == *cap) {
    int c = *cap ? 2 * *cap : 256;
    char **p = realloc(s->paths, (size_t)c * sizeof *p);
    if (!p) VFB_ERROR(VFB_ENOMEM, "out of memory");
    s->paths = p;
    double *t = realloc(s->times, (size_t)c * sizeof *t);
    if (!t) VFB_ERROR(VFB_ENOMEM, "out of memory");
    s->times = t;
    *cap = c;
  }
  s->paths[s->n] = strdup(path);
  if (!s->paths[s->n]) VFB_ERROR(VFB_ENOMEM, "out of memory");
  s->times[s->n++] = time;
  return VFB_SUCCESS;
}

static int cmp_str(const void *a, const void *b) {
  return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Names in `dir` ending with `ext`, sorted. */
static int list_dir(const char *dir, const char *ext, char ***names, int *n) {
  DIR *d = opendir(dir);
  if (!d) VFB_ERROR(VFB_EINVAL, "%s: cannot open folder: %s", dir, strerror(errno));
  int cap = 0;
  *names = NULL;
  *n = 0;
  struct dirent *e;
  size_t le = strlen(ext);
  while ((e = readdir(d))) {
    size_t l = strlen(e->d_name);
    if (l <= le || strcasecmp(e->d_name + l - le, ext)) continue;
    if (*n == cap) {
      cap = cap ? 2 * cap : 256;
      char **p = realloc(*names, (size_t)cap * sizeof *p);
      if (!p) {
        closedir(d);
        VFB_ERROR(VFB_ENOMEM, "out of memory");
      }
      *names = p;
    }
    (*names)[(*n)++] = strdup(e->d_name);
  }
  closedir(d);
  if (*n) qsort(*names, (size_t)*n, sizeof **names, cmp_str);
  return VFB_SUCCESS;
}

static void free_names(char **names, int n) {
  for (int k = 0; k < n; k++) free(names[k]);
  free(names);
}

int vfb_source_open_run(const char *run_dir, vfb_frame_source **out) {
  *out = NULL;
  vfb_frame_source *s = calloc(1, sizeof *s);
  if (!s) VFB_ERROR(VFB_ENOMEM, "out of memory");
  s->kind = SRC_RUN;
  int cap = 0, st = VFB_SUCCESS;
  char path[4600], line[1024];
  snprintf(path, sizeof path, "%s/fields/index.txt", run_dir);
  FILE *idx = fopen(path, "r");
  if (idx) {
    int lineno = 0;
    while (st == VFB_SUCCESS && fgets(line, sizeof line, idx)) {
      lineno++;
      char *p = line;
      while (*p == ' ' || *p == '\t') p++;
      if (*p == '#' || *p == '\n' || *p == 0) continue;
      char name[512];
      double t;
      if (sscanf(p, "%511s %lf", name, &t) != 2 || !isfinite(t)) {
        vfb_error_set("%s:%d: bad line; allowed: 'FILE TIME' (a snapshot name and its time in s)",
                      path, lineno);
        st = VFB_EINVAL;
        break;
      }
      char fpath[4600];
      snprintf(fpath, sizeof fpath, "%s/fields/%s", run_dir, name);
      st = source_push(s, fpath, t, &cap);
    }
    fclose(idx);
  } else {
    /* No index: every fields/ *.vtk (else *.vti) in name order, times from the files. */
    char dir[4600];
    snprintf(dir, sizeof dir, "%s/fields", run_dir);
    char **names;
    int n;
    st = list_dir(dir, ".vtk", &names, &n);
    if (!st && n == 0) {
      free_names(names, n);
      st = list_dir(dir, ".vti", &names, &n);
    }
    if (st) {
      vfb_error_set("%s: no fields/index.txt and no fields/ folder; allowed: a run folder "
                    "written by `vfb run` with output.fields = true",
                    run_dir);
      st = VFB_EINVAL;
    }
    for (int k = 0; st == VFB_SUCCESS && k < n; k++) {
      char fpath[9300];
      snprintf(fpath, sizeof fpath, "%s/%s", dir, names[k]);
      st = source_push(s, fpath, NAN, &cap);
    }
    if (!st) free_names(names, n);
  }
  if (st == VFB_SUCCESS && s->n == 0) {
    vfb_error_set(
        "%s: the run folder has no snapshots; allowed: a run folder with fields/*.vtk or *.vti",
        run_dir);
    st = VFB_EINVAL;
  }
  if (st) {
    vfb_source_close(s);
    return st;
  }
  *out = s;
  return VFB_SUCCESS;
}

int vfb_source_open_png(const char *dir, double fps, double px, bool bubble_light,
                        vfb_frame_source **out) {
  *out = NULL;
  vfb_frame_source *s = calloc(1, sizeof *s);
  if (!s) VFB_ERROR(VFB_ENOMEM, "out of memory");
  s->kind = SRC_PNG;
  s->fps = fps;
  s->px = px;
  s->bubble_light = bubble_light;
  char **names;
  int n, cap = 0;
  int st = list_dir(dir, ".png", &names, &n);
  if (st) {
    free(s);
    return st;
  }
  for (int k = 0; st == VFB_SUCCESS && k < n; k++) {
    char fpath[4600];
    snprintf(fpath, sizeof fpath, "%s/%s", dir, names[k]);
    st = source_push(s, fpath, k / fps, &cap);
  }
  free_names(names, n);
  if (st == VFB_SUCCESS && s->n == 0) {
    vfb_error_set("%s: no *.png frames; allowed: a folder of grayscale PNG frames", dir);
    st = VFB_EINVAL;
  }
  if (st) {
    vfb_source_close(s);
    return st;
  }
  *out = s;
  return VFB_SUCCESS;
}

static int read_vtk(vfb_frame_source *s, int k, vfb_frame *f) {
  vfb_field2d fld;
  VFB_TRY(vfb_vtk_read(s->paths[k], &fld));
  int ie = vfb_field_index(&fld, "eps_s");
  if (ie < 0) {
    vfb_vtk_free(&fld);
    VFB_ERROR(VFB_EINVAL, "%s: no eps_s field; allowed: a snapshot with SCALARS eps_s",
              s->paths[k]);
  }
  size_t n = (size_t)fld.nx * (size_t)fld.nz;
  if (n == 0) {
    vfb_vtk_free(&fld);
    VFB_ERROR(VFB_EINVAL, "%s: a snapshot without cells; allowed: nx, nz >= 1", s->paths[k]);
  }
  /* a run that blew up (NaN, inf) or overpacked is not a bed without bubbles */
  for (size_t c = 0; c < n; c++) {
    double e = fld.data[ie][c];
    if (!isfinite(e) || e < -1e-6 || e > 1) {
      int ci = (int)(c % (size_t)fld.nx), cj = (int)(c / (size_t)fld.nx);
      vfb_vtk_free(&fld);
      VFB_ERROR(VFB_EINVAL,
                "%s: eps_s = %g in cell (%d, %d) (the first bad one, x fastest) is %s; allowed: "
                "snapshots with 0 <= eps_s <= 1",
                s->paths[k], e, ci, cj, isfinite(e) ? "out of range" : "not finite");
    }
  }
  double *g = realloc(f->gas, n * sizeof *g);
  if (!g) {
    vfb_vtk_free(&fld);
    VFB_ERROR(VFB_ENOMEM, "out of memory");
  }
  f->gas = g;
  for (size_t c = 0; c < n; c++) g[c] = 1.0 - fld.data[ie][c];
  f->nx = fld.nx;
  f->nz = fld.nz;
  f->dx = fld.dx;
  f->dz = fld.dz;
  f->x0 = fld.x0;
  f->z0 = fld.z0;
  f->time = isfinite(s->times[k]) ? s->times[k] : fld.time;
  vfb_vtk_free(&fld);
  return VFB_SUCCESS;
}

typedef struct {
  char msg[512];
} png_err_ctx;

static void png_on_error(png_structp png, png_const_charp msg) {
  png_err_ctx *c = png_get_error_ptr(png);
  if (c) snprintf(c->msg, sizeof c->msg, "%s", msg);
  png_longjmp(png, 1);
}

static void png_on_warning(png_structp png, png_const_charp msg) {
  (void)png;
  (void)msg;
}

static int read_png(vfb_frame_source *s, int k, vfb_frame *f) {
  const char *path = s->paths[k];
  FILE *fp = fopen(path, "rb");
  if (!fp) VFB_ERROR(VFB_EINVAL, "%s: cannot open: %s", path, strerror(errno));
  unsigned char sig[8];
  if (fread(sig, 1, 8, fp) != 8 || png_sig_cmp(sig, 0, 8)) {
    fclose(fp);
    VFB_ERROR(VFB_EINVAL, "%s: not a PNG file; allowed: grayscale PNG frames (8 or 16 bit)", path);
  }
  png_err_ctx ctx = {{0}};
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, &ctx, png_on_error, png_on_warning);
  png_infop info = png ? png_create_info_struct(png) : NULL;
  unsigned char *volatile pixels = NULL;
  png_bytep *volatile rows = NULL;
  if (!png || !info) {
    png_destroy_read_struct(png ? &png : NULL, NULL, NULL);
    fclose(fp);
    VFB_ERROR(VFB_ENOMEM, "out of memory reading %s", path);
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, NULL);
    fclose(fp);
    free(pixels);
    free(rows);
    VFB_ERROR(VFB_EINVAL, "%s: unreadable PNG (%s); allowed: grayscale PNG frames (8 or 16 bit)",
              path, ctx.msg);
  }
  png_init_io(png, fp);
  png_set_sig_bytes(png, 8);
  png_read_info(png, info);
  png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  int depth = png_get_bit_depth(png, info), ctype = png_get_color_type(png, info);
  if (ctype == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (ctype == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (ctype == PNG_COLOR_TYPE_RGB || ctype == PNG_COLOR_TYPE_RGB_ALPHA ||
      ctype == PNG_COLOR_TYPE_PALETTE)
    png_set_rgb_to_gray_fixed(png, 1, -1, -1);
  if (ctype & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
  if (depth == 16) png_set_swap(png); /* little-endian 16-bit samples */
  png_read_update_info(png, info);
  int out_depth = png_get_bit_depth(png, info);
  size_t rowbytes = png_get_rowbytes(png, info);
  if (png_get_channels(png, info) != 1 || (out_depth != 8 && out_depth != 16))
    png_error(png, "unsupported pixel format");
  pixels = malloc(rowbytes * h);
  rows = malloc(h * sizeof(png_bytep));
  if (!pixels || !rows) png_error(png, "out of memory");
  for (png_uint_32 r = 0; r < h; r++) rows[r] = pixels + r * rowbytes;
  png_read_image(png, rows);
  png_read_end(png, NULL);
  png_destroy_read_struct(&png, &info, NULL);
  fclose(fp);
  free(rows);
  double *g = realloc(f->gas, (size_t)w * h * sizeof *g);
  if (!g) {
    free(pixels);
    VFB_ERROR(VFB_ENOMEM, "out of memory");
  }
  f->gas = g;
  const double full = out_depth == 16 ? 65535.0 : 255.0;
  for (png_uint_32 r = 0; r < h; r++) {
    size_t j = h - 1 - r; /* bottom row first */
    for (png_uint_32 i = 0; i < w; i++) {
      double v;
      if (out_depth == 16) {
        const unsigned char *p = pixels + r * rowbytes + 2 * i;
        v = (p[0] | (p[1] << 8)) / full;
      } else {
        v = pixels[r * rowbytes + i] / full;
      }
      g[i + (size_t)w * j] = s->bubble_light ? v : 1.0 - v;
    }
  }
  free(pixels);
  f->nx = (int)w;
  f->nz = (int)h;
  f->dx = f->dz = s->px;
  f->x0 = f->z0 = 0;
  f->time = s->times[k];
  return VFB_SUCCESS;
}

int vfb_source_read(vfb_frame_source *s, int k, vfb_frame *f) {
  if (k < 0 || k >= s->n) VFB_ERROR(VFB_EINVAL, "frame %d out of range", k);
  return s->kind == SRC_RUN ? read_vtk(s, k, f) : read_png(s, k, f);
}
