/**
 * # tfm2d: Checkpoints of the whole state, bit for bit
 * (the algorithm: tfm2d.h)
 */
#include "tfm2d/tfm2d_internal.h"

#include "core/checkpoint.h"

/* ------------------------------------------------------------ checkpoints */
#include <errno.h>
#include <stdint.h>
#include <sys/stat.h>

#define CKPT_MAGIC_V3 0x7466326f /* "tf2o": format 3, with the scene identity, size, checksum */
#define CKPT_MAGIC    0x7466326e /* "tf2n": format 2 (the pressure of the previous step), read */
#define CKPT_MAGIC_V1 0x7466326d /* "tf2m": the first format, still read */
#define CKPT_VERSION  3

/* Move n items of `size` bytes to (write) or from (read) the file. */
static bool ckpt_xfer(void *p, size_t size, size_t n, FILE *f, bool write) {
  /* a checkpoint file is opened either to read or to write, never both */
  // cppcheck-suppress IOWithoutPositioning
  return (write ? fwrite(p, size, n, f) : fread(p, size, n, f)) == n;
}

/* Everything after the header (magic, dims), in one order for both ways:
 * the clock and counters, the state fields, the face fractions (they decide
 * the CFL of the next step) and the caller's extra bytes. */
static bool ckpt_body(vfb_tfm2d *S, FILE *f, bool write, void *extra, size_t extra_n, bool v1) {
  bool ok = ckpt_xfer(&S->t, sizeof S->t, 1, f, write);
  ok = ok && ckpt_xfer(&S->dt, sizeof S->dt, 1, f, write);
  ok = ok && ckpt_xfer(&S->steps, sizeof S->steps, 1, f, write);
  ok = ok && ckpt_xfer(&S->rejected, sizeof S->rejected, 1, f, write);
  ok = ok && ckpt_xfer(&S->mg_iterations_all, sizeof S->mg_iterations_all, 1, f, write);
  ok = ok && ckpt_xfer(&S->solids_volume0, sizeof S->solids_volume0, 1, f, write);
  for (int k = 0; ok && k < NSTATE_ALL; k++) {
    vfb_field_kind kind;
    double **fp = tfm2d_state_field(S, k, &kind);
    ok = ckpt_xfer(*fp, sizeof(double), vfb_grid2d_size(&S->g, kind), f, write);
  }
  ok = ok && ckpt_xfer(S->ex, sizeof(double), vfb_grid2d_size(&S->g, VFB_FIELD_XFACE), f, write);
  ok = ok && ckpt_xfer(S->ez, sizeof(double), vfb_grid2d_size(&S->g, VFB_FIELD_ZFACE), f, write);
  /* the pressure of the step before and its dt (the extrapolated first
     guess); a checkpoint of the first format (v1) has neither: the next
     step then starts from p^n */
  if (v1) {
    S->dt_prev = 0;
  } else {
    ok = ok && ckpt_xfer(&S->dt_prev, sizeof S->dt_prev, 1, f, write);
    ok = ok &&
         ckpt_xfer(S->p_prev, sizeof(double), vfb_grid2d_size(&S->g, VFB_FIELD_CELL), f, write);
  }
  if (ok && extra_n) ok = ckpt_xfer(extra, 1, extra_n, f, write);
  return ok;
}

/* Format 3: this header, the identity text (id_len bytes), the body of
 * ckpt_body, and the FNV-1a checksum (8 bytes) of everything before it. */
typedef struct {
  uint32_t magic, version;
  int32_t nx, nz;
  uint32_t nstate, id_len;
  uint64_t extra_n, size, id_hash; /* size: of the whole file */
} ckpt_header;

