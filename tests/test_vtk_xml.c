/**
 * # VTK XML snapshots (src/core/vtk_xml.c)
 *
 * A .vti holds every field to the bit (Float64), whatever the bits: signed
 * zeros, subnormals, infinities, NaN payloads, random patterns; on one and on
 * two threads the same bytes; uncompressed, deflate's RLE and its default; arrays that end on
 * a block boundary and arrays of many blocks. Float32 holds (float)v. A .vtp
 * holds points and point arrays to the bit. A series writes fields.pvd with
 * the times of index.txt and, appended after a restart, rebuilds it. Failures
 * are reported: a write to a full disk (/dev/full) is VFB_EIO, a damaged
 * file is VFB_EINVAL with the file's name, and vfb_vtk_read dispatches on
 * the name.
 */
#include "vfb_test.h"

#include "core/output.h"
#include "core/status.h"
#include "core/vtk_xml.h"

#include <omp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static uint64_t rng_state = 0x243f6a8885a308d3ULL;
static uint64_t next_u64(void) {
  rng_state ^= rng_state >> 12;
  rng_state ^= rng_state << 25;
  rng_state ^= rng_state >> 27;
  return rng_state * 0x2545f4914f6cdd1dULL;
}

static char tmpdir[256];

static int setup(void **state) {
  (void)state;
  snprintf(tmpdir, sizeof tmpdir, "/tmp/vfb-test-vtkxml.XXXXXX");
  return mkdtemp(tmpdir) ? 0 : -1;
}

static int teardown(void **state) {
  (void)state;
  char cmd[300];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
  return system(cmd) == 0 ? 0 : -1;
}

/* A field of nx x nz with 8 arrays of awkward doubles. */
static void make_field(vfb_field2d *f, int nx, int nz) {
  memset(f, 0, sizeof *f);
  f->nx = nx;
  f->nz = nz;
  f->dx = 0.001;
  f->dz = 1.0 / 3.0;
  f->x0 = -0.1;
  f->z0 = 0.25;
  f->time = 0.1 + 0.2; /* 0.30000000000000004 */
  f->nfields = 8;
  size_t n = (size_t)nx * nz;
  for (int k = 0; k < 8; k++) {
    snprintf(f->names[k], sizeof f->names[k], "field_%d", k);
    f->data[k] = malloc(n * sizeof(double));
    for (size_t i = 0; i < n; i++) {
      double v;
      switch (k) {
      case 0: v = (double)i / 7.0; break;                     /* smooth */
      case 1: v = i % 3 ? 0.0 : -0.0; break;                  /* signed zeros */
      case 2: v = ldexp(1.0 + (double)(i % 5), -1070); break; /* subnormals */
      case 3: v = i % 2 ? INFINITY : -INFINITY; break;
      default: {
        uint64_t b = next_u64();
        memcpy(&v, &b, sizeof v); /* any bit pattern, NaNs included */
      }
      }
      f->data[k][i] = v;
    }
  }
}

static void free_field(vfb_field2d *f) {
  for (int k = 0; k < f->nfields; k++) free(f->data[k]);
}

static void assert_same_bits(const vfb_field2d *a, const vfb_field2d *b) {
  assert_int_equal(a->nx, b->nx);
  assert_int_equal(a->nz, b->nz);
  assert_memory_equal(&a->dx, &b->dx, sizeof a->dx);
  assert_memory_equal(&a->dz, &b->dz, sizeof a->dz);
  assert_memory_equal(&a->x0, &b->x0, sizeof a->x0);
  assert_memory_equal(&a->z0, &b->z0, sizeof a->z0);
  assert_memory_equal(&a->time, &b->time, sizeof a->time);
  assert_int_equal(a->nfields, b->nfields);
  size_t n = (size_t)a->nx * a->nz;
  for (int k = 0; k < a->nfields; k++) {
    assert_string_equal(a->names[k], b->names[k]);
    assert_memory_equal(a->data[k], b->data[k], n * sizeof(double));
  }
}

