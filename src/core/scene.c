/**
 * # Scene parsing (libinih) and validation
 *
 * libinih reads the lines; we count them ourselves in the reader callback so
 * that every message carries FILE:LINE. Multi-line values are switched off
 * (a continuation line would silently join two keys), and `#` starts an inline
 * comment as well as `;`.
 */
#include "core/scene.h"

#include "core/status.h"

#include <assert.h>
#include <errno.h>
#include <ini.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <fcntl.h>
#include <unistd.h>

#define VFB_SCENE_MAX_DEPTH 16
/* the largest scene file read (the paper's scenes are 1-3 kB) */
#define VFB_SCENE_MAX_BYTES (1L << 20)
#define VFB_TEXT_MAX        512

typedef struct {
  const vfb_param_def *def;
  char text[VFB_TEXT_MAX];    /* the value as written (or the default) */
  char origin[PATH_MAX + 16]; /* "file:line", "--set:N", "" for default */
  int file_id;                /* file that set it (duplicate detection), -1 default */
  double num;                 /* parsed NUM / INT / BOOL value */
  bool is_auto;
} vfb_value;

struct vfb_scene {
  char path[PATH_MAX];
  char name[256];
  size_t n;
  vfb_value *vals;
  int next_file_id;
};

/* ---------------------------------------------------------------------- */
/* Declarations                                                            */

static size_t count_defs(void) {
  size_t n = 0;
  for (int t = 0; vfb_param_tables[t]; t++)
    for (const vfb_param_def *d = vfb_param_tables[t]->defs; d->section; d++) n++;
  return n;
}

const vfb_param_def *vfb_param_find(const char *section, const char *key) {
  for (int t = 0; vfb_param_tables[t]; t++)
    for (const vfb_param_def *d = vfb_param_tables[t]->defs; d->section; d++)
      if (!strcmp(d->section, section) && !strcmp(d->key, key)) return d;
  return NULL;
}

static bool section_known(const char *section) {
  for (int t = 0; vfb_param_tables[t]; t++)
    for (const vfb_param_def *d = vfb_param_tables[t]->defs; d->section; d++)
      if (!strcmp(d->section, section)) return true;
  return false;
}

/* "a, b, c" list of a section's keys, for "what is allowed" messages. */
static void section_keys(const char *section, char *buf, size_t n) {
  size_t len = 0;
  buf[0] = 0;
  for (int t = 0; vfb_param_tables[t]; t++)
    for (const vfb_param_def *d = vfb_param_tables[t]->defs; d->section; d++)
      if (!strcmp(d->section, section) && len + strlen(d->key) + 3 < n) {
        len += (size_t)snprintf(buf + len, n - len, "%s%s", len ? ", " : "", d->key);
      }
}

static void section_list(char *buf, size_t n) {
  size_t len = 0;
  buf[0] = 0;
  for (int t = 0; vfb_param_tables[t]; t++)
    for (const vfb_param_def *d = vfb_param_tables[t]->defs; d->section; d++) {
      char probe[80];
      snprintf(probe, sizeof probe, "[%s]", d->section);
      if (strstr(buf, probe)) continue;
      if (len + strlen(probe) + 3 < n)
        len += (size_t)snprintf(buf + len, n - len, "%s%s", len ? " " : "", probe);
    }
}

static vfb_value *value_of(const vfb_scene *sc, const char *section, const char *key) {
  for (size_t i = 0; i < sc->n; i++)
    if (!strcmp(sc->vals[i].def->section, section) && !strcmp(sc->vals[i].def->key, key))
      return &sc->vals[i];
  return NULL;
}

static vfb_value *value_skey(const vfb_scene *sc, const char *skey) {
  char section[128];
  const char *dot = strchr(skey, '.');
  if (!dot || (size_t)(dot - skey) >= sizeof section) {
    fprintf(stderr, "vfb: internal error: bad parameter name '%s'\n", skey);
    abort();
  }
  memcpy(section, skey, (size_t)(dot - skey));
  section[dot - skey] = 0;
  vfb_value *v = value_of(sc, section, dot + 1);
  if (!v) {
    fprintf(stderr, "vfb: internal error: undeclared parameter '%s'\n", skey);
    abort();
  }
  return v;
}