int vfb_tfm2d_checkpoint_write(const vfb_tfm2d *S, const char *path, const void *extra,
                               size_t extra_n) {
  char *body = NULL;
  size_t body_n = 0;
  FILE *m = open_memstream(&body, &body_n);
  if (!m) VFB_ERROR(VFB_ENOMEM, "out of memory writing checkpoint '%s'", path);
  /* the body only reads S when writing: the casts drop const for the shared code */
  bool ok = ckpt_body((vfb_tfm2d *)S, m, true, (void *)extra, extra_n, false);
  if (fclose(m) != 0 || !ok) {
    free(body);
    VFB_ERROR(VFB_ENOMEM, "out of memory writing checkpoint '%s'", path);
  }
  const char *id = S->identity ? S->identity : "";
  ckpt_header h = {CKPT_MAGIC_V3,        CKPT_VERSION, S->P.nx, S->P.nz, (uint32_t)NSTATE_ALL,
                   (uint32_t)strlen(id), extra_n,      0,       0};
  h.size = sizeof h + h.id_len + body_n + sizeof(uint64_t);
  h.id_hash = vfb_hash64(id, h.id_len, VFB_HASH64_INIT);
  uint64_t sum = vfb_hash64(&h, sizeof h, VFB_HASH64_INIT);
  sum = vfb_hash64(id, h.id_len, sum);
  sum = vfb_hash64(body, body_n, sum);
  /* a temporary renamed only when complete: a failed write keeps the last checkpoint */
  char tmp[4200];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *f = fopen(tmp, "wb");
  if (!f) {
    int e = errno;
    free(body);
    VFB_ERROR(VFB_EIO, "cannot write checkpoint '%s': %s", tmp, strerror(e));
  }
  ok = fwrite(&h, sizeof h, 1, f) == 1 && fwrite(id, 1, h.id_len, f) == h.id_len &&
       fwrite(body, 1, body_n, f) == body_n && fwrite(&sum, sizeof sum, 1, f) == 1;
  free(body);
  int e = ok && !ferror(f) ? 0 : (errno ? errno : EIO);
  if (fclose(f) != 0 && !e) e = errno ? errno : EIO;
  if (e) {
    remove(tmp);
    VFB_ERROR(VFB_EIO, "cannot write checkpoint '%s': %s", tmp, strerror(e));
  }
  if (rename(tmp, path)) {
    e = errno;
    remove(tmp);
    VFB_ERROR(VFB_EIO, "cannot rename checkpoint to '%s': %s", path, strerror(e));
  }
  return VFB_SUCCESS;
}

/* The bytes of the body of a grid (v1: without dt_prev and p_prev). */
static size_t ckpt_body_bytes(const vfb_grid2d *g, int nstate, size_t extra_n, bool v1) {
  size_t n = 3 * sizeof(double) + 3 * sizeof(long);
  size_t cell = vfb_grid2d_size(g, VFB_FIELD_CELL), xf = vfb_grid2d_size(g, VFB_FIELD_XFACE),
         zf = vfb_grid2d_size(g, VFB_FIELD_ZFACE);
  n += sizeof(double) * (2 * cell + 3 * xf + 3 * zf + (nstate > 8 ? cell : 0) + xf + zf);
  if (!v1) n += sizeof(double) * (1 + cell);
  return n + extra_n;
}

/* The first interior value of field f (kind k) outside [lo, hi] or not
 * finite: 1 and (i, j, value); 0 if none. */
static int ckpt_bad_value(const vfb_grid2d *g, vfb_field_kind k, const double *f, double lo,
                          double hi, int *bi, int *bj, double *bv) {
  for (int j = 0; j < vfb_grid2d_rows(g, k); j++)
    for (int i = 0; i < g->nx; i++) {
      double v;
      memcpy(&v, f + vfb_grid2d_at(g, i, j), sizeof v);
      if (!isfinite(v) || v < lo || v > hi) {
        *bi = i;
        *bj = j;
        *bv = v;
        return 1;
      }
    }
  return 0;
}

/* Check a checkpoint body in memory: the clock and counters, every state
 * field finite and eps_s, Theta, the face fractions in range. */