static long file_size(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return -1;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fclose(f);
  return n;
}

static void test_vti_bits(void **state) {
  (void)state;
  /* 4096 cells = 32768 bytes a field: exactly one block; 200 x 160: 8 blocks,
     the last partial; 3 x 1: a tiny one */
  const int dims[3][2] = {{64, 64}, {200, 160}, {3, 1}};
  for (int d = 0; d < 3; d++) {
    vfb_field2d f;
    make_field(&f, dims[d][0], dims[d][1]);
    for (int z = VFB_Z_NONE; z <= VFB_Z_ZLIB; z++) {
      char path[400];
      snprintf(path, sizeof path, "%s/f%d-%d.vti", tmpdir, d, z);
      vfb_out_format fmt = {true, false, z};
      assert_int_equal(vfb_vti_write(path, &f, "round -- trip <test>", &fmt), VFB_SUCCESS);
      vfb_field2d g;
      assert_int_equal(vfb_vti_read(path, &g), VFB_SUCCESS);
      assert_same_bits(&f, &g);
      vfb_vtk_free(&g);
      /* and through the legacy reader's name dispatch */
      assert_int_equal(vfb_vtk_read(path, &g), VFB_SUCCESS);
      assert_same_bits(&f, &g);
      vfb_vtk_free(&g);
    }
    free_field(&f);
  }
}

static void test_vti_threads_same_bytes(void **state) {
  (void)state;
  vfb_field2d f;
  make_field(&f, 200, 160);
  for (int k = 4; k < 8; k++) /* compressible data: smooth fields */
    for (int i = 0; i < 200 * 160; i++) f.data[k][i] = sin(0.001 * i * k);
  char p1[400], p2[400];
  snprintf(p1, sizeof p1, "%s/t1.vti", tmpdir);
  snprintf(p2, sizeof p2, "%s/t2.vti", tmpdir);
  vfb_out_format fmt = {true, false, VFB_Z_RLE};
  int nt = omp_get_max_threads();
  omp_set_num_threads(1);
  assert_int_equal(vfb_vti_write(p1, &f, "t", &fmt), VFB_SUCCESS);
  omp_set_num_threads(2);
  assert_int_equal(vfb_vti_write(p2, &f, "t", &fmt), VFB_SUCCESS);
  omp_set_num_threads(nt);
  char cmd[900];
  snprintf(cmd, sizeof cmd, "cmp -s '%s' '%s'", p1, p2);
  assert_int_equal(system(cmd), 0);
  /* compression happened: smaller than the raw values */
  assert_true(file_size(p1) < 8L * 200 * 160 * 8);
  free_field(&f);
}

static void test_vti_float32(void **state) {
  (void)state;
  vfb_field2d f;
  make_field(&f, 50, 40);
  char p[400], p64[400];
  snprintf(p, sizeof p, "%s/f32.vti", tmpdir);
  snprintf(p64, sizeof p64, "%s/f64.vti", tmpdir);
  vfb_out_format f32 = {true, true, VFB_Z_NONE}, f64 = {true, false, VFB_Z_NONE};
  assert_int_equal(vfb_vti_write(p, &f, NULL, &f32), VFB_SUCCESS);
  assert_int_equal(vfb_vti_write(p64, &f, NULL, &f64), VFB_SUCCESS);
  vfb_field2d g;
  assert_int_equal(vfb_vti_read(p, &g), VFB_SUCCESS);
  assert_memory_equal(&g.time, &f.time, sizeof f.time); /* the time stays Float64 */
  for (int k = 0; k < 8; k++)
    for (int i = 0; i < 50 * 40; i++) {
      double want = (double)(float)f.data[k][i];
      if (isnan(want))
        assert_true(isnan(g.data[k][i]));
      else
        assert_memory_equal(&g.data[k][i], &want, sizeof want);
    }
  vfb_vtk_free(&g);
  /* uncompressed: the Float32 file holds half the bytes of values */
  long b32 = file_size(p), b64 = file_size(p64);
  assert_true(b64 - b32 > 8 * 50 * 40 * 4 - 200 && b64 - b32 < 8 * 50 * 40 * 4 + 200);
  free_field(&f);
}

