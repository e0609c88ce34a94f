/**
 * # summary.txt: a run's headline numbers
 *
 * The one module that writes and reads summary.txt: `key = value` one a
 * line, SI units. Every write goes to a temporary renamed when complete, so
 * that a full disk leaves the previous summary (or none), never a truncated
 * one. `vfb run` writes a run's summary when it closes (vfb_run_close,
 * src/core/run.c); `vfb analyze` adds its keys to a run's summary
 * (vfb_summary_update_text); `vfb sweep` and the figures read them.
 */
#ifndef VFB_SUMMARY_H
#define VFB_SUMMARY_H

#include <stddef.h>

/* Write `path` anew: the n lines `keys[k] = values[k]` in their order.
 * VFB_EIO with "cannot write 'PATH': why" as the last error. */
int vfb_summary_write(const char *path, const char *const *keys, const char *const *values, int n);
/* Add or replace `key = value` lines of a summary.txt (created if absent);
 * the other lines are kept, in their order, before the new ones. */
int vfb_summary_update(const char *path, const char *const *keys, const double *values, int n);
/* The same with text values: texts[k] non-NULL is written instead of
 * values[k] (texts may be NULL); a value that is not finite is `nan`. */
int vfb_summary_update_text(const char *path, const char *const *keys, const double *values,
                            const char *const *texts, int n);
/* Read `key = value` from a summary.txt (returns 0 if found; the last line
 * of the key wins). */
int vfb_summary_read(const char *path, const char *key, char *value, size_t n);

#endif
