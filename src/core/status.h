/**
 * # Status codes and the error macro
 *
 * Every vfb function that can fail returns an `int` status (GSL style). The
 * reason is recorded once with the file and line where it was detected; the
 * caller decides whether to print it. `vfb_last_error()` returns the message of
 * the most recent failure, so that the command line can print one clear line.
 *
 * Failure semantics: after a failure, outputs hold the last good state (a
 * solver keeps what it had written, a parser writes nothing).
 */
#ifndef VFB_STATUS_H
#define VFB_STATUS_H

#include <stdarg.h>

enum vfb_status {
  VFB_SUCCESS = 0,  /* all is well */
  VFB_EINVAL = 2,   /* bad input: scene, option, file (exit status 2) */
  VFB_ENOMEM = 3,   /* allocation failed */
  VFB_EMAXITER = 4, /* an iteration did not converge */
  VFB_ESOLVER = 5,  /* a numerical solver failed (CVODE flag, NaN, overpacking) */
  VFB_EIO = 6,      /* reading or writing a file failed */
  VFB_EINTR = 7     /* interrupted by a signal (the run can be resumed) */
};

/* Record a formatted message (no trailing newline) as the last error. */
void vfb_error_set(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void vfb_error_vset(const char *fmt, va_list ap);
/* The message of the last recorded failure ("" if none). */
const char *vfb_last_error(void);
/* Print the last error to stderr as one line "vfb: message". */
void vfb_error_print(void);

/* Record the reason and return code from the current function. */
#define VFB_ERROR(code, ...)                                                                       \
  do {                                                                                             \
    vfb_error_set(__VA_ARGS__);                                                                    \
    return (code);                                                                                 \
  } while (0)

/* Propagate a failing status. */
#define VFB_TRY(expr)                                                                              \
  do {                                                                                             \
    int vfb_try_status_ = (expr);                                                                  \
    if (vfb_try_status_ != VFB_SUCCESS) return vfb_try_status_;                                    \
  } while (0)

#endif
