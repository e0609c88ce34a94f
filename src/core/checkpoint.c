/* Checkpoint envelope (core/checkpoint.h). */
#include "core/checkpoint.h"

#include "core/scene.h"
#include "core/status.h"

#include <errno.h>
#include <inttypes.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define CHECKSUM_LINE 26 /* "checksum " 16 hex digits "\n" */

int vfb_checkpoint_write(const char *path, const char *kind, int version, const char *identity,
                         const void *body, size_t n, int *err) {
  const char *id = identity ? identity : "";
  size_t id_n = strlen(id);
  char head[200], mid[64], tail[40], tmp[4200];
  int hn = snprintf(head, sizeof head, "vfb checkpoint %s %d\nidentity %zu\n", kind, version, id_n);
  int mn = snprintf(mid, sizeof mid, "body %zu\n", n);
  if (hn < 0 || (size_t)hn >= sizeof head || mn < 0) {
    if (err) *err = EINVAL;
    VFB_ERROR(VFB_EIO, "cannot write checkpoint '%s': bad kind", path);
  }
  uint64_t sum = vfb_hash64(head, (size_t)hn, VFB_HASH64_INIT);
  sum = vfb_hash64(id, id_n, sum);
  sum = vfb_hash64(mid, (size_t)mn, sum);
  sum = vfb_hash64(body, n, sum);
  snprintf(tail, sizeof tail, "checksum %016" PRIx64 "\n", sum);
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *f = fopen(tmp, "wb");
  if (!f) {
    int e = errno;
    if (err) *err = e;
    VFB_ERROR(VFB_EIO, "cannot write checkpoint '%s': %s", tmp, strerror(e));
  }
  bool ok = fwrite(head, 1, (size_t)hn, f) == (size_t)hn && fwrite(id, 1, id_n, f) == id_n &&
            fwrite(mid, 1, (size_t)mn, f) == (size_t)mn && fwrite(body, 1, n, f) == n &&
            fwrite(tail, 1, CHECKSUM_LINE, f) == CHECKSUM_LINE;
  int e = ok && !ferror(f) ? 0 : (errno ? errno : EIO);
  if (fclose(f) != 0 && !e) e = errno ? errno : EIO;
  if (!e && rename(tmp, path)) e = errno ? errno : EIO;
  if (e) {
    remove(tmp);
    if (err) *err = e;
    VFB_ERROR(VFB_EIO, "cannot write checkpoint '%s': %s", tmp, strerror(e));
  }
  if (err) *err = 0;
  return VFB_SUCCESS;
}

void vfb_checkpoint_free(vfb_checkpoint *ck) {
  free(ck->buf);
  memset(ck, 0, sizeof *ck);
}

/* "WORD N\n" at *p (before end): N, and *p after the line; false if not. */
static bool count_line(const char **p, const char *end, const char *word, size_t *n) {
  size_t wl = strlen(word);
  const char *q = *p;
  if ((size_t)(end - q) < wl + 2 || memcmp(q, word, wl) || q[wl] != ' ') return false;
  q += wl + 1;
  uint64_t v = 0;
  const char *d = q;
  while (q < end && *q >= '0' && *q <= '9' && q - d < 19) v = 10 * v + (uint64_t)(*q++ - '0');
  if (q == d || q >= end || *q != '\n') return false;
  *n = (size_t)v;
  *p = q + 1;
  return true;
}

int vfb_checkpoint_read_bytes(FILE *f, const char *path, size_t n, char **buf) {
  char *b = malloc(n + 1);
  if (!b) {
    fclose(f);
    VFB_ERROR(VFB_ENOMEM, "%s: out of memory reading the checkpoint", path);
  }
  // cppcheck-suppress IOWithoutPositioning
  size_t got = fread(b, 1, n, f);
  fclose(f);
  if (got != n) {
    free(b);
    VFB_ERROR(VFB_EINVAL, "%s: cannot read the checkpoint", path);
  }
  b[n] = 0;
  *buf = b;
  return VFB_SUCCESS;
}

int vfb_checkpoint_refuse_identity(const char *path, const char *stored, size_t stored_n,
                                   const char *identity) {
  char *cid = strndup(stored, stored_n), what[1200];
  vfb_identity_diff(cid ? cid : "", identity, what, sizeof what);
  free(cid);
  VFB_ERROR(VFB_EINVAL,
            "%s: the checkpoint is of another scene (%s); allowed: a checkpoint of the same "
            "scene",
            path, what);
}

