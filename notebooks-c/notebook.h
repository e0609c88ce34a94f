/**
 * # Lessons as pages: what a chunk printed goes beside it
 *
 * `NOTEBOOK_OUTPUT();` on a line of its own ends the output of the code
 * above it: `make notebooks` (scripts/notebook) puts what the program
 * printed since the previous mark right after that code chunk in the
 * rendered page, and what it printed after the last mark at the end. Use it
 * in straight-line code of main, once per place (not in a loop or a branch:
 * the marks the program prints must match the marks in the source, or the
 * page falls back to all output at the end, with a warning). It prints one
 * marker line on stdout and changes nothing else.
 */
#ifndef VFB_NOTEBOOK_H
#define VFB_NOTEBOOK_H

#include <stdio.h>

#define VFB_NOTEBOOK_MARK "<!-- vfb-notebook: end of a chunk's output -->"
#define NOTEBOOK_OUTPUT()                                                                          \
  ((void)fflush(stdout), printf("\n" VFB_NOTEBOOK_MARK "\n"), (void)fflush(stdout))

#endif