static int ckpt_check_body(const char *path, const vfb_grid2d *g, int nstate, const char *b,
                           bool v1, double *t_out) {
  static const char *const names[] = {"eps_s", "p_g", "u_s", "u_g",  "J_x",
                                      "w_s",   "w_g", "J_z", "theta"};
  double t, dt, vol0;
  long cnt[3];
  memcpy(&t, b, sizeof t);
  memcpy(&dt, b + 8, sizeof dt);
  memcpy(cnt, b + 16, sizeof cnt);
  memcpy(&vol0, b + 16 + sizeof cnt, sizeof vol0);
  if (!isfinite(t) || t < 0 || t > 1e9)
    VFB_ERROR(VFB_EINVAL,
              "%s: the checkpoint's time %g s is not a time of a run; allowed: a "
              "finite time >= 0",
              path, t);
  if (!isfinite(dt) || !(dt > 0) || dt > 1e3)
    VFB_ERROR(VFB_EINVAL, "%s: the checkpoint's time step %g s is not finite and > 0", path, dt);
  if (cnt[0] < 0 || cnt[1] < 0 || cnt[2] < 0)
    VFB_ERROR(VFB_EINVAL, "%s: the checkpoint's step counts are negative", path);
  if (!isfinite(vol0) || !(vol0 > 0))
    VFB_ERROR(VFB_EINVAL, "%s: the checkpoint's solids volume %g is not finite and > 0", path,
              vol0);
  const char *p = b + 24 + sizeof cnt;
  vfb_field_kind kinds[9] = {VFB_FIELD_CELL,  VFB_FIELD_CELL,  VFB_FIELD_XFACE,
                             VFB_FIELD_XFACE, VFB_FIELD_XFACE, VFB_FIELD_ZFACE,
                             VFB_FIELD_ZFACE, VFB_FIELD_ZFACE, VFB_FIELD_CELL};
  int bi, bj;
  double bv;
  for (int k = 0; k < nstate + 2; k++) {
    vfb_field_kind kind = k < nstate ? kinds[k] : k == nstate ? VFB_FIELD_XFACE : VFB_FIELD_ZFACE;
    const char *name = k < nstate    ? names[k]
                       : k == nstate ? "eps_s of the x faces"
                                     : "eps_s of the z faces";
    /* eps_s and the face fractions in [0, 1] (the solver's round-off below 0 allowed);
       Theta >= 0; the rest only finite */
    bool frac = k == 0 || k >= nstate;
    double lo = frac ? -1e-6 : k == 8 ? 0 : -INFINITY, hi = frac ? 1 : INFINITY;
    if (ckpt_bad_value(g, kind, (const double *)(const void *)p, lo, hi, &bi, &bj, &bv))
      VFB_ERROR(VFB_EINVAL,
                "%s: the checkpoint's %s = %g at cell (%d, %d) is %s; allowed: a checkpoint "
                "of a healthy run",
                path, name, bv, bi, bj, isfinite(bv) ? "out of range" : "not finite");
    p += sizeof(double) * vfb_grid2d_size(g, kind);
  }
  if (!v1) {
    double dtp;
    memcpy(&dtp, p, sizeof dtp);
    if (!isfinite(dtp) || dtp < 0)
      VFB_ERROR(VFB_EINVAL, "%s: the checkpoint's previous time step %g s is not finite", path,
                dtp);
    p += sizeof dtp;
    if (ckpt_bad_value(g, VFB_FIELD_CELL, (const double *)(const void *)p, -INFINITY, INFINITY, &bi,
                       &bj, &bv))
      VFB_ERROR(VFB_EINVAL, "%s: the checkpoint's previous p_g = %g at cell (%d, %d) is not finite",
                path, bv, bi, bj);
  }
  if (t_out) *t_out = t;
  return VFB_SUCCESS;
}

/* Read a whole checkpoint into memory and check it against the grid, the
 * identity and the extra bytes the caller expects: *buf (free it) holds
 * the file, the body from *body_off; *v1 for the first format. */