int vfb_checkpoint_read(const char *path, const char *kind, int version, const char *identity,
                        size_t max_bytes, vfb_checkpoint *ck) {
  memset(ck, 0, sizeof *ck);
  FILE *f = fopen(path, "rb");
  if (!f)
    VFB_ERROR(VFB_EINVAL, "%s: cannot read the checkpoint: %s; allowed: the folder of a %s run",
              path, strerror(errno), kind);
  struct stat sb;
  if (fstat(fileno(f), &sb) != 0 || !S_ISREG(sb.st_mode) || (uint64_t)sb.st_size > max_bytes) {
    fclose(f);
    VFB_ERROR(VFB_EINVAL,
              "%s: not a %s checkpoint of this scene (not a regular file, or %lld bytes, more "
              "than its %zu); allowed: a checkpoint of the same scene",
              path, kind, (long long)sb.st_size, max_bytes);
  }
  size_t n = (size_t)sb.st_size;
  char *b;
  VFB_TRY(vfb_checkpoint_read_bytes(f, path, n, &b));
  const char *end = b + n;
  char magic[80];
  int ml = snprintf(magic, sizeof magic, "vfb checkpoint %s ", kind);
  if (n < (size_t)ml || memcmp(b, magic, (size_t)ml)) {
    free(b);
    VFB_ERROR(VFB_EINVAL,
              "%s: not a %s checkpoint of this version of vfb (an earlier format or another "
              "file); allowed: a %s written by vfb run",
              path, kind, strrchr(path, '/') ? strrchr(path, '/') + 1 : path);
  }
  const char *p = b + ml;
  size_t ver, id_n, body_n;
  /* the version: digits up to the newline */
  ver = 0;
  while (p < end && *p >= '0' && *p <= '9' && ver < 100000) ver = 10 * ver + (size_t)(*p++ - '0');
  if (p >= end || *p != '\n') goto damaged;
  p++;
  if (ver != (size_t)version) {
    free(b);
    VFB_ERROR(VFB_EINVAL, "%s: checkpoint format version %zu; allowed: version %d", path, ver,
              version);
  }
  if (!count_line(&p, end, "identity", &id_n)) goto damaged;
  if (id_n > (size_t)(end - p)) {
    size_t least = (size_t)(p - b) + id_n;
    free(b);
    VFB_ERROR(VFB_EINVAL,
              "%s: the checkpoint has %zu bytes, its header says more than %zu (truncated); "
              "allowed: a checkpoint as vfb wrote it",
              path, n, least);
  }
  const char *id = p;
  p += id_n;
  if (!count_line(&p, end, "body", &body_n)) goto damaged;
  if (body_n > (size_t)(end - p) || (size_t)(end - p) - body_n != CHECKSUM_LINE) {
    size_t want = (size_t)(p - b) + body_n + CHECKSUM_LINE;
    free(b);
    VFB_ERROR(VFB_EINVAL,
              "%s: the checkpoint has %zu bytes, its header says %zu (truncated or with bytes "
              "appended); allowed: a checkpoint as vfb wrote it",
              path, n, want);
  }
  const char *body = p;
  p += body_n;
  char want[40];
  snprintf(want, sizeof want, "checksum %016" PRIx64 "\n",
           vfb_hash64(b, (size_t)(p - b), VFB_HASH64_INIT));
  if (memcmp(p, want, CHECKSUM_LINE)) {
    free(b);
    VFB_ERROR(VFB_EINVAL,
              "%s: the checkpoint's checksum does not match its contents (the file was changed "
              "or damaged); allowed: a checkpoint as vfb wrote it",
              path);
  }
  const char *sid = identity ? identity : "";
  if (id_n != strlen(sid) || memcmp(id, sid, id_n)) {
    int st = vfb_checkpoint_refuse_identity(path, id, id_n, sid);
    free(b);
    return st;
  }
  ck->buf = b;
  ck->body = body;
  ck->body_n = body_n;
  ck->body_off = (size_t)(body - b);
  return VFB_SUCCESS;
damaged:
  free(b);
  VFB_ERROR(VFB_EINVAL,
            "%s: the checkpoint's header is damaged; allowed: a checkpoint as vfb wrote it", path);
}

int vfb_checkpoint_check_t_end(const vfb_scene *sc, const char *path, double t) {
  double t_end = vfb_scene_num(sc, "run.t_end");
  if (t > t_end * (1 + 1e-12))
    return vfb_scene_fail(sc, "run.t_end",
                          "the checkpoint %s is at t = %.9g s, after run.t_end = %g s; allowed: "
                          "run.t_end >= %.9g",
                          path, t, t_end, t);
  return VFB_SUCCESS;
}
