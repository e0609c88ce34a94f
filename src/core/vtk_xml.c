#include "core/vtk_xml.h"

#include "core/run.h"
#include "core/scene.h"
#include "core/status.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#define ZLIB_CONST
#include <zlib.h>

#define BLOCK_BYTES 32768u /* VTK's default block size */
#define MAX_ARRAYS  16

void vfb_out_format_from_scene(const struct vfb_scene *sc, vfb_out_format *fmt) {
  fmt->xml = vfb_scene_is(sc, "output.format", "vti");
  fmt->float32 = vfb_scene_is(sc, "output.precision", "float32");
  fmt->compression = vfb_scene_is(sc, "output.compression", "none")   ? VFB_Z_NONE
                     : vfb_scene_is(sc, "output.compression", "zlib") ? VFB_Z_ZLIB
                                                                      : VFB_Z_RLE;
}

static bool ends_with(const char *s, const char *suffix) {
  size_t n = strlen(s), m = strlen(suffix);
  return n >= m && !strcmp(s + n - m, suffix);
}

bool vfb_path_is_vti(const char *path) { return ends_with(path, ".vti"); }
bool vfb_path_is_vtp(const char *path) { return ends_with(path, ".vtp"); }

static bool little_endian(void) {
  const uint16_t one = 1;
  unsigned char b;
  memcpy(&b, &one, 1);
  return b == 1;
}

/* ---------------------------------------------------------------------- */
/* Writing                                                                 */

/* One array of the appended block: its values as they go into the file. */
typedef struct {
  const char *type; /* "Float64", "Float32", "Int64" */
  const unsigned char *raw;
  size_t nbytes;
  unsigned char *enc; /* header + (compressed) data */
  size_t enc_len;
  size_t offset; /* from the '_' of the appended block */
} xml_array;

typedef struct {
  FILE *fp;
  const char *path;
  bool bad;
  int err;
} xml_out;

