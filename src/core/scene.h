/**
 * # Scenes: parameters, parsing, validation
 *
 * A scene is an INI file (`[section]`, `key = value`, `#` comments) in SI
 * units; angles are in degrees in keys ending `_deg`. It is parsed with
 * libinih. A scene may start with `include = other.scene` (path relative to the
 * including file) to inherit a base scene; later lines override it.
 *
 * ## Parameter tables
 * Every key that any stage understands is declared once, in a table of
 * `vfb_param_def` (type, default, range, unit, one line of documentation).
 * The common tables (run, material, gas, bed, domain, grid, vibration, flow,
 * output) live in src/core/params.c; the closures' keys (drag, kinetic,
 * friction, closures) in src/closures/params.c; a stage adds its own keys in
 * src/<stage>/params.c. src/stages/registry.c lists every table in
 * `vfb_param_tables`. The parser rejects every section and key that no table
 * declares.
 *
 * ## Errors
 * Every bad input gives one message `FILE:LINE: what is wrong; what is
 * allowed` (via vfb_last_error()) and VFB_EINVAL; `--set` overrides are
 * reported as `--set:N`. Nothing is written by the parser.
 *
 * ## Reading values
 * Values are looked up as "section.key": `vfb_scene_num(sc, "bed.height")`.
 * Asking for a key that no table declares is a programming error and aborts.
 */
#ifndef VFB_SCENE_H
#define VFB_SCENE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

typedef enum {
  VFB_P_NUM,    /* real number */
  VFB_P_INT,    /* integer */
  VFB_P_BOOL,   /* true/false, yes/no, on/off, 1/0 */
  VFB_P_CHOICE, /* one word of `choices` ("a|b|c") */
  VFB_P_STR,    /* free text (a path, a name) */
} vfb_ptype;

enum {
  VFB_P_MIN_OPEN = 1u << 0, /* value must be > min (else >= min) */
  VFB_P_MAX_OPEN = 1u << 1, /* value must be < max (else <= max) */
  VFB_P_AUTO = 1u << 2,     /* the word `auto` is allowed instead of a number */
  VFB_P_NOMIN = 1u << 3,    /* no lower bound */
  VFB_P_NOMAX = 1u << 4,    /* no upper bound */
};

/* The tables of every params.c fill these members by position: their order is
 * part of the API (8 bytes of padding a key is the price). */
// NOLINTNEXTLINE(clang-analyzer-optin.performance.Padding): positional initializers
typedef struct {
  const char *section; /* e.g. "friction" */
  const char *key;     /* e.g. "delta" */
  vfb_ptype type;
  const char *def; /* default, as text ("" for an unset string) */
  double min, max; /* range of NUM/INT (see flags) */
  unsigned flags;
  const char *choices; /* CHOICE: "a|b|c" */
  const char *unit;    /* SI unit, "-" for dimensionless */
  const char *doc;     /* one line: meaning and source */
} vfb_param_def;

typedef struct vfb_scene vfb_scene;

/* A cross-key check of one table: return VFB_EINVAL through vfb_scene_fail(). */
typedef int (*vfb_scene_validator)(const vfb_scene *sc);

typedef struct {
  const char *name;             /* "common", "column1d", ... */
  const vfb_param_def *defs;    /* terminated by a {NULL} entry */
  vfb_scene_validator validate; /* may be NULL */
  /* The keys a restart may change ("section.key", or "section.*" for the
   * whole section; NULL-terminated, or NULL for none): left out of the
   * checkpoints' identity. */
  const char *const *restart_keys;
} vfb_param_table;

/* The NULL-terminated list of all tables, in the order scene.resolved writes
 * them (src/stages/registry.c). */
extern const vfb_param_table *const vfb_param_tables[];

/* Parse `path` (with includes) and apply `nset` overrides "section.key=value".
 * On success *out holds a new scene (free with vfb_scene_free). */
int vfb_scene_load(const char *path, const char *const *sets, int nset, vfb_scene **out);
/* A scene holding only defaults (for tests and notebooks). */
vfb_scene *vfb_scene_defaults(void);
/* Parse scene text given in memory (tests, notebooks); `name` names it in
 * messages. Includes are resolved relative to the current directory. */
int vfb_scene_load_string(const char *name, const char *text, vfb_scene **out);
/* Apply one more override "section.key=value" reported as `--set:index`. */
int vfb_scene_set(vfb_scene *sc, const char *assignment, int index);
void vfb_scene_free(vfb_scene *sc);

/* Typed getters ("section.key"). */
double vfb_scene_num(const vfb_scene *sc, const char *skey);
long vfb_scene_int(const vfb_scene *sc, const char *skey);
bool vfb_scene_bool(const vfb_scene *sc, const char *skey);
const char *vfb_scene_str(const vfb_scene *sc, const char *skey);
bool vfb_scene_is(const vfb_scene *sc, const char *skey, const char *word);
bool vfb_scene_is_auto(const vfb_scene *sc, const char *skey);
/* True when the scene (or --set) gave the key, false for a default. */
bool vfb_scene_given(const vfb_scene *sc, const char *skey);
/* Where the key was given: "file:line", "--set:N" or "default". */
const char *vfb_scene_origin(const vfb_scene *sc, const char *skey, char *buf, size_t n);

/* The scene's name (file stem, or [run] name) and path. */
const char *vfb_scene_name(const vfb_scene *sc);
const char *vfb_scene_path(const vfb_scene *sc);

/* Report a bad value of `skey` as "ORIGIN: message" and return VFB_EINVAL. */
int vfb_scene_fail(const vfb_scene *sc, const char *skey, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Write every parameter (resolved value, unit, origin, doc) as a scene that
 * parses again; `only_section` NULL for all sections. */
void vfb_scene_write(const vfb_scene *sc, FILE *f, const char *only_section);
/* Print the parameters a human wants to see (aligned, with units). */
void vfb_scene_print(const vfb_scene *sc, FILE *f);
/* The same for the sections listed ({NULL}-terminated; NULL: all). */
void vfb_scene_print_sections(const vfb_scene *sc, FILE *f, const char *const *sections);

/* The scene's identity for checkpoints: "section.key = value" lines (numbers
 * to all digits) of every key that decides the physics, i.e. all but what a
 * restart may change (run.t_end, run.name, run.checkpoint_interval,
 * run.progress, [output], the series, averaging and thread keys). malloc'd;
 * NULL when out of memory. */
char *vfb_scene_identity(const vfb_scene *sc);
/* FNV-1a, 64 bits, continuing from h (start with VFB_HASH64_INIT). */
#define VFB_HASH64_INIT 0xcbf29ce484222325ULL
uint64_t vfb_hash64(const void *data, size_t n, uint64_t h);
/* "key: the checkpoint's A, this scene's B" for the first line in which two
 * identities differ. */
void vfb_identity_diff(const char *checkpoint, const char *scene, char *out, size_t n);

/* Lookup of a declaration (NULL if none). */
const vfb_param_def *vfb_param_find(const char *section, const char *key);

#endif
