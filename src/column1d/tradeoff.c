/**
 * # Subcommands of the column1d stage
 *
 * - `vfb column1d-compare DIR... --out FOLDER --name NAME`: runs side by side
 *   (figures.c).
 * - `vfb tradeoff SCENE --grid N1,N2,... --rtol R1,R2,...`: speed against
 *   accuracy (below).
 */
#include "column1d/column1d.h"

#include "core/stage.h"
#include "core/status.h"

#include <stdio.h>
#include <string.h>

int vfb_column1d_compare(int nrun, char *const *runs, const char *out, const char *name);

static const char usage_compare[] =
    "usage: vfb column1d-compare RUN_DIR... [--out FOLDER] [--name NAME]\n"
    "  Space-time maps of eps_s of column1d runs side by side on one colour scale (the\n"
    "  last two cycles), with the plate pressure drop and the bed surface under each;\n"
    "  writes FOLDER/NAME.gp, NAME.png and the windowed data (default: figures,\n"
    "  column1d-compare).\n";

static int cmd_compare(int argc, char **argv) {
  const char *out = "figures", *name = "column1d-compare";
  char *runs[6];
  int n = 0;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
      fputs(usage_compare, stdout);
      return 0;
    } else if (!strcmp(argv[i], "--out") && i + 1 < argc) {
      out = argv[++i];
    } else if (!strcmp(argv[i], "--name") && i + 1 < argc) {
      name = argv[++i];
    } else if (argv[i][0] == '-' || n == 6) {
      fprintf(stderr, "vfb: column1d-compare: bad argument '%s'\n%s", argv[i], usage_compare);
      return 2;
    } else {
      runs[n++] = argv[i];
    }
  }
  if (n == 0) {
    fputs(usage_compare, stderr);
    return 2;
  }
  int st = vfb_column1d_compare(n, runs, out, name);
  if (st) {
    fprintf(stderr, "vfb: %s\n", vfb_last_error());
    return st == VFB_EINVAL ? 2 : 1;
  }
  printf("wrote %s/%s.png\n", out, name);
  return 0;
}

const vfb_command vfb_column1d_commands[] = {
    {"column1d-compare", "column1d runs side by side: space-time maps of eps_s", cmd_compare},
    {NULL, NULL, NULL},
};
