#include "core/cli.h"

#include "core/status.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Returns the value of an option given as "--name VALUE" or "--name=VALUE". */
static const char *opt_value(int argc, char **argv, int *i, const char *name) {
  size_t len = strlen(name);
  if (!strncmp(argv[*i], name, len)) {
    if (argv[*i][len] == '=') return argv[*i] + len + 1;
    if (argv[*i][len] == 0) {
      if (*i + 1 >= argc) return NULL;
      return argv[++*i];
    }
  }
  return NULL;
}

static int is_opt(const char *arg, const char *name) {
  size_t len = strlen(name);
  return !strncmp(arg, name, len) && (arg[len] == 0 || arg[len] == '=');
}

int vfb_cli_parse(int argc, char **argv, const char *accept, vfb_cli_opts *o, const char *usage) {
  memset(o, 0, sizeof *o);
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    const char *v;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      o->help = 1;
      return 0;
    }
    if (strchr(accept, 'o') && is_opt(a, "--out")) {
      if (!(v = opt_value(argc, argv, &i, "--out"))) goto missing;
      if (!v[0]) {
        fprintf(stderr, "vfb: --out needs a folder name; allowed: --out DIR\n%s", usage);
        return VFB_EXIT_USAGE;
      }
      o->out = v;
    } else if (strchr(accept, 's') && is_opt(a, "--set")) {
      if (!(v = opt_value(argc, argv, &i, "--set"))) goto missing;
      if (o->nset >= VFB_CLI_MAX_SETS) goto bad;
      o->sets[o->nset++] = v;
    } else if (strchr(accept, 'v') && is_opt(a, "--vary")) {
      if (!(v = opt_value(argc, argv, &i, "--vary"))) goto missing;
      if (o->nvary >= VFB_CLI_MAX_VARY) goto bad;
      o->varies[o->nvary++] = v;
    } else if (strchr(accept, 'j') && is_opt(a, "--jobs")) {
      if (!(v = opt_value(argc, argv, &i, "--jobs"))) goto missing;
      char *end;
      long j = strtol(v, &end, 10);
      if (*end || j < 1 || j > 1024) {
        fprintf(stderr, "vfb: --jobs %s: allowed: an integer from 1 to 1024\n%s", v, usage);
        return VFB_EXIT_USAGE;
      }
      o->jobs = (int)j;
    } else if (strchr(accept, 'r') && is_opt(a, "--restart")) {
      if (!(v = opt_value(argc, argv, &i, "--restart"))) goto missing;
      if (!v[0]) {
        fprintf(stderr, "vfb: --restart needs a run folder; allowed: --restart DIR\n%s", usage);
        return VFB_EXIT_USAGE;
      }
      o->restart = v;
    } else if (strchr(accept, 'q') && !strcmp(a, "--quiet")) {
      o->quiet = 1;
    } else if (strchr(accept, 'f') && !strcmp(a, "--force")) {
      o->force = 1;
    } else if (strchr(accept, 'a') && !strcmp(a, "--all")) {
      o->all = 1;
    } else if (a[0] == '-' && a[1]) {
      fprintf(stderr, "vfb: unknown option '%s'\n%s", a, usage);
      return VFB_EXIT_USAGE;
    } else if (!o->scene) {
      o->scene = a;
    } else {
      fprintf(stderr, "vfb: unexpected argument '%s'\n%s", a, usage);
      return VFB_EXIT_USAGE;
    }
    continue;
  missing:
    fprintf(stderr, "vfb: option '%s' needs a value\n%s", a, usage);
    return VFB_EXIT_USAGE;
  bad:
    fprintf(stderr, "vfb: too many '%s' options\n%s", a, usage);
    return VFB_EXIT_USAGE;
  }
  return 0;
}

int vfb_cli_need_scene(const vfb_cli_opts *o, const char *usage) {
  if (o->scene) return 0;
  fprintf(stderr, "vfb: a SCENE file is needed\n%s", usage);
  return VFB_EXIT_USAGE;
}

int vfb_cli_load_scene(const vfb_cli_opts *o, vfb_scene **sc) {
  int st = vfb_scene_load(o->scene, o->sets, o->nset, sc);
  if (st) {
    fprintf(stderr, "%s\n", vfb_last_error());
    return st == VFB_EINVAL ? VFB_EXIT_USAGE : 1;
  }
  return 0;
}