static void out_printf(xml_out *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void out_printf(xml_out *o, const char *fmt, ...) {
  if (o->bad) return;
  va_list ap;
  va_start(ap, fmt);
  int r = vfprintf(o->fp, fmt, ap);
  va_end(ap);
  if (r < 0) {
    o->bad = true;
    o->err = errno;
  }
}

static void out_bytes(xml_out *o, const void *p, size_t n) {
  if (o->bad || n == 0) return;
  if (fwrite(p, 1, n, o->fp) != n) {
    o->bad = true;
    o->err = errno;
  }
}

/* Finish the file: close it, report the first failed write. */
static int out_close(xml_out *o) {
  int r = fclose(o->fp);
  if (!o->bad && r != 0) {
    o->bad = true;
    o->err = errno;
  }
  if (o->bad) VFB_ERROR(VFB_EIO, "cannot write '%s': %s", o->path, strerror(o->err ? o->err : EIO));
  return VFB_SUCCESS;
}

static void put_u64(unsigned char *p, uint64_t v) { memcpy(p, &v, sizeof v); }

/* Level 0: the byte count and the raw bytes. */
static int encode_raw(xml_array *a) {
  a->enc_len = 8 + a->nbytes;
  a->enc = malloc(a->enc_len);
  if (!a->enc) return VFB_ENOMEM;
  put_u64(a->enc, a->nbytes);
  if (a->nbytes) memcpy(a->enc + 8, a->raw, a->nbytes);
  return VFB_SUCCESS;
}

/* Every array of a file into its VTK binary form: the header and the zlib
 * blocks (rle, zlib), or the byte count and the raw bytes (none). The
 * blocks of all the arrays are compressed in one loop, in parallel when the
 * file holds more than VFB_XML_PARALLEL_BYTES (on a loaded machine the
 * threads of small files wait on each other longer than they work); each
 * block is its own zlib stream, so the bytes do not depend on the threads. */
#define VFB_XML_PARALLEL_BYTES (1u << 20)
static int encode_blocks(xml_array *a, int n, int compression) {
  if (compression == VFB_Z_NONE) {
    for (int k = 0; k < n; k++)
      if (encode_raw(&a[k])) return VFB_ENOMEM;
    return VFB_SUCCESS;
  }
  size_t bound = compressBound(BLOCK_BYTES), nblocks = 0, raw = 0;
  size_t first[MAX_ARRAYS + 1];
  for (int k = 0; k < n; k++) {
    first[k] = nblocks;
    nblocks += (a[k].nbytes + BLOCK_BYTES - 1) / BLOCK_BYTES;
    raw += a[k].nbytes;
  }
  first[n] = nblocks;
  unsigned char *tmp = malloc(nblocks * bound + 1);
  uLongf *clen = calloc(nblocks + 1, sizeof *clen);
  int *owner = malloc((nblocks + 1) * sizeof *owner);
  if (!tmp || !clen || !owner) {
    free(tmp);
    free(clen);
    free(owner);
    return VFB_ENOMEM;
  }
  for (int k = 0; k < n; k++)
    for (size_t b = first[k]; b < first[k + 1]; b++) owner[b] = k;
  int failed = 0;
  long nbl = (long)nblocks;
  int level = compression == VFB_Z_RLE ? 1 : Z_DEFAULT_COMPRESSION;
  int strategy = compression == VFB_Z_RLE ? Z_RLE : Z_DEFAULT_STRATEGY;
  /* one deflate stream a thread, reset for each block */
#pragma omp parallel if (raw > VFB_XML_PARALLEL_BYTES) reduction(| : failed)
  {
    z_stream z;
    memset(&z, 0, sizeof z);
    bool ok = deflateInit2(&z, level, Z_DEFLATED, 15, 8, strategy) == Z_OK;
    if (!ok) failed = 1;
#pragma omp for schedule(dynamic, 1)
    for (long b = 0; b < nbl; b++) {
      const xml_array *x = &a[owner[b]];
      size_t off = ((size_t)b - first[owner[b]]) * BLOCK_BYTES;
      size_t len = x->nbytes - off < BLOCK_BYTES ? x->nbytes - off : BLOCK_BYTES;
      if (!ok || deflateReset(&z) != Z_OK) {
        failed = 1;
        continue;
      }
      z.next_in = x->raw + off;
      z.avail_in = (uInt)len;
      z.next_out = tmp + (size_t)b * bound;
      z.avail_out = (uInt)bound;
      if (deflate(&z, Z_FINISH) != Z_STREAM_END)
        failed = 1;
      else
        clen[b] = (uLongf)(bound - z.avail_out);
    }
    if (ok) deflateEnd(&z);
  }
  for (int k = 0; k < n && !failed; k++) {
    size_t nb = first[k + 1] - first[k], total = 8 * (3 + nb);
    for (size_t b = first[k]; b < first[k + 1]; b++) total += clen[b];
    unsigned char *e = a[k].enc = malloc(total);
    if (!e) {
      failed = 2;
      break;
    }
    put_u64(e, nb);
    put_u64(e + 8, BLOCK_BYTES);
    put_u64(e + 16, a[k].nbytes % BLOCK_BYTES);
    unsigned char *o = e + 8 * (3 + nb);
    for (size_t b = first[k]; b < first[k + 1]; b++) {
      put_u64(e + 8 * (3 + (b - first[k])), clen[b]);
      memcpy(o, tmp + b * bound, clen[b]);
      o += clen[b];
    }
    a[k].enc_len = total;
  }
  free(tmp);
  free(clen);
  free(owner);
  return failed == 2 ? VFB_ENOMEM : failed ? VFB_EIO : VFB_SUCCESS;
}

/* Values of n doubles as the file stores them: a copy in Float32, or the
 * doubles themselves (not copied). */
static int set_values(xml_array *a, const double *v, size_t n, bool f32, unsigned char **owned) {
  *owned = NULL;
  if (!f32) {
    a->type = "Float64";
    a->raw = (const unsigned char *)v;
    a->nbytes = n * sizeof(double);
    return VFB_SUCCESS;
  }
  float *f = malloc(n * sizeof *f + 1);
  if (!f) return VFB_ENOMEM;
  for (size_t i = 0; i < n; i++) f[i] = (float)v[i];
  a->type = "Float32";
  a->raw = (const unsigned char *)f;
  a->nbytes = n * sizeof *f;
  *owned = (unsigned char *)f;
  return VFB_SUCCESS;
}

/* Encode every array and lay out their offsets. */
static int encode_all(xml_array *a, int n, int compression, const char *path) {
  int st = encode_blocks(a, n, compression);
  if (st == VFB_ENOMEM) VFB_ERROR(VFB_ENOMEM, "out of memory writing '%s'", path);
  if (st) VFB_ERROR(VFB_EIO, "cannot write '%s': zlib failed", path);
  size_t off = 0;
  for (int k = 0; k < n; k++) {
    a[k].offset = off;
    off += a[k].enc_len;
  }
  return VFB_SUCCESS;
}

static void free_arrays(xml_array *a, int n, unsigned char **owned) {
  for (int k = 0; k < n; k++) {
    free(a[k].enc);
    free(owned[k]);
  }
}

static void header_open(xml_out *o, const char *type, const vfb_out_format *fmt) {
  out_printf(o,
             "<?xml version=\"1.0\"?>\n<VTKFile type=\"%s\" version=\"1.0\" byte_order=\"%s\" "
             "header_type=\"UInt64\"%s>\n",
             type, little_endian() ? "LittleEndian" : "BigEndian",
             fmt->compression != VFB_Z_NONE ? " compressor=\"vtkZLibDataCompressor\"" : "");
}

/* The XML comment with the title ("--" is not allowed inside one). */
static void title_comment(xml_out *o, const char *title) {
  if (!title || !*title) return;
  char t[256];
  size_t k = 0;
  for (const char *p = title; *p && k + 1 < sizeof t; p++)
    t[k++] = (*p == '-' && (p[1] == '-' || p[1] == 0)) || *p == '<' || *p == '>' ? ' ' : *p;
  t[k] = 0;
  out_printf(o, "<!-- %s -->\n", t);
}

static void array_tag(xml_out *o, const char *indent, const xml_array *a, const char *name,
                      int ncomp, const char *extra) {
  out_printf(o, "%s<DataArray type=\"%s\" Name=\"%s\"", indent, a->type, name);
  if (ncomp > 1) out_printf(o, " NumberOfComponents=\"%d\"", ncomp);
  out_printf(o, "%s format=\"appended\" offset=\"%zu\"/>\n", extra ? extra : "", a->offset);
}

static void appended_block(xml_out *o, const xml_array *a, int n) {
  out_printf(o, "  <AppendedData encoding=\"raw\">\n   _");
  for (int k = 0; k < n; k++) out_bytes(o, a[k].enc, a[k].enc_len);
  out_printf(o, "\n  </AppendedData>\n</VTKFile>\n");
}

int vfb_vti_write(const char *path, const vfb_field2d *f, const char *title,
                  const vfb_out_format *fmt) {
  if (f->nfields < 0 || f->nfields > 8)
    VFB_ERROR(VFB_EINVAL, "'%s': %d fields; allowed: 0 to 8", path, f->nfields);
  size_t n = (size_t)f->nx * (size_t)f->nz;
  xml_array a[9];
  unsigned char *owned[9] = {0};
  memset(a, 0, sizeof a);
  a[0].type = "Float64"; /* TimeValue: always the exact double */
  a[0].raw = (const unsigned char *)&f->time;
  a[0].nbytes = sizeof f->time;
  int na = 1, st = VFB_SUCCESS;
  for (int k = 0; k < f->nfields && !st; k++, na++)
    st = set_values(&a[na], f->data[k], n, fmt->float32, &owned[na]);
  if (st) {
    free_arrays(a, na, owned);
    VFB_ERROR(VFB_ENOMEM, "out of memory writing '%s'", path);
  }
  if ((st = encode_all(a, na, fmt->compression, path))) {
    free_arrays(a, na, owned);
    return st;
  }
  xml_out o = {fopen(path, "wb"), path, false, 0};
  if (!o.fp) {
    int e = errno;
    free_arrays(a, na, owned);
    VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(e));
  }
  header_open(&o, "ImageData", fmt);
  title_comment(&o, title);
  out_printf(&o,
             "  <ImageData WholeExtent=\"0 %d 0 %d 0 0\" Origin=\"%.17g %.17g 0\" "
             "Spacing=\"%.17g %.17g 1\">\n",
             f->nx, f->nz, f->x0, f->z0, f->dx, f->dz);
  out_printf(&o, "    <FieldData>\n");
  array_tag(&o, "      ", &a[0], "TimeValue", 1, " NumberOfTuples=\"1\"");
  out_printf(&o, "    </FieldData>\n    <Piece Extent=\"0 %d 0 %d 0 0\">\n", f->nx, f->nz);
  out_printf(&o, "      <PointData>\n      </PointData>\n");
  if (f->nfields)
    out_printf(&o, "      <CellData Scalars=\"%s\">\n", f->names[0]);
  else
    out_printf(&o, "      <CellData>\n");
  for (int k = 0; k < f->nfields; k++) array_tag(&o, "        ", &a[k + 1], f->names[k], 1, NULL);
  out_printf(&o, "      </CellData>\n    </Piece>\n  </ImageData>\n");
  appended_block(&o, a, na);
  free_arrays(a, na, owned);
  return out_close(&o);
}

