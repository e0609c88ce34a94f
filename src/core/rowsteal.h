/**
 * # Row loops that balance themselves: static blocks, stolen at their ends
 *
 * A loop over independent rows (each iteration writes only its own row's
 * values; per-row results reduced afterwards in row order) in a parallel
 * region. Each thread starts on the block of rows that schedule(static)
 * gives it, the even threads from its bottom up, the odd ones from its top
 * down; a thread whose block is done takes rows, one at a time, from the
 * near end of its partner's block (threads 2p and 2p+1 are partners). So
 * the two blocks of a pair grow or shrink at the row where they meet, and
 * each thread's rows stay one contiguous run next to the one a static split
 * gives it (the other loops' data stays in its core's cache). On this
 * shared 2-core machine the two cores do not run at one speed, and the
 * dense rows of a bed cost more than dilute ones: a static split left one
 * thread waiting at the end of each loop (src/tfm2d/README.md, "Rows that
 * balance themselves"). The values are the same on any split, hence on any
 * number of threads.
 *
 * A block's rows left are one 64-bit word (first, end, and the loop's
 * generation, so that a thread can tell this loop's block from the last
 * one's and set it up if its owner has not yet): a row or a chunk is
 * claimed by a compare-and-swap, the even threads taking the first rows of
 * a block, the odd ones the last, so each row is handed out once. The owner
 * claims its own rows in chunks (a quarter of what is left), the thief one
 * row at a time.
 *
 *     #pragma omp parallel if (...)
 *     VFB_STEAL_FOR(W, j, 0, nz) row(j);
 *
 * Every thread of the team runs every such loop on a given vfb_steal, one
 * loop between two barriers of the team. Outside a parallel region (one
 * thread) the loop takes the rows in order and touches nothing shared. A
 * vfb_steal is zeroed and 64-byte aligned (aligned_alloc) before its first
 * use. Rows beyond 16 bits (j1 > 65535) fall back to the static blocks.
 */
#ifndef VFB_CORE_ROWSTEAL_H
#define VFB_CORE_ROWSTEAL_H

#include <omp.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>

#define VFB_STEAL_MAX_THREADS 64

typedef struct {
  _Alignas(64) _Atomic uint64_t range; /* first | end << 16 | generation << 32 */
} vfb_steal_word;

typedef struct {              /* the owner's own (one cache line each) */
  _Alignas(64) uint32_t gen;  /* loops begun */
  int j0, j1, cur, stop, dir; /* this loop's rows; the chunk in hand: cur, cur + dir .. != stop */
  int fixed;                  /* rows beyond 16 bits: the static block alone, no stealing */
} vfb_steal_own;

typedef struct {
  vfb_steal_word word[VFB_STEAL_MAX_THREADS];
  vfb_steal_own own[VFB_STEAL_MAX_THREADS];
} vfb_steal;

static inline uint64_t vfb_steal_pack(int first, int end, uint32_t gen) {
  return (uint64_t)(uint16_t)first | (uint64_t)(uint16_t)end << 16 | (uint64_t)gen << 32;
}

/* schedule(static)'s block of thread v of nt over j0 .. j1-1 */
static inline void vfb_steal_block(int v, int nt, int j0, int j1, int *first, int *end) {
  int n = j1 > j0 ? j1 - j0 : 0, q = n / nt, r = n % nt;
  *first = j0 + v * q + (v < r ? v : r);
  *end = *first + q + (v < r ? 1 : 0);
}

/* Block v as set up for the loop of generation gen (set up here if not yet),
 * then 1/`part` of its rows left (at least one) from its low end (`low`) or
 * its high end: the first claimed row in *a, the count returned (0: none
 * left). */
static inline int vfb_steal_claim(vfb_steal *W, int v, int nt, uint32_t gen, int j0, int j1,
                                  bool low, int part, int *a) {
  _Atomic uint64_t *w = &W->word[v].range;
  uint64_t r = atomic_load_explicit(w, memory_order_relaxed);
  for (;;) {
    int first, end;
    if ((uint32_t)(r >> 32) != gen) { /* the last loop's: set up this one's */
      vfb_steal_block(v, nt, j0, j1, &first, &end);
    } else {
      first = (int)(r & 0xffff), end = (int)((r >> 16) & 0xffff);
    }
    int left = end - first;
    if (left <= 0 && (uint32_t)(r >> 32) == gen) return 0;
    int k = left <= 0 ? 0 : left / part > 1 ? left / part : 1;
    uint64_t next = low ? vfb_steal_pack(first + k, end, gen) : vfb_steal_pack(first, end - k, gen);
    if (atomic_compare_exchange_weak_explicit(w, &r, next, memory_order_relaxed,
                                              memory_order_relaxed)) {
      if (k == 0) return 0;
      *a = low ? first : end - 1;
      return k;
    }
  }
}

/* The calling thread's row after j (of j0 .. j1-1), or -1 when none is left. */
static inline int vfb_steal_next(vfb_steal *W, int j) {
  int nt = omp_get_num_threads();
  if (nt == 1) return j + 1 < W->own[0].j1 ? j + 1 : -1; /* set by vfb_steal_first */
  int t = omp_get_thread_num();
  if (nt > VFB_STEAL_MAX_THREADS) nt = VFB_STEAL_MAX_THREADS;
  if (t >= nt) return -1;
  vfb_steal_own *o = &W->own[t];
  if (o->fixed) return j + 1 < o->stop ? j + 1 : -1;
  if (o->cur != o->stop) { /* the chunk in hand */
    int row = o->cur;
    o->cur += o->dir;
    return row;
  }
  bool even = t % 2 == 0;
  int a = 0;
  int k = vfb_steal_claim(W, t, nt, o->gen, o->j0, o->j1, even, 4, &a);
  if (k == 0) { /* own block done: one row of the partner's, from the end next to ours */
    int partner = t ^ 1;
    if (partner >= nt) return -1;
    k = vfb_steal_claim(W, partner, nt, o->gen, o->j0, o->j1, even, 1 << 16, &a);
    if (k == 0) return -1;
  }
  o->dir = even ? 1 : -1;
  o->cur = a + o->dir;
  o->stop = a + k * o->dir;
  return a;
}

/* The calling thread's first row of j0 .. j1-1 (-1 if none). */
static inline int vfb_steal_first(vfb_steal *W, int j0, int j1) {
  int nt = omp_get_num_threads();
  if (nt == 1) { /* in order; nothing shared but this thread's own */
    W->own[0].j1 = j1;
    return j0 < j1 ? j0 : -1;
  }
  int t = omp_get_thread_num();
  if (t >= VFB_STEAL_MAX_THREADS) return -1;
  vfb_steal_own *o = &W->own[t];
  o->fixed = j1 > 0xffff;
  if (o->fixed) { /* schedule(static)'s block (nt capped as in vfb_steal_next) */
    int first;
    vfb_steal_block(t, nt < VFB_STEAL_MAX_THREADS ? nt : VFB_STEAL_MAX_THREADS, j0, j1, &first,
                    &o->stop);
    return first < o->stop ? first : -1;
  }
  o->gen++;
  o->j0 = j0, o->j1 = j1;
  o->cur = o->stop = 0;
  return vfb_steal_next(W, j0 - 1);
}

/* for (int j = ...): the rows j0 .. j1-1 of the calling thread */
#define VFB_STEAL_FOR(W, j, j0, j1)                                                                \
  for (int(j) = vfb_steal_first((W), (j0), (j1)); (j) >= 0; (j) = vfb_steal_next((W), (j)))

#endif
