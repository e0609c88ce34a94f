/**
 * # Command-line options shared by the commands
 *
 * Every `vfb COMMAND` takes a SCENE and a subset of the same options:
 * `--set section.key=value` (repeated), `--out DIR`, `--vary key=v1,v2,...`,
 * `--jobs N`, `--restart DIR`, `--quiet`, `--force`, `--all`, `--help`.
 * Options are given as `--name VALUE` or `--name=VALUE`. A wrong option
 * prints one line and the command's usage to stderr and returns
 * VFB_EXIT_USAGE (2), the exit status of bad input.
 */
#ifndef VFB_CLI_H
#define VFB_CLI_H

#include "core/scene.h"

#define VFB_EXIT_USAGE   2
#define VFB_CLI_MAX_SETS 256
#define VFB_CLI_MAX_VARY 32

typedef struct {
  const char *scene;                  /* the one positional argument */
  const char *out;                    /* --out DIR */
  const char *restart;                /* --restart DIR */
  const char *sets[VFB_CLI_MAX_SETS]; /* --set section.key=value */
  int nset;
  const char *varies[VFB_CLI_MAX_VARY]; /* --vary section.key=v1,v2,... */
  int nvary;
  int jobs;  /* --jobs N (0: not given) */
  int quiet; /* --quiet */
  int force; /* --force */
  int all;   /* --all */
  int help;  /* --help or -h */
} vfb_cli_opts;

/* Parse the options a command accepts, one letter each: o = --out, s = --set,
 * v = --vary, j = --jobs, r = --restart, q = --quiet, f = --force, a = --all.
 * 0, or VFB_EXIT_USAGE with a message and `usage` on stderr. */
int vfb_cli_parse(int argc, char **argv, const char *accept, vfb_cli_opts *o, const char *usage);
/* 0 when a SCENE was given, else VFB_EXIT_USAGE with `usage` on stderr. */
int vfb_cli_need_scene(const vfb_cli_opts *o, const char *usage);
/* Load the SCENE with its --set overrides into *sc: 0, VFB_EXIT_USAGE for
 * bad input or 1, with the message on stderr. */
int vfb_cli_load_scene(const vfb_cli_opts *o, vfb_scene **sc);

#endif