int vfb_vtp_write(const char *path, const vfb_vtp_data *d, const vfb_out_format *fmt) {
  if (d->narrays < 0 || d->narrays > VFB_VTP_MAX_ARRAYS || d->n < 0)
    VFB_ERROR(VFB_EINVAL, "'%s': %d points, %d arrays; allowed: n >= 0, 0 to %d arrays", path, d->n,
              d->narrays, VFB_VTP_MAX_ARRAYS);
  size_t n = (size_t)d->n;
  enum { NA = VFB_VTP_MAX_ARRAYS + 4 };
  xml_array a[NA];
  unsigned char *owned[NA] = {0};
  memset(a, 0, sizeof a);
  a[0].type = "Float64";
  a[0].raw = (const unsigned char *)&d->time;
  a[0].nbytes = sizeof d->time;
  int st = set_values(&a[1], d->points, 3 * n, fmt->float32, &owned[1]);
  int na = 2;
  for (int k = 0; k < d->narrays && !st; k++, na++)
    st = set_values(&a[na], d->data[k], n * (size_t)d->ncomp[k], fmt->float32, &owned[na]);
  /* one vertex per point: connectivity 0..n-1, offsets 1..n */
  int64_t *conn = st ? NULL : malloc(2 * n * sizeof *conn + 1);
  if (st || !conn) {
    free(conn);
    free_arrays(a, na, owned);
    VFB_ERROR(VFB_ENOMEM, "out of memory writing '%s'", path);
  }
  for (size_t i = 0; i < n; i++) {
    conn[i] = (int64_t)i;
    conn[n + i] = (int64_t)i + 1;
  }
  int ic = na;
  a[na].type = "Int64";
  a[na].raw = (const unsigned char *)conn;
  a[na++].nbytes = n * sizeof *conn;
  a[na].type = "Int64";
  a[na].raw = (const unsigned char *)(conn + n);
  a[na++].nbytes = n * sizeof *conn;
  st = encode_all(a, na, fmt->compression, path);
  if (!st) {
    xml_out o = {fopen(path, "wb"), path, false, 0};
    if (!o.fp) {
      int e = errno;
      free(conn);
      free_arrays(a, na, owned);
      VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(e));
    }
    header_open(&o, "PolyData", fmt);
    out_printf(&o, "  <PolyData>\n    <FieldData>\n");
    array_tag(&o, "      ", &a[0], "TimeValue", 1, " NumberOfTuples=\"1\"");
    out_printf(&o,
               "    </FieldData>\n    <Piece NumberOfPoints=\"%d\" NumberOfVerts=\"%d\" "
               "NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
               d->n, d->n);
    out_printf(&o, "      <PointData>\n");
    for (int k = 0; k < d->narrays; k++)
      array_tag(&o, "        ", &a[k + 2], d->names[k], d->ncomp[k], NULL);
    out_printf(&o, "      </PointData>\n      <Points>\n");
    array_tag(&o, "        ", &a[1], "Points", 3, NULL);
    out_printf(&o, "      </Points>\n      <Verts>\n");
    array_tag(&o, "        ", &a[ic], "connectivity", 1, NULL);
    array_tag(&o, "        ", &a[ic + 1], "offsets", 1, NULL);
    out_printf(&o, "      </Verts>\n    </Piece>\n  </PolyData>\n");
    appended_block(&o, a, na);
    st = out_close(&o);
  }
  free(conn);
  free_arrays(a, na, owned);
  return st;
}

