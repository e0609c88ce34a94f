/**
 * # A fuzz target (libFuzzer) for the readers of untrusted files
 *
 * The first byte of an input picks the reader, the rest is the file:
 * - 0: a scene (vfb_scene_load: the line reader, inih, includes, values);
 * - 1: a legacy VTK snapshot (vfb_vtk_read);
 * - 2: a tfm2d checkpoint of an 8 x 40 grid (vfb_tfm2d_checkpoint_verify),
 *   with the identity its own header claims, so that a checksum the
 *   fuzzer gets right reaches the field checks;
 * - 3: the same with the size and the checksum mended after the mutation,
 *   so that the header's other fields and the body are what is fuzzed.
 * Each reader must return a status, never crash, leak or read out of
 * bounds (built with ASan and UBSan). `make fuzz` runs it for an hour,
 * tests/fuzz.sh a fixed number of runs in `make SAN=1 test`.
 */
#include "core/output.h"
#include "core/scene.h"
#include "core/status.h"
#include "tfm2d/tfm2d.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char *tmp_path(void) {
  static char path[64];
  if (!path[0]) snprintf(path, sizeof path, "/tmp/vfb-fuzz-%ld.in", (long)getpid());
  return path;
}

static int put(const uint8_t *d, size_t n) {
  FILE *f = fopen(tmp_path(), "wb");
  if (!f) return -1;
  size_t w = fwrite(d, 1, n, f);
  return fclose(f) == 0 && w == n ? 0 : -1;
}

/* The header of format 3 (src/tfm2d/checkpoint.c): 6 x 4 bytes, then 3 x 8 bytes. */
enum { HDR = 48 };

static void checkpoint(uint8_t *d, size_t n, int mend) {
  char id[512] = "";
  if (n >= HDR) {
    uint32_t id_len;
    memcpy(&id_len, d + 20, sizeof id_len);
    if (id_len < sizeof id && HDR + (size_t)id_len <= n) {
      memcpy(id, d + HDR, id_len);
      id[id_len] = 0;
    }
    if (mend && n >= HDR + 8) {
      uint64_t size = n, sum;
      memcpy(d + 32, &size, sizeof size);
      sum = vfb_hash64(d, n - 8, VFB_HASH64_INIT);
      memcpy(d + n - 8, &sum, sizeof sum);
    }
  }
  if (put(d, n)) return;
  double t;
  vfb_tfm2d_checkpoint_verify(tmp_path(), 8, 40, d[0] & 1, id, 72, &t);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1 || size > (1u << 20)) return 0;
  int which = data[0] % 4;
  uint8_t *d = malloc(size);
  if (!d) return 0;
  memcpy(d, data + 1, size - 1);
  size_t n = size - 1;
  if (which == 0) {
    vfb_scene *sc = NULL;
    if (!put(d, n) && vfb_scene_load(tmp_path(), NULL, 0, &sc) == VFB_SUCCESS) {
      char *id = vfb_scene_identity(sc);
      free(id);
      vfb_scene_free(sc);
    }
  } else if (which == 1) {
    vfb_field2d f;
    if (!put(d, n) && vfb_vtk_read(tmp_path(), &f) == VFB_SUCCESS) vfb_vtk_free(&f);
  } else {
    checkpoint(d, n, which == 3);
  }
  free(d);
  return 0;
}
