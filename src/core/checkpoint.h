/**
 * # Checkpoint files: version, scene identity, size, checksum
 *
 * The envelope of the dem and column1d checkpoints (tfm2d's binary format 3
 * carries the same in its own header, src/tfm2d/checkpoint.c):
 *
 *     vfb checkpoint KIND VERSION\n
 *     identity N\n      N bytes: the scene's identity (vfb_scene_identity)
 *     body N\n          N bytes: the stage's state (text or binary)
 *     checksum HEX\n    FNV-1a (vfb_hash64) of every byte before this line
 *
 * A file is written to PATH.tmp and renamed only when complete. Reading it
 * checks, in this order, the kind and version, the size (truncated or with
 * bytes appended), the checksum and the identity (a mismatch names the
 * first key that differs); the stage then checks the fields of its body.
 */
#ifndef VFB_CHECKPOINT_H
#define VFB_CHECKPOINT_H

#include "core/scene.h"

#include <stddef.h>
#include <stdio.h>

typedef struct {
  char *buf;        /* the whole file (malloc'd) */
  const char *body; /* the stage's state, inside buf */
  size_t body_n;    /* its bytes */
  size_t body_off;  /* its offset in the file */
} vfb_checkpoint;

/* Write body (n bytes) with kind, version and identity to path (through
 * path.tmp). VFB_EIO with the path and errno (also in *err when not NULL). */
int vfb_checkpoint_write(const char *path, const char *kind, int version, const char *identity,
                         const void *body, size_t n, int *err);

/* Read path and check its envelope against kind, version and identity;
 * a file over max_bytes or not a regular file is refused. VFB_EINVAL with
 * what differs ("PATH: ..."). Free ck with vfb_checkpoint_free. */
int vfb_checkpoint_read(const char *path, const char *kind, int version, const char *identity,
                        size_t max_bytes, vfb_checkpoint *ck);
/* The n bytes of the open file f, closed here, into a new buffer (*buf, free
 * it) with a NUL after them; VFB_ENOMEM or VFB_EINVAL ("PATH: cannot read the
 * checkpoint") otherwise. The checkpoint readers' common part. */
int vfb_checkpoint_read_bytes(FILE *f, const char *path, size_t n, char **buf);
/* VFB_EINVAL: the checkpoint at path holds the scene identity `stored`
 * (stored_n bytes), not `identity`; the message names the first key that
 * differs. Every checkpoint reader's refusal of another scene. */
int vfb_checkpoint_refuse_identity(const char *path, const char *stored, size_t stored_n,
                                   const char *identity);
void vfb_checkpoint_free(vfb_checkpoint *ck);

/* A checkpoint of the scene's run at time t [s] (read from path) can go on
 * only if t is not after run.t_end (a relative 1e-12 allowed): else
 * VFB_EINVAL through vfb_scene_fail on run.t_end, with path and both times. */
int vfb_checkpoint_check_t_end(const vfb_scene *sc, const char *path, double t);

#endif