/* ---------------------------------------------------------------------- */
/* Conversion and range checks                                             */

static void allowed_text(const vfb_param_def *d, char *buf, size_t n) {
  switch (d->type) {
  case VFB_P_NUM:
  case VFB_P_INT: {
    const char *what = d->type == VFB_P_INT ? "an integer" : "a number";
    char lo[64] = "", hi[64] = "";
    if (!(d->flags & VFB_P_NOMIN))
      snprintf(lo, sizeof lo, " %s %g", (d->flags & VFB_P_MIN_OPEN) ? ">" : ">=", d->min);
    if (!(d->flags & VFB_P_NOMAX))
      snprintf(hi, sizeof hi, "%s %s %g", lo[0] ? " and" : "",
               (d->flags & VFB_P_MAX_OPEN) ? "<" : "<=", d->max);
    snprintf(buf, n, "%s%s%s%s [%s]%s", what, lo, hi, "", d->unit,
             (d->flags & VFB_P_AUTO) ? ", or auto" : "");
    break;
  }
  case VFB_P_BOOL: snprintf(buf, n, "true or false"); break;
  case VFB_P_CHOICE: {
    size_t len = (size_t)snprintf(buf, n, "one of ");
    const char *c = d->choices;
    while (*c && len + 4 < n) {
      if (*c == '|') {
        len += (size_t)snprintf(buf + len, n - len, ", ");
      } else {
        buf[len++] = *c;
        buf[len] = 0;
      }
      c++;
    }
    break;
  }
  case VFB_P_STR: snprintf(buf, n, "any text"); break;
  }
}

static bool choice_ok(const char *choices, const char *word) {
  size_t wl = strlen(word);
  const char *c = choices;
  while (*c) {
    const char *bar = strchr(c, '|');
    size_t len = bar ? (size_t)(bar - c) : strlen(c);
    if (len == wl && !strncmp(c, word, len)) return true;
    if (!bar) break;
    c = bar + 1;
  }
  return false;
}

/* Convert `text` for `d` into v; on error write "what is wrong; what is allowed". */
static int convert(const vfb_param_def *d, const char *text, vfb_value *v, char *why, size_t n) {
  char allowed[512];
  allowed_text(d, allowed, sizeof allowed);
  v->is_auto = false;
  switch (d->type) {
  case VFB_P_NUM:
  case VFB_P_INT: {
    if ((d->flags & VFB_P_AUTO) && !strcmp(text, "auto")) {
      v->is_auto = true;
      v->num = NAN;
      return 0;
    }
    char *end = NULL;
    errno = 0;
    double x;
    /* decimal notation only: strtod also reads hex (0x10), inf and nan */
    bool decimal = text[strspn(text, "0123456789+-.eE")] == 0;
    if (d->type == VFB_P_INT) {
      long l = strtol(text, &end, 10);
      x = (double)l;
    } else {
      x = strtod(text, &end);
      /* an underflow (1e-320, a subnormal, or 1e-400, zero) is a finite number */
      if (errno == ERANGE && fabs(x) < 1.0) errno = 0;
    }
    if (!text[0] || !decimal || end == text || *end || errno == ERANGE || !isfinite(x)) {
      snprintf(why, n, "%s.%s = '%s' is not %s; allowed: %s", d->section, d->key, text,
               d->type == VFB_P_INT                       ? "an integer"
               : strstr(text, "0x") || strstr(text, "0X") ? "a number in decimal notation"
                                                          : "a finite number",
               allowed);
      return -1;
    }
    bool bad = false;
    if (!(d->flags & VFB_P_NOMIN))
      bad |= (d->flags & VFB_P_MIN_OPEN) ? !(x > d->min) : !(x >= d->min);
    if (!(d->flags & VFB_P_NOMAX))
      bad |= (d->flags & VFB_P_MAX_OPEN) ? !(x < d->max) : !(x <= d->max);
    if (bad) {
      snprintf(why, n, "%s.%s = %s is out of range; allowed: %s", d->section, d->key, text,
               allowed);
      return -1;
    }
    v->num = x;
    return 0;
  }
  case VFB_P_BOOL:
    if (!strcmp(text, "true") || !strcmp(text, "yes") || !strcmp(text, "on") ||
        !strcmp(text, "1")) {
      v->num = 1;
      return 0;
    }
    if (!strcmp(text, "false") || !strcmp(text, "no") || !strcmp(text, "off") ||
        !strcmp(text, "0")) {
      v->num = 0;
      return 0;
    }
    snprintf(why, n, "%s.%s = '%s' is not a boolean; allowed: %s", d->section, d->key, text,
             allowed);
    return -1;
  case VFB_P_CHOICE:
    if (choice_ok(d->choices, text)) return 0;
    snprintf(why, n, "%s.%s = '%s' is not a known choice; allowed: %s", d->section, d->key, text,
             allowed);
    return -1;
  case VFB_P_STR: return 0;
  }
  return 0;
}