static int ckpt_load(const char *path, int nx, int nz, int nstate, const char *identity,
                     size_t extra_n, char **buf, size_t *body_off, bool *v1, double *t_out) {
  *buf = NULL;
  FILE *f = fopen(path, "rb");
  if (!f)
    VFB_ERROR(VFB_EINVAL,
              "%s: cannot read the checkpoint: %s; allowed: a run folder with checkpoint.bin", path,
              strerror(errno));
  struct stat sb;
  vfb_grid2d g = {nx, nz, 0, nx + 2 * VFB_HALO};
  size_t id_max = 1u << 20;
  size_t largest = sizeof(ckpt_header) + id_max + ckpt_body_bytes(&g, nstate, extra_n, false) + 8;
  if (fstat(fileno(f), &sb) != 0 || !S_ISREG(sb.st_mode) || sb.st_size < 12 ||
      (uint64_t)sb.st_size > largest) {
    fclose(f);
    VFB_ERROR(VFB_EINVAL,
              "%s: not a tfm2d checkpoint of this grid (%d x %d; a file of %lld bytes); allowed: "
              "a checkpoint of the same scene",
              path, nx, nz, (long long)sb.st_size);
  }
  size_t n = (size_t)sb.st_size;
  char *b;
  VFB_TRY(vfb_checkpoint_read_bytes(f, path, n, &b));
  uint32_t magic;
  memcpy(&magic, b, sizeof magic);
  int32_t dims[2];
  size_t off;
  *v1 = magic == CKPT_MAGIC_V1;
  if (magic == CKPT_MAGIC_V3) {
    ckpt_header h;
    if (n < sizeof h + 8) goto truncated;
    memcpy(&h, b, sizeof h);
    if (h.version != CKPT_VERSION) {
      free(b);
      VFB_ERROR(VFB_EINVAL, "%s: checkpoint format version %u; allowed: version %d", path,
                h.version, CKPT_VERSION);
    }
    if (h.size != n) {
      free(b);
      VFB_ERROR(VFB_EINVAL,
                "%s: the checkpoint has %zu bytes, its header says %llu (truncated or with bytes "
                "appended); allowed: a checkpoint as vfb wrote it",
                path, n, (unsigned long long)h.size);
    }
    uint64_t sum, want;
    memcpy(&want, b + n - 8, sizeof want);
    sum = vfb_hash64(b, n - 8, VFB_HASH64_INIT);
    if (sum != want) {
      free(b);
      VFB_ERROR(VFB_EINVAL,
                "%s: the checkpoint's checksum does not match its contents (the file was "
                "changed or damaged); allowed: a checkpoint as vfb wrote it",
                path);
    }
    dims[0] = h.nx;
    dims[1] = h.nz;
    if (h.id_len > id_max || sizeof h + h.id_len > n - 8) goto truncated;
    const char *id = identity ? identity : "";
    if (h.id_hash != vfb_hash64(id, strlen(id), VFB_HASH64_INIT) || h.id_len != strlen(id) ||
        memcmp(b + sizeof h, id, h.id_len) != 0) {
      int st = vfb_checkpoint_refuse_identity(path, b + sizeof h, h.id_len, id);
      free(b);
      return st;
    }
    if ((int)h.nstate != nstate || h.extra_n != extra_n) {
      free(b);
      VFB_ERROR(VFB_EINVAL,
                "%s: the checkpoint holds %u state fields and %llu stage bytes, this run %d and "
                "%zu; allowed: a checkpoint of the same scene",
                path, h.nstate, (unsigned long long)h.extra_n, nstate, extra_n);
    }
    off = sizeof h + h.id_len;
    n -= 8; /* the checksum */
  } else if (magic == CKPT_MAGIC || *v1) {
    memcpy(dims, b + 4, sizeof dims);
    off = 12;
  } else {
    free(b);
    VFB_ERROR(VFB_EINVAL, "%s: not a tfm2d checkpoint; allowed: a checkpoint.bin of vfb tfm2d",
              path);
  }
  if (dims[0] != nx || dims[1] != nz) {
    free(b);
    VFB_ERROR(VFB_EINVAL,
              "%s: not a tfm2d checkpoint of this grid (the checkpoint %d x %d, the scene %d x "
              "%d); allowed: a checkpoint of the same scene",
              path, dims[0], dims[1], nx, nz);
  }
  if (n - off != ckpt_body_bytes(&g, nstate, extra_n, *v1)) {
  truncated:
    free(b);
    VFB_ERROR(VFB_EINVAL,
              "%s: truncated checkpoint (or bytes appended); allowed: a checkpoint as vfb "
              "wrote it",
              path);
  }
  int st = ckpt_check_body(path, &g, nstate, b + off, *v1, t_out);
  if (st) {
    free(b);
    return st;
  }
  *buf = b;
  *body_off = off;
  return VFB_SUCCESS;
}

int vfb_tfm2d_checkpoint_verify(const char *path, int nx, int nz, bool theta_pde,
                                const char *identity, size_t extra_n, double *t) {
  char *b = NULL;
  size_t off = 0;
  bool v1 = false;
  VFB_TRY(ckpt_load(path, nx, nz, theta_pde ? 9 : 8, identity, extra_n, &b, &off, &v1, t));
  free(b);
  return VFB_SUCCESS;
}

int vfb_tfm2d_checkpoint_read(vfb_tfm2d *S, const char *path, void *extra, size_t extra_n) {
  char *b = NULL;
  size_t off = 0;
  bool v1 = false;
  VFB_TRY(ckpt_load(path, S->P.nx, S->P.nz, NSTATE_ALL, S->identity, extra_n, &b, &off, &v1, NULL));
  size_t n = ckpt_body_bytes(&S->g, NSTATE_ALL, extra_n, v1);
  FILE *f = fmemopen(b + off, n, "rb");
  if (!f) {
    free(b);
    VFB_ERROR(VFB_ENOMEM, "%s: out of memory reading the checkpoint", path);
  }
  bool body = ckpt_body(S, f, false, extra, extra_n, v1);
  fclose(f);
  free(b);
  if (!body) VFB_ERROR(VFB_EINVAL, "%s: truncated checkpoint", path);
  tfm2d_copy_velocities_to_other(S);
  return VFB_SUCCESS;
}
