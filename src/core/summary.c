#include "core/summary.h"

#include "core/status.h"

#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int vfb_summary_write(const char *path, const char *const *keys, const char *const *values, int n) {
  char tmp[4200];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *f = fopen(tmp, "w");
  int err = 0;
  if (f) {
    for (int k = 0; k < n; k++) fprintf(f, "%s = %s\n", keys[k], values[k]);
    if (ferror(f)) err = errno ? errno : EIO;
    if (fclose(f) != 0 && !err) err = errno ? errno : EIO;
    if (!err && rename(tmp, path) != 0) err = errno ? errno : EIO;
    if (err) remove(tmp);
  } else {
    err = errno ? errno : EIO;
  }
  if (err) VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(err));
  return VFB_SUCCESS;
}

int vfb_summary_update(const char *path, const char *const *keys, const double *values, int n) {
  return vfb_summary_update_text(path, keys, values, NULL, n);
}

int vfb_summary_update_text(const char *path, const char *const *keys, const double *values,
                            const char *const *texts, int n) {
  char *old = NULL;
  size_t old_len = 0;
  FILE *f = fopen(path, "r");
  if (f) {
    if (fseek(f, 0, SEEK_END) == 0) {
      long len = ftell(f);
      if (len > 0) {
        old = malloc((size_t)len + 1);
        rewind(f);
        if (old) old_len = fread(old, 1, (size_t)len, f);
        if (old) old[old_len] = 0;
      }
    }
    fclose(f);
  }
  char tmp[4200];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *o = fopen(tmp, "w");
  if (!o) {
    free(old);
    VFB_ERROR(VFB_EIO, "cannot write '%s': %s", tmp, strerror(errno));
  }
  /* Old lines whose key is not ours, in their order. */
  for (char *p = old; p && *p;) {
    size_t len = strcspn(p, "\n");
    size_t klen = strcspn(p, " =\t\n");
    bool ours = false;
    for (int k = 0; k < n; k++)
      if (strlen(keys[k]) == klen && !strncmp(p, keys[k], klen)) ours = true;
    if (!ours) fprintf(o, "%.*s\n", (int)len, p);
    p += len;
    if (*p == '\n') p++;
  }
  for (int k = 0; k < n; k++) {
    if (texts && texts[k])
      fprintf(o, "%s = %s\n", keys[k], texts[k]);
    else if (isfinite(values[k]))
      fprintf(o, "%s = %.6g\n", keys[k], values[k]);
    else
      fprintf(o, "%s = nan\n", keys[k]);
  }
  free(old);
  if (fclose(o) != 0 || rename(tmp, path) != 0)
    VFB_ERROR(VFB_EIO, "cannot write '%s': %s", path, strerror(errno));
  return VFB_SUCCESS;
}

int vfb_summary_read(const char *path, const char *key, char *value, size_t n) {
  FILE *f = fopen(path, "r");
  if (!f) return -1;
  char line[1024];
  size_t kl = strlen(key);
  int found = -1;
  while (fgets(line, sizeof line, f)) {
    if (strncmp(line, key, kl) || (line[kl] != ' ' && line[kl] != '=')) continue;
    char *eq = strchr(line, '=');
    if (!eq) continue;
    eq++;
    while (*eq == ' ') eq++;
    eq[strcspn(eq, "\r\n")] = 0;
    snprintf(value, n, "%s", eq);
    found = 0;
  }
  fclose(f);
  return found;
}