/* ---------------------------------------------------------------------- */
/* Construction                                                            */

static vfb_scene *scene_new(void) {
  vfb_scene *sc = calloc(1, sizeof *sc);
  if (!sc) return NULL;
  sc->n = count_defs();
  assert(sc->n > 0); /* the core table of params.c always declares keys */
  sc->vals = calloc(sc->n, sizeof *sc->vals);
  if (!sc->vals) {
    free(sc);
    return NULL;
  }
  size_t i = 0;
  for (int t = 0; vfb_param_tables[t]; t++)
    for (const vfb_param_def *d = vfb_param_tables[t]->defs; d->section; d++, i++) {
      vfb_value *v = &sc->vals[i];
      char why[1024];
      v->def = d;
      v->file_id = -1;
      snprintf(v->text, sizeof v->text, "%s", d->def);
      if (convert(d, d->def, v, why, sizeof why) != 0 && d->type != VFB_P_STR) {
        fprintf(stderr, "vfb: internal error: default of %s.%s: %s\n", d->section, d->key, why);
        abort();
      }
    }
  return sc;
}

vfb_scene *vfb_scene_defaults(void) {
  vfb_scene *sc = scene_new();
  if (sc) snprintf(sc->name, sizeof sc->name, "defaults");
  return sc;
}

void vfb_scene_free(vfb_scene *sc) {
  if (!sc) return;
  free(sc->vals);
  free(sc);
}

/* ---------------------------------------------------------------------- */
/* The parser                                                              */

typedef struct {
  vfb_scene *sc;
  const char *file;   /* as the user named it, for messages */
  char dir[PATH_MAX]; /* folder of the file, for includes */
  int line;           /* current line (counted by the reader) */
  int file_id;
  int depth;
  char (*stack)[PATH_MAX]; /* realpaths of the include chain */
  bool seen_section;
  int failed; /* first failure recorded */
  FILE *fp;
  const char *text; /* in-memory source (vfb_scene_load_string) */
  size_t text_pos;
} parse_ctx;

static int parse_file(vfb_scene *sc, const char *path, const char *from, int depth,
                      char (*stack)[PATH_MAX]);