static void test_vtp_bits(void **state) {
  (void)state;
  int n = 5000;
  double *pts = malloc(3 * (size_t)n * sizeof(double)), *v = malloc(3 * (size_t)n * sizeof(double)),
         *r = malloc((size_t)n * sizeof(double));
  for (int i = 0; i < 3 * n; i++) {
    pts[i] = (double)(next_u64() >> 11) * 0x1.0p-53;
    v[i] = -pts[i] / 3;
  }
  for (int i = 0; i < n; i++) r[i] = 1.19e-4 * (1 + 1e-3 * i);
  vfb_vtp_data d;
  memset(&d, 0, sizeof d);
  d.time = 0.123456789012345;
  d.n = n;
  d.points = pts;
  d.narrays = 2;
  snprintf(d.names[0], sizeof d.names[0], "velocity");
  snprintf(d.names[1], sizeof d.names[1], "radius");
  d.ncomp[0] = 3;
  d.ncomp[1] = 1;
  d.data[0] = v;
  d.data[1] = r;
  char p[400];
  snprintf(p, sizeof p, "%s/p.vtp", tmpdir);
  vfb_out_format fmt = {true, false, VFB_Z_RLE};
  assert_int_equal(vfb_vtp_write(p, &d, &fmt), VFB_SUCCESS);
  vfb_vtp_data e;
  assert_int_equal(vfb_vtp_read(p, &e), VFB_SUCCESS);
  assert_int_equal(e.n, n);
  assert_memory_equal(&e.time, &d.time, sizeof d.time);
  assert_memory_equal(e.points, pts, 3 * (size_t)n * sizeof(double));
  assert_int_equal(e.narrays, 2);
  assert_int_equal(vfb_vtp_index(&e, "radius"), 1);
  assert_int_equal(e.ncomp[0], 3);
  assert_memory_equal(e.data[0], v, 3 * (size_t)n * sizeof(double));
  assert_memory_equal(e.data[1], r, (size_t)n * sizeof(double));
  vfb_vtp_free(&e);
  /* no particles: still a valid file */
  d.n = 0;
  assert_int_equal(vfb_vtp_write(p, &d, &fmt), VFB_SUCCESS);
  assert_int_equal(vfb_vtp_read(p, &e), VFB_SUCCESS);
  assert_int_equal(e.n, 0);
  vfb_vtp_free(&e);
  free(pts);
  free(v);
  free(r);
}

/* The DataSet lines of a .pvd as "file time" lines. */
static int pvd_lines(const char *path, char out[][64], int max) {
  FILE *f = fopen(path, "r");
  if (!f) return -1;
  char line[512];
  int n = 0;
  bool closed = false;
  while (fgets(line, sizeof line, f)) {
    char t[32], file[32];
    if (strstr(line, "</VTKFile>")) closed = true;
    if (sscanf(line, " <DataSet timestep=\"%31[^\"]\" group=\"\" part=\"0\" file=\"%31[^\"]\"", t,
               file) == 2 &&
        n < max)
      snprintf(out[n++], 64, "%s %s", file, t);
  }
  fclose(f);
  return closed ? n : -2;
}