/* ---------------------------------------------------------------------- */
/* Reading                                                                 */

typedef struct {
  const char *path;
  unsigned char *buf; /* the whole file, 0-terminated */
  size_t len;
  size_t xml_end;  /* the '<' of <AppendedData */
  size_t data0;    /* the byte after '_' */
  bool compressed; /* vtkZLibDataCompressor */
  bool u64;        /* header_type UInt64 (else UInt32) */
} xml_file;

#define XML_FAIL(x, ...)                                                                           \
  do {                                                                                             \
    char m_[768];                                                                                  \
    snprintf(m_, sizeof m_, __VA_ARGS__);                                                          \
    vfb_error_set("%s: %s", (x)->path, m_);                                                        \
    return VFB_EINVAL;                                                                             \
  } while (0)

/* The value of attribute `name` in the tag [tag, end): copied into val. */
static bool attr(const char *tag, const char *end, const char *name, char *val, size_t n) {
  size_t m = strlen(name);
  for (const char *p = tag + 1; p + m + 2 < end; p++) {
    if ((p[-1] == ' ' || p[-1] == '\n' || p[-1] == '\t') && !strncmp(p, name, m) && p[m] == '=' &&
        (p[m + 1] == '"' || p[m + 1] == '\'')) {
      char q = p[m + 1];
      const char *v = p + m + 2, *e = v;
      while (e < end && *e != q) e++;
      if (e >= end) return false;
      size_t l = (size_t)(e - v) < n - 1 ? (size_t)(e - v) : n - 1;
      memcpy(val, v, l);
      val[l] = 0;
      return true;
    }
  }
  return false;
}