static int ctx_fail(parse_ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int ctx_fail(parse_ctx *c, const char *fmt, ...) {
  if (c->failed) return 0;
  char msg[1536];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  vfb_error_set("%s:%d: %s", c->file, c->line, msg);
  c->failed = VFB_EINVAL;
  return 0; /* tell inih to record an error */
}

/* Check a section header as the reader sees it, so that an unknown section is
 * reported at its own line (inih only tells us of sections through keys). */
static char *check_header(parse_ctx *c, char *line) {
  const char *p = line;
  while (*p == ' ' || *p == '\t') p++;
  if (*p != '[') return line;
  const char *end = strchr(p, ']');
  if (!end) return line; /* inih reports the syntax error */
  if (end[1 + strspn(end + 1, " \t\r\n")] != 0) {
    ctx_fail(c, "text after the section header [%.*s]; allowed: [section] alone on its line",
             (int)(end - p - 1), p + 1);
    return NULL;
  }
  char name[128];
  size_t len = (size_t)(end - p - 1);
  if (len >= sizeof name) len = sizeof name - 1;
  memcpy(name, p + 1, len);
  name[len] = 0;
  if (!section_known(name)) {
    char list[2048];
    section_list(list, sizeof list);
    ctx_fail(c, "unknown section [%s]; allowed: %s", name, list);
    return NULL; /* stop reading */
  }
  return line;
}

/* Hand inih one line without its comment: inih's line buffer is short (200
 * characters in Debian's build, whatever ini_max_line says), and comments are
 * what make lines long. A '#' or ';' at the start or after a blank starts a
 * comment, as inih itself has it. */
static char *hand_over(parse_ctx *c, const char *line, char *str, int num) {
  size_t len = strcspn(line, "\r\n");
  for (size_t i = 0; i < len; i++)
    if ((line[i] == '#' || line[i] == ';') &&
        (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t')) {
      len = i;
      break;
    }
  while (len > 0 && (line[len - 1] == ' ' || line[len - 1] == '\t')) len--;
  if (len + 2 > (size_t)num) {
    ctx_fail(c, "line longer than %d characters without its comment; allowed: shorter lines",
             num - 2);
    return NULL;
  }
  memcpy(str, line, len);
  str[len] = '\n';
  str[len + 1] = 0;
  return check_header(c, str);
}

static char *reader_file(char *str, int num, void *stream) {
  parse_ctx *c = stream;
  char *line = NULL;
  size_t cap = 0;
  errno = 0;
  ssize_t got = getline(&line, &cap, c->fp);
  if (got < 0) {
    free(line);
    if (!feof(c->fp)) { /* an allocation or read failure is not the end of the file */
      c->line++;
      ctx_fail(c, "cannot read this line: %s; allowed: a readable scene file",
               strerror(errno ? errno : EIO));
    }
    return NULL;
  }
  c->line++;
  if (strlen(line) != (size_t)got) {
    free(line);
    ctx_fail(c, "a NUL byte in this line; allowed: text");
    return NULL;
  }
  char *r = hand_over(c, line, str, num);
  free(line);
  return r;
}

static char *reader_text(char *str, int num, void *stream) {
  parse_ctx *c = stream;
  const char *p = c->text + c->text_pos;
  if (!*p) return NULL;
  size_t len = strcspn(p, "\n");
  c->text_pos += len + (p[len] == '\n');
  c->line++;
  char *line = strndup(p, len);
  if (!line) return NULL;
  char *r = hand_over(c, line, str, num);
  free(line);
  return r;
}

static int assign(vfb_scene *sc, const vfb_param_def *d, const char *value, const char *origin,
                  int file_id, char *why, size_t n) {
  vfb_value *v = value_of(sc, d->section, d->key);
  vfb_value tmp = *v;
  if (strlen(value) >= sizeof v->text) {
    snprintf(why, n, "%s.%s: value longer than %zu characters", d->section, d->key,
             sizeof v->text - 1);
    return -1;
  }
  if (convert(d, value, &tmp, why, n) != 0) return -1;
  snprintf(tmp.text, sizeof tmp.text, "%s", value);
  snprintf(tmp.origin, sizeof tmp.origin, "%s", origin);
  tmp.file_id = file_id;
  *v = tmp;
  return 0;
}

static int handler(void *user, const char *section, const char *name, const char *value) {
  parse_ctx *c = user;
  if (c->failed) return 1;
  if (!section[0] && !strcmp(name, "include")) {
    if (!value[0]) return ctx_fail(c, "include needs a file name; allowed: include = path");
    char path[PATH_MAX];
    int len = value[0] == '/' ? snprintf(path, sizeof path, "%s", value)
                              : snprintf(path, sizeof path, "%s/%s", c->dir, value);
    if (len < 0 || (size_t)len >= sizeof path)
      return ctx_fail(c, "include path longer than %d characters; allowed: a shorter path",
                      PATH_MAX - 1);
    char from[PATH_MAX + 32];
    snprintf(from, sizeof from, "%s:%d", c->file, c->line);
    int st = parse_file(c->sc, path, from, c->depth + 1, c->stack);
    if (st) c->failed = st; /* message already set by the inner file */
    return st ? 0 : 1;
  }
  if (!section[0]) {
    return ctx_fail(c,
                    "key '%s' outside any section; allowed before the first section: "
                    "include = path",
                    name);
  }
  if (!strcmp(name, "include"))
    return ctx_fail(c, "include inside [%s]; allowed: include only before the first section",
                    section);
  if (!section_known(section)) {
    char list[2048];
    section_list(list, sizeof list);
    return ctx_fail(c, "unknown section [%s]; allowed: %s", section, list);
  }
  const vfb_param_def *d = vfb_param_find(section, name);
  if (!d) {
    char keys[2048];
    section_keys(section, keys, sizeof keys);
    return ctx_fail(c, "unknown key '%s' in [%s]; allowed: %s", name, section, keys);
  }
  vfb_value *v = value_of(c->sc, section, name);
  if (v->file_id == c->file_id)
    return ctx_fail(c, "%s.%s given twice (first at %s); allowed: each key once per file", section,
                    name, v->origin);
  char origin[PATH_MAX + 32], why[1536];
  snprintf(origin, sizeof origin, "%s:%d", c->file, c->line);
  if (assign(c->sc, d, value, origin, c->file_id, why, sizeof why) != 0)
    return ctx_fail(c, "%s", why);
  return 1;
}

static void configure_inih(void) {
  ini_allow_multiline = false;
  ini_inline_comment_prefixes = (char *)"#;";
  ini_start_comment_prefixes = (char *)"#;";
  ini_use_stack = false;
  ini_max_line = 4096;
  ini_allow_realloc = false;
  ini_stop_on_first_error = true;
}

static int run_parser(parse_ctx *c, ini_reader reader) {
  configure_inih();
  int r = ini_parse_stream(reader, c, handler, c);
  if (c->failed) return c->failed;
  if (r > 0) {
    c->line = r;
    vfb_error_set("%s:%d: cannot parse this line; allowed: [section], key = value, # comment",
                  c->file, r);
    return VFB_EINVAL;
  }
  if (r < 0) {
    vfb_error_set("%s: out of memory while parsing", c->file);
    return VFB_ENOMEM;
  }
  return VFB_SUCCESS;
}

static int parse_file(vfb_scene *sc, const char *path, const char *from, int depth,
                      char (*stack)[PATH_MAX]) {
  const char *where = from ? from : path;
  char real[PATH_MAX];
  if (depth >= VFB_SCENE_MAX_DEPTH)
    VFB_ERROR(VFB_EINVAL, "%s: includes nested deeper than %d; allowed: a shallower chain", where,
              VFB_SCENE_MAX_DEPTH);
  /* O_NONBLOCK: a FIFO must not block the open; only regular files are read */
  int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    if (from)
      VFB_ERROR(VFB_EINVAL, "%s: cannot open included file '%s': %s; allowed: a readable file",
                from, path, strerror(errno));
    VFB_ERROR(VFB_EINVAL, "%s: cannot open scene: %s; allowed: a readable scene file", path,
              strerror(errno));
  }
  struct stat sb;
  if (fstat(fd, &sb) != 0 || !S_ISREG(sb.st_mode) || sb.st_size > VFB_SCENE_MAX_BYTES) {
    bool reg = S_ISREG(sb.st_mode);
    close(fd);
    const char *what = !reg && S_ISDIR(sb.st_mode) ? "a folder"
                       : reg                       ? "too large"
                                                   : "not a regular file";
    if (from)
      VFB_ERROR(VFB_EINVAL,
                "%s: included file '%s' is %s; allowed: a regular file of at most %ld bytes", from,
                path, what, VFB_SCENE_MAX_BYTES);
    VFB_ERROR(VFB_EINVAL, "%s: the scene is %s; allowed: a regular file of at most %ld bytes", path,
              what, VFB_SCENE_MAX_BYTES);
  }
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  FILE *fp = fdopen(fd, "r");
  if (!fp) {
    close(fd);
    VFB_ERROR(VFB_ENOMEM, "%s: out of memory opening the scene", where);
  }
  if (!realpath(path, real)) snprintf(real, sizeof real, "%s", path);
  for (int i = 0; i < depth; i++)
    if (!strcmp(stack[i], real)) {
      fclose(fp);
      VFB_ERROR(VFB_EINVAL,
                "%s: include cycle: '%s' includes itself through the chain; "
                "allowed: includes without cycles",
                where, path);
    }
  memcpy(stack[depth], real, sizeof real);
  parse_ctx c = {0};
  c.sc = sc;
  c.file = path;
  c.fp = fp;
  c.depth = depth;
  c.stack = stack;
  c.file_id = sc->next_file_id++;
  snprintf(c.dir, sizeof c.dir, "%s", path);
  char *slash = strrchr(c.dir, '/');
  if (slash)
    *slash = 0;
  else
    snprintf(c.dir, sizeof c.dir, ".");
  int st = run_parser(&c, reader_file);
  if (!st && ferror(fp)) {
    vfb_error_set("%s: read error; allowed: a readable scene file", path);
    st = VFB_EINVAL;
  }
  fclose(fp);
  return st;
}

static void set_name(vfb_scene *sc, const char *path) {
  const char *base = strrchr(path, '/');
  base = base ? base + 1 : path;
  snprintf(sc->name, sizeof sc->name, "%s", base);
  char *dot = strrchr(sc->name, '.');
  if (dot && dot != sc->name) *dot = 0;
}

static int validate(vfb_scene *sc) {
  for (int t = 0; vfb_param_tables[t]; t++)
    if (vfb_param_tables[t]->validate) VFB_TRY(vfb_param_tables[t]->validate(sc));
  const char *nm = vfb_scene_str(sc, "run.name");
  if (nm[0]) snprintf(sc->name, sizeof sc->name, "%.255s", nm);
  return VFB_SUCCESS;
}

int vfb_scene_set(vfb_scene *sc, const char *assignment, int index) {
  char origin[32];
  snprintf(origin, sizeof origin, "--set:%d", index);
  const char *eq = strchr(assignment, '=');
  const char *dot = strchr(assignment, '.');
  if (!eq || !dot || dot > eq)
    VFB_ERROR(VFB_EINVAL, "%s: '%s' is not an override; allowed: section.key=value", origin,
              assignment);
  char section[128] = "", key[128] = "";
  size_t sl = (size_t)(dot - assignment), kl = (size_t)(eq - dot - 1);
  if (sl == 0 || sl >= sizeof section || kl == 0 || kl >= sizeof key)
    VFB_ERROR(VFB_EINVAL, "%s: '%s' is not an override; allowed: section.key=value", origin,
              assignment);
  memcpy(section, assignment, sl);
  memcpy(key, dot + 1, kl);
  /* trim spaces around key and value */
  while (kl && key[kl - 1] == ' ') key[--kl] = 0;
  const char *value = eq + 1;
  while (*value == ' ' || *value == '\t') value++;
  /* a file's value has its trailing blanks cut: so has an override's */
  char vbuf[VFB_TEXT_MAX + 1];
  size_t vl = strlen(value);
  while (vl && (value[vl - 1] == ' ' || value[vl - 1] == '\t')) vl--;
  if (vl > VFB_TEXT_MAX) vl = VFB_TEXT_MAX; /* assign() reports the length */
  memcpy(vbuf, value, vl);
  vbuf[vl] = 0;
  value = vbuf;
  if (!section_known(section)) {
    char list[2048];
    section_list(list, sizeof list);
    VFB_ERROR(VFB_EINVAL, "%s: unknown section [%s]; allowed: %s", origin, section, list);
  }
  const vfb_param_def *d = vfb_param_find(section, key);
  if (!d) {
    char keys[2048];
    section_keys(section, keys, sizeof keys);
    VFB_ERROR(VFB_EINVAL, "%s: unknown key '%s' in [%s]; allowed: %s", origin, key, section, keys);
  }
  char why[1536];
  if (assign(sc, d, value, origin, -2 - index, why, sizeof why) != 0)
    VFB_ERROR(VFB_EINVAL, "%s: %s", origin, why);
  return VFB_SUCCESS;
}

/* A new scene named after `name`, with an include stack; NULL on no memory. */
static vfb_scene *scene_begin(const char *name, char (**stack)[PATH_MAX]) {
  vfb_scene *sc = scene_new();
  *stack = sc ? calloc(VFB_SCENE_MAX_DEPTH, PATH_MAX) : NULL;
  if (!*stack) {
    vfb_scene_free(sc);
    vfb_error_set("out of memory");
    return NULL;
  }
  snprintf(sc->path, sizeof sc->path, "%s", name);
  set_name(sc, name);
  return sc;
}

/* Validate and hand over the scene, or free it on failure. */
static int scene_end(vfb_scene *sc, char (*stack)[PATH_MAX], int st, vfb_scene **out) {
  free(stack);
  if (!st) st = validate(sc);
  if (st) {
    vfb_scene_free(sc);
    return st;
  }
  *out = sc;
  return VFB_SUCCESS;
}

int vfb_scene_load(const char *path, const char *const *sets, int nset, vfb_scene **out) {
  *out = NULL;
  char(*stack)[PATH_MAX];
  vfb_scene *sc = scene_begin(path, &stack);
  if (!sc) return VFB_ENOMEM;
  int st = parse_file(sc, path, NULL, 0, stack);
  for (int i = 0; !st && i < nset; i++) st = vfb_scene_set(sc, sets[i], i + 1);
  return scene_end(sc, stack, st, out);
}

int vfb_scene_load_string(const char *name, const char *text, vfb_scene **out) {
  *out = NULL;
  char(*stack)[PATH_MAX];
  vfb_scene *sc = scene_begin(name, &stack);
  if (!sc) return VFB_ENOMEM;
  parse_ctx c = {0};
  c.sc = sc;
  c.file = name;
  c.text = text;
  c.stack = stack;
  c.file_id = sc->next_file_id++;
  snprintf(c.dir, sizeof c.dir, ".");
  snprintf(stack[0], PATH_MAX, "<string:%s>", name);
  return scene_end(sc, stack, run_parser(&c, reader_text), out);
}

/* ---------------------------------------------------------------------- */
/* Getters                                                                 */

double vfb_scene_num(const vfb_scene *sc, const char *skey) { return value_skey(sc, skey)->num; }
long vfb_scene_int(const vfb_scene *sc, const char *skey) {
  return (long)value_skey(sc, skey)->num;
}
bool vfb_scene_bool(const vfb_scene *sc, const char *skey) {
  return value_skey(sc, skey)->num != 0;
}
const char *vfb_scene_str(const vfb_scene *sc, const char *skey) {
  return value_skey(sc, skey)->text;
}
bool vfb_scene_is(const vfb_scene *sc, const char *skey, const char *word) {
  return !strcmp(value_skey(sc, skey)->text, word);
}
bool vfb_scene_is_auto(const vfb_scene *sc, const char *skey) {
  return value_skey(sc, skey)->is_auto;
}
bool vfb_scene_given(const vfb_scene *sc, const char *skey) {
  return value_skey(sc, skey)->origin[0] != 0;
}
const char *vfb_scene_origin(const vfb_scene *sc, const char *skey, char *buf, size_t n) {
  const vfb_value *v = value_skey(sc, skey);
  snprintf(buf, n, "%s", v->origin[0] ? v->origin : "default");
  return buf;
}
const char *vfb_scene_name(const vfb_scene *sc) { return sc->name; }
const char *vfb_scene_path(const vfb_scene *sc) { return sc->path; }

int vfb_scene_fail(const vfb_scene *sc, const char *skey, const char *fmt, ...) {
  const vfb_value *v = value_skey(sc, skey);
  char msg[1536];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  if (v->origin[0])
    vfb_error_set("%s: %s", v->origin, msg);
  else
    vfb_error_set("%s: %s (%s.%s is at its default %s)", sc->path, msg, v->def->section,
                  v->def->key, v->text);
  return VFB_EINVAL;
}

/* ---------------------------------------------------------------------- */
/* Writers                                                                 */

void vfb_scene_write(const vfb_scene *sc, FILE *f, const char *only_section) {
  const char *last = "";
  fprintf(f, "# resolved scene '%s' from %s: every parameter, defaults included\n", sc->name,
          sc->path);
  for (size_t i = 0; i < sc->n; i++) {
    const vfb_value *v = &sc->vals[i];
    if (only_section && strcmp(only_section, v->def->section)) continue;
    if (strcmp(last, v->def->section)) {
      fprintf(f, "\n[%s]\n", v->def->section);
      last = v->def->section;
    }
    char line[1024];
    snprintf(line, sizeof line, "%s = %s", v->def->key, v->text);
    fprintf(f, "%-40s # [%s] %s (%s)\n", line, v->def->unit, v->def->doc,
            v->origin[0] ? v->origin : "default");
  }
}

static bool listed(const char *const *sections, const char *section) {
  for (int i = 0; sections[i]; i++)
    if (!strcmp(sections[i], section)) return true;
  return false;
}

void vfb_scene_print(const vfb_scene *sc, FILE *f) { vfb_scene_print_sections(sc, f, NULL); }

void vfb_scene_print_sections(const vfb_scene *sc, FILE *f, const char *const *sections) {
  const char *last = "";
  for (size_t i = 0; i < sc->n; i++) {
    const vfb_value *v = &sc->vals[i];
    if (sections && !listed(sections, v->def->section)) continue;
    if (strcmp(last, v->def->section)) {
      fprintf(f, "[%s]\n", v->def->section);
      last = v->def->section;
    }
    fprintf(f, "  %-22s = %-16s %-8s %s%s\n", v->def->key, v->text[0] ? v->text : "\"\"",
            v->def->unit, v->origin[0] ? "" : "(default) ", v->def->doc);
  }
}

/* ---------------------------------------------------------------------- */
/* Identity (checkpoints)                                                  */

/* Keys that a restart may change: each table lists them (the length of the
 * run, its name, what and how often it writes, the threads). Everything else
 * is the physics. */
static bool identity_skips(const vfb_param_def *d) {
  size_t sl = strlen(d->section);
  for (int t = 0; vfb_param_tables[t]; t++)
    for (const char *const *k = vfb_param_tables[t]->restart_keys; k && *k; k++)
      if (!strncmp(*k, d->section, sl) && (*k)[sl] == '.' &&
          (!strcmp(*k + sl + 1, "*") || !strcmp(*k + sl + 1, d->key)))
        return true;
  return false;
}

char *vfb_scene_identity(const vfb_scene *sc) {
  size_t cap = 4096, len = 0;
  char *buf = malloc(cap);
  if (!buf) return NULL;
  buf[0] = 0;
  for (size_t i = 0; i < sc->n; i++) {
    const vfb_value *v = &sc->vals[i];
    if (identity_skips(v->def)) continue;
    char line[VFB_TEXT_MAX + 200];
    bool numeric =
        (v->def->type == VFB_P_NUM || v->def->type == VFB_P_INT || v->def->type == VFB_P_BOOL) &&
        !v->is_auto;
    /* the shortest of %.15g .. %.17g that reads back as the same double */
    char num[40];
    for (int prec = 15; numeric && prec <= 17; prec++) {
      snprintf(num, sizeof num, "%.*g", prec, v->num);
      if (strtod(num, NULL) == v->num) break;
    }
    int k = numeric ? snprintf(line, sizeof line, "%s.%s = %s\n", v->def->section, v->def->key, num)
                    : snprintf(line, sizeof line, "%s.%s = %s\n", v->def->section, v->def->key,
                               v->text);
    if (k < 0) continue;
    size_t kl = strlen(line);
    if (len + kl + 1 > cap) {
      char *nb = realloc(buf, 2 * cap + kl);
      if (!nb) {
        free(buf);
        return NULL;
      }
      buf = nb;
      cap = 2 * cap + kl;
    }
    memcpy(buf + len, line, kl + 1);
    len += kl;
  }
  return buf;
}

uint64_t vfb_hash64(const void *data, size_t n, uint64_t h) {
  const unsigned char *p = data;
  for (size_t i = 0; i < n; i++) {
    h ^= p[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

void vfb_identity_diff(const char *a, const char *b, char *out, size_t n) {
  /* the first key whose line differs, in either text */
  const char *pa = a ? a : "", *pb = b ? b : "";
  snprintf(out, n, "the scene differs");
  while (*pa || *pb) {
    size_t la = strcspn(pa, "\n"), lb = strcspn(pb, "\n");
    if (la != lb || strncmp(pa, pb, la)) {
      size_t ka = strcspn(pa, "="), kb = strcspn(pb, "=");
      if (ka > la) ka = la;
      if (kb > lb) kb = lb;
      if (ka == kb && !strncmp(pa, pb, ka) && ka > 1)
        snprintf(out, n, "%.*s: the checkpoint's%.*s, this scene's%.*s", (int)(ka - 1), pa,
                 (int)(la - ka - 1), pa + ka + 1, (int)(lb - kb - 1), pb + kb + 1);
      else
        snprintf(out, n, "the checkpoint has '%.*s' where this scene has '%.*s'", (int)la, pa,
                 (int)lb, pb);
      return;
    }
    pa += la + (pa[la] == '\n');
    pb += lb + (pb[lb] == '\n');
  }
}