static void test_series_collection(void **state) {
  (void)state;
  char dir[400], pvd[500];
  snprintf(dir, sizeof dir, "%s/fields", tmpdir);
  snprintf(pvd, sizeof pvd, "%s/fields.pvd", dir);
  vfb_field2d f;
  make_field(&f, 4, 3);
  vfb_out_format fmt = {true, false, VFB_Z_RLE};
  vfb_series s;
  assert_int_equal(vfb_series_open_format(&s, dir, false, &fmt), VFB_SUCCESS);
  const double times[3] = {0, 0.02, 0.1 + 0.2};
  for (int k = 0; k < 3; k++) {
    f.time = times[k];
    assert_int_equal(vfb_series_write(&s, &f, "s"), VFB_SUCCESS);
    /* complete after every snapshot */
    char lines[8][64];
    assert_int_equal(pvd_lines(pvd, lines, 8), k + 1);
  }
  vfb_series_close(&s);
  char lines[8][64];
  assert_int_equal(pvd_lines(pvd, lines, 8), 3);
  assert_string_equal(lines[0], "00000.vti 0");
  assert_string_equal(lines[1], "00001.vti 0.02");
  assert_string_equal(lines[2], "00002.vti 0.3");
  /* a restart keeps the first two (index truncated at 0.02) and goes on */
  char idx[500];
  snprintf(idx, sizeof idx, "%s/index.txt", dir);
  FILE *fi = vfb_table_truncate(idx, 0.02, 1, NULL);
  assert_non_null(fi);
  fclose(fi);
  assert_int_equal(vfb_series_open_format(&s, dir, true, &fmt), VFB_SUCCESS);
  assert_int_equal(pvd_lines(pvd, lines, 8), 2);
  f.time = 0.04;
  assert_int_equal(vfb_series_write(&s, &f, "s"), VFB_SUCCESS);
  vfb_series_close(&s);
  assert_int_equal(pvd_lines(pvd, lines, 8), 3);
  assert_string_equal(lines[2], "00002.vti 0.04");
  /* and each file's TimeValue is the listed time */
  char p[600];
  snprintf(p, sizeof p, "%s/00002.vti", dir);
  vfb_field2d g;
  assert_int_equal(vfb_vtk_read(p, &g), VFB_SUCCESS);
  assert_true(g.time == 0.04);
  vfb_vtk_free(&g);
  free_field(&f);
}

static void test_failures_reported(void **state) {
  (void)state;
  vfb_field2d f;
  make_field(&f, 20, 10);
  vfb_out_format fmt = {true, false, VFB_Z_RLE};
  if (access("/dev/full", W_OK) == 0) { /* every write fails with ENOSPC */
    assert_int_equal(vfb_vti_write("/dev/full", &f, NULL, &fmt), VFB_EIO);
    assert_non_null(strstr(vfb_last_error(), "/dev/full"));
  }
  char p[400];
  snprintf(p, sizeof p, "%s/no/such/dir/x.vti", tmpdir);
  assert_int_equal(vfb_vti_write(p, &f, NULL, &fmt), VFB_EIO);
  /* a damaged file: cut in the middle of its data */
  snprintf(p, sizeof p, "%s/cut.vti", tmpdir);
  assert_int_equal(vfb_vti_write(p, &f, NULL, &fmt), VFB_SUCCESS);
  assert_int_equal(truncate(p, file_size(p) / 2), 0);
  vfb_field2d g;
  assert_int_equal(vfb_vti_read(p, &g), VFB_EINVAL);
  assert_non_null(strstr(vfb_last_error(), "cut.vti"));
  /* a legacy file named .vti is not taken for XML silently */
  FILE *o = fopen(p, "w");
  assert_non_null(o);
  fputs("# vtk DataFile Version 3.0\nx\nASCII\n", o);
  fclose(o);
  assert_int_equal(vfb_vtk_read(p, &g), VFB_EINVAL);
  assert_non_null(strstr(vfb_last_error(), "not a VTK XML file"));
  free_field(&f);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_vti_bits),          cmocka_unit_test(test_vti_threads_same_bytes),
      cmocka_unit_test(test_vti_float32),       cmocka_unit_test(test_vtp_bits),
      cmocka_unit_test(test_series_collection), cmocka_unit_test(test_failures_reported),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}
