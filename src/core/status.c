#include "core/status.h"

#include <stdio.h>

static _Thread_local char vfb_error_buf[2048];

void vfb_error_vset(const char *fmt, va_list ap) {
  vsnprintf(vfb_error_buf, sizeof vfb_error_buf, fmt, ap);
}

void vfb_error_set(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vfb_error_vset(fmt, ap);
  va_end(ap);
}

const char *vfb_last_error(void) { return vfb_error_buf; }

void vfb_error_print(void) {
  fprintf(stderr, "vfb: %s\n", vfb_error_buf[0] ? vfb_error_buf : "unknown error");
}