static int xml_load(const char *path, xml_file *x, const char *type) {
  memset(x, 0, sizeof *x);
  x->path = path;
  FILE *fp = fopen(path, "rb");
  if (!fp)
    VFB_ERROR(VFB_EINVAL, "%s: cannot open: %s; allowed: a readable VTK XML file", path,
              strerror(errno));
  long len = -1;
  if (fseek(fp, 0, SEEK_END) == 0) len = ftell(fp);
  if (len < 0 || fseek(fp, 0, SEEK_SET) != 0) {
    fclose(fp);
    VFB_ERROR(VFB_EINVAL, "%s: cannot read its size", path);
  }
  x->buf = malloc((size_t)len + 1);
  if (!x->buf) {
    fclose(fp);
    VFB_ERROR(VFB_ENOMEM, "%s: out of memory", path);
  }
  x->len = fread(x->buf, 1, (size_t)len, fp);
  fclose(fp);
  x->buf[x->len] = 0;
  if (x->len != (size_t)len) XML_FAIL(x, "short read");
  const char *s = (const char *)x->buf;
  const char *vf = strstr(s, "<VTKFile");
  if (!vf) XML_FAIL(x, "not a VTK XML file; allowed: a file with a <VTKFile> element");
  const char *vfe = strchr(vf, '>');
  if (!vfe) XML_FAIL(x, "unterminated <VTKFile> tag");
  char v[64];
  if (!attr(vf, vfe, "type", v, sizeof v) || strcmp(v, type))
    XML_FAIL(x, "VTKFile type '%s'; allowed: %s", v, type);
  if (attr(vf, vfe, "byte_order", v, sizeof v) &&
      strcmp(v, little_endian() ? "LittleEndian" : "BigEndian"))
    XML_FAIL(x, "byte_order %s; allowed: this machine's", v);
  x->u64 = attr(vf, vfe, "header_type", v, sizeof v) && !strcmp(v, "UInt64");
  if (attr(vf, vfe, "header_type", v, sizeof v) && strcmp(v, "UInt64") && strcmp(v, "UInt32"))
    XML_FAIL(x, "header_type %s; allowed: UInt32 or UInt64", v);
  if (attr(vf, vfe, "compressor", v, sizeof v)) {
    if (strcmp(v, "vtkZLibDataCompressor"))
      XML_FAIL(x, "compressor %s; allowed: vtkZLibDataCompressor or none", v);
    x->compressed = true;
  }
  const char *ad = strstr(vfe, "<AppendedData");
  if (!ad) XML_FAIL(x, "no <AppendedData>; allowed: format=\"appended\" arrays (as vfb writes)");
  const char *ade = strchr(ad, '>');
  if (!ade) XML_FAIL(x, "unterminated <AppendedData> tag");
  if (!attr(ad, ade, "encoding", v, sizeof v) || strcmp(v, "raw"))
    XML_FAIL(x, "AppendedData encoding '%s'; allowed: raw", v);
  const char *us = strchr(ade, '_');
  if (!us) XML_FAIL(x, "no '_' opening the appended data");
  x->xml_end = (size_t)(ad - s);
  x->data0 = (size_t)(us - s) + 1;
  return VFB_SUCCESS;
}

static uint64_t get_word(const xml_file *x, size_t at) {
  if (x->u64) {
    uint64_t v;
    memcpy(&v, x->buf + at, 8);
    return v;
  }
  uint32_t v;
  memcpy(&v, x->buf + at, 4);
  return v;
}

/* Decode the array at `offset` into *out (malloc'd, *nbytes long). */
static int decode(const xml_file *x, uint64_t offset, unsigned char **out, size_t *nbytes) {
  *out = NULL;
  size_t w = x->u64 ? 8 : 4, at = x->data0 + (size_t)offset;
  if (offset > x->len || at + 3 * w > x->len)
    XML_FAIL(x, "array offset %llu is past the end", (unsigned long long)offset);
  if (!x->compressed) {
    uint64_t nb = get_word(x, at);
    if (nb > x->len - at - w)
      XML_FAIL(x, "array at offset %llu: truncated data", (unsigned long long)offset);
    *out = malloc((size_t)nb + 1);
    if (!*out) VFB_ERROR(VFB_ENOMEM, "%s: out of memory", x->path);
    memcpy(*out, x->buf + at + w, (size_t)nb);
    *nbytes = (size_t)nb;
    return VFB_SUCCESS;
  }
  uint64_t nb = get_word(x, at), bs = get_word(x, at + w), last = get_word(x, at + 2 * w);
  if (nb > (x->len - at) / w || bs == 0 || bs > (1u << 30) || last > bs)
    XML_FAIL(x, "array at offset %llu: bad compression header", (unsigned long long)offset);
  size_t total = nb == 0 ? 0 : (size_t)((nb - 1) * bs + (last ? last : bs));
  size_t cat = at + (size_t)(3 + nb) * w;
  if (cat > x->len)
    XML_FAIL(x, "array at offset %llu: truncated header", (unsigned long long)offset);
  unsigned char *o = malloc(total + 1);
  if (!o) VFB_ERROR(VFB_ENOMEM, "%s: out of memory", x->path);
  size_t done = 0;
  for (uint64_t b = 0; b < nb; b++) {
    uint64_t cl = get_word(x, at + (size_t)(3 + b) * w);
    if (cl > x->len - cat) {
      free(o);
      XML_FAIL(x, "array at offset %llu: block %llu is truncated", (unsigned long long)offset,
               (unsigned long long)b);
    }
    uLongf ul = (uLongf)(b + 1 < nb || !last ? bs : last);
    uLongf want = ul;
    if (uncompress(o + done, &ul, x->buf + cat, (uLong)cl) != Z_OK || ul != want) {
      free(o);
      XML_FAIL(x, "array at offset %llu: block %llu does not decompress",
               (unsigned long long)offset, (unsigned long long)b);
    }
    done += ul;
    cat += (size_t)cl;
  }
  *out = o;
  *nbytes = total;
  return VFB_SUCCESS;
}

/* One DataArray tag: where it sits and what it holds. */
typedef struct {
  char section[16]; /* FieldData, CellData, PointData, Points, Verts */
  char name[32];
  char type[16];
  int ncomp;
  uint64_t offset;
} xml_tag;

/* Every DataArray of the XML part, with the element it sits in, and the
 * attributes of the first tag named `want` (e.g. "ImageData") in want_attr. */
