/* Bytes and time of one field snapshot in each output format: reads a
 * snapshot (legacy .vtk or .vti), writes it REPS times in each format on one
 * thread, prints the file size and the medians of the process CPU time and
 * of the wall time per write. Built and run by scripts/bench-output (make
 * bench-output).
 *   bench-snapshots SNAPSHOT REPS OUTDIR */
#include "core/output.h"
#include "core/run.h"
#include "core/status.h"
#include "core/vtk_xml.h"

#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double cpu_now(void) {
  struct timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, cmp_double);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int main(int argc, char **argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: bench-snapshots SNAPSHOT REPS OUTDIR\n");
    return 2;
  }
  vfb_field2d f;
  if (vfb_vtk_read(argv[1], &f)) {
    vfb_error_print();
    return 2;
  }
  int reps = atoi(argv[2]);
  if (reps < 1 || reps > 1000) reps = 9;
  omp_set_num_threads(1);
  static const struct {
    const char *name;
    bool xml, f32;
    int z;
  } fmts[] = {{"vtk-legacy", false, false, 0},
              {"vti rle float64", true, false, VFB_Z_RLE},
              {"vti zlib float64", true, false, VFB_Z_ZLIB},
              {"vti none float64", true, false, VFB_Z_NONE},
              {"vti rle float32", true, true, VFB_Z_RLE}};
  double *cpu = malloc((size_t)reps * sizeof *cpu), *wall = malloc((size_t)reps * sizeof *wall);
  printf("# %s: %d x %d cells, %d fields; one thread, %d writes each (medians)\n", argv[1], f.nx,
         f.nz, f.nfields, reps);
  printf("# format bytes cpu_s_per_write wall_s_per_write\n");
  for (size_t k = 0; k < sizeof fmts / sizeof fmts[0]; k++) {
    char path[4200];
    snprintf(path, sizeof path, "%s/bench.%s", argv[3], fmts[k].xml ? "vti" : "vtk");
    vfb_out_format fmt = {fmts[k].xml, fmts[k].f32, fmts[k].z};
    for (int r = 0; r < reps; r++) {
      double c0 = cpu_now(), w0 = vfb_wall_time();
      int st =
          fmts[k].xml ? vfb_vti_write(path, &f, "bench", &fmt) : vfb_vtk_write(path, &f, "bench");
      cpu[r] = cpu_now() - c0;
      wall[r] = vfb_wall_time() - w0;
      if (st) {
        vfb_error_print();
        return 6;
      }
    }
    FILE *fp = fopen(path, "rb");
    long bytes = -1;
    if (fp && fseek(fp, 0, SEEK_END) == 0) bytes = ftell(fp);
    if (fp) fclose(fp);
    printf("%-18s %9ld %.5f %.5f\n", fmts[k].name, bytes, median(cpu, reps), median(wall, reps));
  }
  free(cpu);
  free(wall);
  vfb_vtk_free(&f);
  return 0;
}