static int scan_tags(const xml_file *x, xml_tag *tags, int *ntags, const char *want,
                     const char **want_tag, const char **want_end) {
  const char *s = (const char *)x->buf, *end = s + x->xml_end;
  char section[16] = "";
  *ntags = 0;
  *want_tag = *want_end = NULL;
  for (const char *p = strchr(s, '<'); p && p < end; p = strchr(p + 1, '<')) {
    if (p[1] == '?' || p[1] == '!') continue;
    const char *e = strchr(p, '>');
    if (!e || e > end) XML_FAIL(x, "unterminated tag");
    bool closing = p[1] == '/';
    const char *nm = p + 1 + closing;
    size_t nl = strcspn(nm, " \t\n/>");
    if (!closing && want && nl == strlen(want) && !strncmp(nm, want, nl) && !*want_tag) {
      *want_tag = p;
      *want_end = e;
    }
    static const char *const sections[] = {"FieldData", "CellData", "PointData", "Points", "Verts"};
    for (size_t k = 0; k < sizeof sections / sizeof sections[0]; k++)
      if (nl == strlen(sections[k]) && !strncmp(nm, sections[k], nl)) {
        if (closing || e[-1] == '/')
          section[0] = 0;
        else
          snprintf(section, sizeof section, "%s", sections[k]);
      }
    if (!closing && nl == 9 && !strncmp(nm, "DataArray", 9)) {
      if (*ntags >= MAX_ARRAYS) XML_FAIL(x, "more than %d arrays", MAX_ARRAYS);
      xml_tag *t = &tags[(*ntags)++];
      memset(t, 0, sizeof *t);
      snprintf(t->section, sizeof t->section, "%s", section);
      char v[64];
      if (!attr(p, e, "Name", t->name, sizeof t->name)) snprintf(t->name, sizeof t->name, "?");
      if (!attr(p, e, "type", t->type, sizeof t->type))
        XML_FAIL(x, "array %s has no type", t->name);
      if (!attr(p, e, "format", v, sizeof v) || strcmp(v, "appended"))
        XML_FAIL(x, "array %s: format '%s'; allowed: appended", t->name, v);
      if (!attr(p, e, "offset", v, sizeof v)) XML_FAIL(x, "array %s has no offset", t->name);
      t->offset = strtoull(v, NULL, 10);
      t->ncomp = attr(p, e, "NumberOfComponents", v, sizeof v) ? atoi(v) : 1;
      if (t->ncomp < 1 || t->ncomp > 9)
        XML_FAIL(x, "array %s: %d components; allowed: 1 to 9", t->name, t->ncomp);
    }
  }
  return VFB_SUCCESS;
}

/* The values of tag t as doubles; exactly `count` of them (0: any, *got set). */
static int read_values(const xml_file *x, const xml_tag *t, size_t count, double **out,
                       size_t *got) {
  unsigned char *raw;
  size_t nb;
  VFB_TRY(decode(x, t->offset, &raw, &nb));
  size_t w = !strcmp(t->type, "Float64") || !strcmp(t->type, "Int64")   ? 8
             : !strcmp(t->type, "Float32") || !strcmp(t->type, "Int32") ? 4
                                                                        : 0;
  if (!w) {
    free(raw);
    XML_FAIL(x, "array %s: type %s; allowed: Float64, Float32, Int64, Int32", t->name, t->type);
  }
  size_t n = nb / w;
  if (nb % w || (count && n != count)) {
    free(raw);
    XML_FAIL(x, "array %s holds %zu values; expected %zu", t->name, nb / w, count);
  }
  double *d = malloc(n * sizeof *d + 1);
  if (!d) {
    free(raw);
    VFB_ERROR(VFB_ENOMEM, "%s: out of memory", x->path);
  }
  for (size_t i = 0; i < n; i++) {
    const unsigned char *p = raw + i * w;
    if (!strcmp(t->type, "Float64"))
      memcpy(&d[i], p, 8);
    else if (!strcmp(t->type, "Float32")) {
      float f;
      memcpy(&f, p, 4);
      d[i] = f;
    } else if (w == 8) {
      int64_t v;
      memcpy(&v, p, 8);
      d[i] = (double)v;
    } else {
      int32_t v;
      memcpy(&v, p, 4);
      d[i] = v;
    }
  }
  free(raw);
  *out = d;
  if (got) *got = n;
  return VFB_SUCCESS;
}

static int read_time(const xml_file *x, const xml_tag *tags, int nt, double *time) {
  for (int k = 0; k < nt; k++)
    if (!strcmp(tags[k].section, "FieldData") &&
        (!strcmp(tags[k].name, "TimeValue") || !strcmp(tags[k].name, "TIME"))) {
      double *v;
      VFB_TRY(read_values(x, &tags[k], 1, &v, NULL));
      *time = v[0];
      free(v);
      return VFB_SUCCESS;
    }
  XML_FAIL(x, "no TimeValue field data; allowed: a FieldData array TimeValue (the time in s)");
}

int vfb_vti_read(const char *path, vfb_field2d *f) {
  memset(f, 0, sizeof *f);
  xml_file x;
  int st = xml_load(path, &x, "ImageData");
  xml_tag tags[MAX_ARRAYS];
  int nt = 0;
  const char *it = NULL, *ie = NULL;
  if (!st) st = scan_tags(&x, tags, &nt, "ImageData", &it, &ie);
  char v[256];
  int ext[6] = {0};
  double org[3] = {0, 0, 0}, sp[3] = {1, 1, 1};
  if (!st &&
      (!it || !attr(it, ie, "WholeExtent", v, sizeof v) ||
       sscanf(v, "%d %d %d %d %d %d", &ext[0], &ext[1], &ext[2], &ext[3], &ext[4], &ext[5]) != 6 ||
       ext[1] - ext[0] < 1 || ext[3] - ext[2] < 1 || ext[4] != ext[5])) {
    vfb_error_set("%s: bad or missing WholeExtent; allowed: \"0 nx 0 nz 0 0\" with nx, nz >= 1",
                  path);
    st = VFB_EINVAL;
  }
  if (!st && attr(it, ie, "Origin", v, sizeof v) &&
      sscanf(v, "%lf %lf %lf", &org[0], &org[1], &org[2]) != 3) {
    vfb_error_set("%s: bad Origin; allowed: three numbers", path);
    st = VFB_EINVAL;
  }
  if (!st && attr(it, ie, "Spacing", v, sizeof v) &&
      (sscanf(v, "%lf %lf %lf", &sp[0], &sp[1], &sp[2]) != 3 || !(sp[0] > 0) || !(sp[1] > 0))) {
    vfb_error_set("%s: bad Spacing; allowed: three positive numbers", path);
    st = VFB_EINVAL;
  }
  if (!st) st = read_time(&x, tags, nt, &f->time);
  f->nx = ext[1] - ext[0];
  f->nz = ext[3] - ext[2];
  size_t n = (size_t)f->nx * (size_t)f->nz;
  for (int k = 0; k < nt && !st; k++) {
    if (strcmp(tags[k].section, "CellData")) continue;
    if (tags[k].ncomp != 1) continue; /* vectors: not a vfb field */
    if (f->nfields >= 8) {
      vfb_error_set("%s: more than 8 cell fields", path);
      st = VFB_EINVAL;
      break;
    }
    st = read_values(&x, &tags[k], n, &f->data[f->nfields], NULL);
    if (!st) snprintf(f->names[f->nfields++], sizeof f->names[0], "%.31s", tags[k].name);
  }
  if (!st && !f->nfields) {
    vfb_error_set("%s: no cell field; allowed: at least eps_s as CellData", path);
    st = VFB_EINVAL;
  }
  free(x.buf);
  if (st) {
    vfb_vtk_free(f);
    return st;
  }
  f->dx = sp[0];
  f->dz = sp[1];
  f->x0 = org[0];
  f->z0 = org[1];
  return VFB_SUCCESS;
}

void vfb_vtp_free(vfb_vtp_data *d) {
  free(d->points);
  d->points = NULL;
  for (int k = 0; k < d->narrays && k < VFB_VTP_MAX_ARRAYS; k++) {
    free(d->data[k]);
    d->data[k] = NULL;
  }
  d->narrays = 0;
}

int vfb_vtp_index(const vfb_vtp_data *d, const char *name) {
  for (int k = 0; k < d->narrays; k++)
    if (!strcmp(d->names[k], name)) return k;
  return -1;
}

int vfb_vtp_read(const char *path, vfb_vtp_data *d) {
  memset(d, 0, sizeof *d);
  xml_file x;
  int st = xml_load(path, &x, "PolyData");
  xml_tag tags[MAX_ARRAYS];
  int nt = 0;
  const char *pt = NULL, *pe = NULL;
  if (!st) st = scan_tags(&x, tags, &nt, "Piece", &pt, &pe);
  char v[64];
  long np = -1;
  if (!st &&
      (!pt || !attr(pt, pe, "NumberOfPoints", v, sizeof v) || (np = atol(v)) < 0 || np > INT_MAX)) {
    vfb_error_set("%s: no NumberOfPoints in <Piece>; allowed: a PolyData piece", path);
    st = VFB_EINVAL;
  }
  if (!st) st = read_time(&x, tags, nt, &d->time);
  d->n = (int)np;
  for (int k = 0; k < nt && !st; k++) {
    const xml_tag *t = &tags[k];
    size_t want = (size_t)np * (size_t)t->ncomp;
    if (!strcmp(t->section, "Points")) {
      if (t->ncomp != 3) {
        vfb_error_set("%s: Points with %d components; allowed: 3", path, t->ncomp);
        st = VFB_EINVAL;
      } else {
        free(d->points);
        st = read_values(&x, t, want, &d->points, NULL);
      }
    } else if (!strcmp(t->section, "PointData")) {
      if (d->narrays >= VFB_VTP_MAX_ARRAYS) continue;
      st = read_values(&x, t, want, &d->data[d->narrays], NULL);
      if (!st) {
        snprintf(d->names[d->narrays], sizeof d->names[0], "%.31s", t->name);
        d->ncomp[d->narrays++] = t->ncomp;
      }
    }
  }
  if (!st && np > 0 && !d->points) {
    vfb_error_set("%s: no Points array; allowed: a PolyData piece with Points", path);
    st = VFB_EINVAL;
  }
  free(x.buf);
  if (st) vfb_vtp_free(d);
  return st;
}

/* ---------------------------------------------------------------------- */
/* Collections                                                             */

static const char PVD_TAIL[] = "  </Collection>\n</VTKFile>\n";

/* Write the closing tags and step back before them. */
static int pvd_tail(FILE *fp) {
  long len = (long)sizeof PVD_TAIL - 1;
  if (fputs(PVD_TAIL, fp) < 0 || fflush(fp) != 0 || fseek(fp, -len, SEEK_CUR) != 0) return -1;
  return 0;
}

static int pvd_entry(FILE *fp, const char *file, const char *time_text) {
  return fprintf(fp, "    <DataSet timestep=\"%s\" group=\"\" part=\"0\" file=\"%s\"/>\n",
                 time_text, file) < 0
             ? -1
             : 0;
}

FILE *vfb_pvd_open(const char *path, const char *index_path, const char *ext) {
  FILE *fp = fopen(path, "w");
  if (!fp) {
    vfb_error_set("cannot write '%s': %s", path, strerror(errno));
    return NULL;
  }
  int bad = fprintf(fp,
                    "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" "
                    "byte_order=\"%s\" header_type=\"UInt64\">\n  <Collection>\n",
                    little_endian() ? "LittleEndian" : "BigEndian") < 0;
  FILE *idx = index_path ? fopen(index_path, "r") : NULL;
  char line[1024];
  while (idx && !bad && fgets(line, sizeof line, idx)) {
    char name[512], t[64];
    if (line[0] == '#' || sscanf(line, "%511s %63s", name, t) != 2 || !ends_with(name, ext))
      continue;
    bad = pvd_entry(fp, name, t) < 0;
  }
  if (idx) fclose(idx);
  if (!bad) bad = pvd_tail(fp) < 0;
  if (bad) {
    vfb_error_set("cannot write '%s': %s", path, strerror(errno ? errno : EIO));
    fclose(fp);
    return NULL;
  }
  return fp;
}

int vfb_pvd_add(FILE *pvd, const char *file, double time) {
  char t[64];
  snprintf(t, sizeof t, "%.9g", time);
  if (pvd_entry(pvd, file, t) < 0 || pvd_tail(pvd) < 0)
    VFB_ERROR(VFB_EIO, "cannot write the collection (.pvd) entry of '%s': %s", file,
              strerror(errno ? errno : EIO));
  return VFB_SUCCESS;
}

int vfb_pvd_close(FILE *pvd) {
  if (fclose(pvd) != 0)
    VFB_ERROR(VFB_EIO, "cannot close the collection (.pvd): %s", strerror(errno));
  return VFB_SUCCESS;
}

/* ---------------------------------------------------------------------- */
/* Series                                                                  */

int vfb_series_open_format(vfb_series *s, const char *dir, bool append, const vfb_out_format *fmt) {
  VFB_TRY(vfb_series_open(s, dir, append));
  if (!fmt || !fmt->xml) return VFB_SUCCESS;
  s->xml = true;
  s->float32 = fmt->float32;
  s->compression = fmt->compression;
  char pvd[4200], idx[4200];
  snprintf(pvd, sizeof pvd, "%s/fields.pvd", dir);
  snprintf(idx, sizeof idx, "%s/index.txt", dir);
  if (fflush(s->index) != 0) VFB_ERROR(VFB_EIO, "cannot write '%s': %s", idx, strerror(errno));
  s->pvd = vfb_pvd_open(pvd, append ? idx : NULL, ".vti");
  if (!s->pvd) {
    vfb_series_close(s);
    return VFB_EIO;
  }
  return VFB_SUCCESS;
}

int vfb_series_write_xml(vfb_series *s, const vfb_field2d *f, const char *title) {
  char name[64], path[4200];
  snprintf(name, sizeof name, "%05d.vti", s->count);
  snprintf(path, sizeof path, "%s/%s", s->dir, name);
  vfb_out_format fmt = {true, s->float32, s->compression};
  VFB_TRY(vfb_vti_write(path, f, title, &fmt));
  if (fprintf(s->index, "%s %.9g\n", name, f->time) < 0 || fflush(s->index) != 0)
    VFB_ERROR(VFB_EIO, "cannot write '%s/index.txt': %s", s->dir, strerror(errno));
  if (s->pvd) VFB_TRY(vfb_pvd_add(s->pvd, name, f->time));
  s->count++;
  return VFB_SUCCESS;
}
