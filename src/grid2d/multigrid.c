/**
 * # Geometric multigrid-preconditioned CG (see multigrid.h)
 */
#include "grid2d/multigrid.h"

#include "core/status.h"
#include "core/vectorize.h"

#include <math.h>
#include <omp.h>
#include <sched.h>
#include <stdatomic.h>

/* Threads. vfb_mg_setup and vfb_mg_solve each open one parallel region for
 * the whole of their work (a fork and join per loop would cost more: a cycle
 * has some twenty synchronisation points). Every loop over rows below is an
 * orphaned `omp for` (MG_FOR) without its implied barrier, followed by our
 * own (sync_wait, below) where a later loop needs its results: in the
 * region the team shares it, outside it (or in an inactive, nested region:
 * the predictor's two solves in parallel sections) one thread runs it.
 * Levels of fewer than VFB_MG_PAR_MIN_CELLS cells, and solves of grids that
 * small, run on one thread: there the barriers cost more than the work.
 * Measured on this 2-core machine (with libgomp's barriers), W-cycle
 * CG to 1e-8, min of 5 interleaved runs per iteration: 200 x 160 cells, 2
 * threads 585-603 us with this region (any threshold 1000-8000), 717 us with
 * a fork and join per loop, 876 us on one thread; 50 x 40 cells, 2 threads
 * 59-60 us in parallel, 48-53 us on one thread (hence a threshold above
 * 2000). The levels of 2000 cells in parallel (a threshold of
 * 1000 or 400 within a solve) made the 1 mm gas pressure 4-10 % slower with
 * libgomp's barriers and changed nothing measurable with ours; a later
 * threshold of 1000 within a solve was faster in alternating tries but not
 * over whole 1 mm runs, and was reverted (docs/performance.md).
 * Every sum is taken in the same order on any number of threads. */
#define VFB_MG_PAR_MIN_CELLS 3000
#define MG_FOR               _Pragma("omp for schedule(static) nowait")

/* The team's barrier. libgomp's costs 1.6-1.8 us on this machine (measured
 * 2026-12-15, 2 threads, 200,000 barriers; 0.35 us once on another
 * host), this spinning one 0.27-0.32 us; a multigrid-CG iteration on the 1
 * mm grid has some 40. A W-cycle CG solve of 200 x 160 cells to 1e-6 (7
 * iterations, 2 threads, best of 200): 3,050-3,270 us with libgomp's
 * barriers, 1,940-2,270 us with this one. A generation counter: the last
 * thread to arrive resets the count and releases the others
 * (release/acquire: what each thread wrote before the barrier is seen by all
 * after it). After SYNC_SPINS polls a waiting thread yields its core (more
 * threads than cores). */
typedef struct {
  atomic_uint arrived;
  char pad0[60];
  atomic_uint generation;
  char pad1[60];
} mg_sync;
#define SYNC_SPINS 20000u

static inline void cpu_relax(void) {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

static void sync_wait(mg_sync *s) {
  unsigned nt = (unsigned)omp_get_num_threads();
  if (nt == 1) return;
  unsigned gen = atomic_load_explicit(&s->generation, memory_order_acquire);
  if (atomic_fetch_add_explicit(&s->arrived, 1u, memory_order_acq_rel) + 1u == nt) {
    atomic_store_explicit(&s->arrived, 0u, memory_order_relaxed);
    atomic_store_explicit(&s->generation, gen + 1u, memory_order_release);
    return;
  }
  for (unsigned spins = 0; atomic_load_explicit(&s->generation, memory_order_acquire) == gen;
       spins++) {
    if (spins < SYNC_SPINS)
      cpu_relax();
    else
      sched_yield();
  }
}
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

/* The preconditioner's precision. The CG (its vectors, A p, the dot
 * products, the finest operator) is in double; the multigrid cycle that
 * preconditions it (the smoother, the transfers, the levels' coefficients
 * and vectors) in mg_real, float by default: half the bytes and twice the
 * vector lanes (a red-black Gauss-Seidel pair on 200 x 160 cells, split
 * layout, AVX-512: 0.43 ns per cell in float, 0.81 in double). The
 * preconditioner need only be a fixed symmetric approximation of A^-1:
 * rounding it to float changes the iterates, not what they converge to
 * (the solves keep their tolerances; tests/test_multigrid.c solves to
 * 1e-10). The coarsest level is factored and solved in double. */
typedef float mg_real;

#define MG_T   double
#define MG_SUF d
#include "grid2d/multigrid_apply.h"
#define MG_T   mg_real
#define MG_SUF r
#include "grid2d/multigrid_apply.h"

/* The layout of a level's vectors. In the natural layout cell (i, j) is at
 * j nx + i. A level with an even nx of at least 4 cells (not the coarsest)
 * is split by the parity of i: row j holds its even cells first (i = 2k at
 * j nx + k), then its odd ones (i = 2k + 1 at j nx + nh + k, nh = nx / 2).
 * One colour of a row is then one half, read and written with unit stride
 * (the Gauss-Seidel sweeps vectorize: 1.5 -> 1.0 ns per cell here in
 * double), and its neighbours in x are the other half at k - 1 + h and
 * k + h (h the parity of its cells). The conductances and the diagonal are
 * kept twice: natural and in double (the caller's, and those coarsen()
 * makes) for the aggregation and the coarsest factor, in the level's layout
 * and in mg_real (wtx, wtz, wdiag) for the cycle. The CG works on the
 * finest level's natural arrays in double; its residual enters the cycle,
 * and the cycle's answer leaves it, in the passes that write them
 * (level_row_from, level_row_to). */
typedef struct {
  int nx, nz, n;
  int rx, rz;                 /* coarsening factors (1 or 2) from this level to the next */
  bool split;                 /* parity-split layout (above) */
  int nh;                     /* nx / 2 where split */
  double *tx, *tz, *diag;     /* natural layout, double */
  mg_real *wtx, *wtz, *wdiag; /* the level's layout, mg_real */
  mg_real *nat;               /* split levels: a natural-layout scratch of n values */
  mg_real *inv_dsum;  /* 1 / (diag + all conductances), the GS denominator (0 where that is 0) */
  mg_real *x, *b, *r; /* work vectors of this level */
  mg_real *w, *e;     /* W-cycle: second residual and correction (coarse levels) */
  mg_real *zero_row;  /* nx zeros: the value beyond a Dirichlet boundary */
  mg_op_r op;         /* wtx, wtz, wdiag as an operator */
  mg_sync *sync;      /* the solver's team barrier (shared by the levels) */
} mg_level;

#define MG_MAX_LEVELS     16
#define MG_COARSEST_CELLS 64
#define MG_SWEEPS         2 /* smoothing sweeps (red+black) before and after the coarse correction */

struct vfb_mg {
  int nlev;
  int gamma;   /* cycles per coarse level: 1 V, 2 W (vfb_mg_set_cycle) */
  int w_depth; /* a W-cycle visits twice only coarse levels 1 .. w_depth (0: all) */
  mg_level lev[MG_MAX_LEVELS];
  double *chol; /* coarsest: lower band, n x (bw+1), row p holds L(p, p-bw .. p) */
  int bw;
  double *coarse_b, *coarse_x;       /* the coarsest solve's vectors in double */
  double *zero_d;                    /* nx zeros */
  mg_op_d op0;                       /* the finest operator, natural and double (the caller's) */
  double *rowsum;                    /* per-row partial sums (deterministic dot products) */
  double *rowsum2;                   /* the second and third buffers: the dot products fused into */
  double *rowsum3;                   /* the loops of cg (which buffer takes which: cg) */
  double *cg_r, *cg_z, *cg_p, *cg_q; /* natural layout */
  mg_sync sync;
};

/* w and e only on the coarse levels (the W-cycle's second visit); the
 * split layout where `split` (then nx is even). */
static int level_alloc(mg_level *L, int nx, int nz, bool coarse, bool split) {
  L->nx = nx;
  L->nz = nz;
  L->n = nx * nz;
  L->split = split;
  L->nh = split ? nx / 2 : 0;
  size_t n = (size_t)L->n, nf = (size_t)nx * (size_t)(nz + 1), sr = sizeof(mg_real);
  L->tx = calloc(n, sizeof(double));
  L->tz = calloc(nf, sizeof(double));
  L->diag = calloc(n, sizeof(double));
  L->wtx = calloc(n, sr);
  L->wtz = calloc(nf, sr);
  L->wdiag = calloc(n, sr);
  L->nat = split ? calloc(n, sr) : NULL;
  L->inv_dsum = calloc(n, sr);
  L->x = calloc(n, sr);
  L->b = calloc(n, sr);
  L->r = calloc(n, sr);
  L->w = coarse ? calloc(n, sr) : NULL;
  L->e = coarse ? calloc(n, sr) : NULL;
  L->zero_row = calloc((size_t)nx, sr);
  L->op = (mg_op_r){nx, nz, L->nh, split, L->wtx, L->wtz, L->wdiag, L->zero_row};
  return (L->tx && L->tz && L->diag && L->wtx && L->wtz && L->wdiag && (!split || L->nat) &&
          L->inv_dsum && L->x && L->b && L->r && L->zero_row && (!coarse || (L->w && L->e)))
             ? 0
             : -1;
}

static void level_free(mg_level *L) {
  free(L->tx);
  free(L->tz);
  free(L->diag);
  free(L->wtx);
  free(L->wtz);
  free(L->wdiag);
  free(L->nat);
  free(L->inv_dsum);
  free(L->x);
  free(L->b);
  free(L->r);
  free(L->w);
  free(L->e);
  free(L->zero_row);
}

/* The aggregation factor of a dimension of n cells: 2 while n is even (and
 * at least 4), else 3 or 5 where they divide it (so that 200 x 160 and
 * 50 x 40 grids do not stop at an odd 25 x 5 level with a banded Cholesky of
 * bandwidth 25: measured 7 % of a 4 mm run), else 1. */
static int coarsening_factor(int n) {
  if (n % 2 == 0 && n >= 4) return 2;
  if (n % 3 == 0 && n >= 6) return 3;
  if (n % 5 == 0 && n >= 10) return 5;
  return 1;
}

/* The level sizes, finest first, and which are split (every level but the
 * coarsest with an even nx of at least 4). */
static int plan_levels(int nx, int nz, int dims[MG_MAX_LEVELS][4]) {
  int cx = nx, cz = nz, nlev = 0;
  for (;;) {
    dims[nlev][0] = cx;
    dims[nlev][1] = cz;
    dims[nlev][2] = dims[nlev][3] = 1;
    nlev++;
    /* halve each even dimension (semi-coarsening when the other is odd) */
    int rx = coarsening_factor(cx), rz = coarsening_factor(cz);
    if (nlev == MG_MAX_LEVELS || (rx == 1 && rz == 1) || cx * cz <= MG_COARSEST_CELLS) break;
    dims[nlev - 1][2] = rx;
    dims[nlev - 1][3] = rz;
    cx /= rx;
    cz /= rz;
  }
  return nlev;
}

vfb_mg *vfb_mg_create(int nx, int nz) {
  if (nx < 1 || nz < 1) return NULL;
  vfb_mg *mg = calloc(1, sizeof *mg);
  if (!mg) return NULL;
  int dims[MG_MAX_LEVELS][4];
  int nlev = plan_levels(nx, nz, dims);
  mg->gamma = 1;
  atomic_init(&mg->sync.arrived, 0u);
  atomic_init(&mg->sync.generation, 0u);
  for (int l = 0; l < nlev; l++) {
    bool split = l + 1 < nlev && dims[l][0] % 2 == 0 && dims[l][0] >= 4;
    mg_level *L = &mg->lev[l];
    mg->nlev = l + 1;
    if (level_alloc(L, dims[l][0], dims[l][1], l > 0, split)) {
      vfb_mg_free(mg);
      return NULL;
    }
    L->rx = dims[l][2];
    L->rz = dims[l][3];
    L->sync = &mg->sync;
  }
  mg_level *C = &mg->lev[mg->nlev - 1], *L0 = &mg->lev[0];
  mg->bw = C->nx;
  mg->chol = calloc((size_t)C->n * (size_t)(mg->bw + 1), sizeof(double));
  mg->coarse_b = calloc((size_t)C->n, sizeof(double));
  mg->coarse_x = calloc((size_t)C->n, sizeof(double));
  mg->rowsum = calloc((size_t)nz + 1, sizeof(double));
  mg->rowsum2 = calloc((size_t)nz + 1, sizeof(double));
  mg->rowsum3 = calloc((size_t)nz + 1, sizeof(double));
  mg->zero_d = calloc((size_t)nx, sizeof(double));
  size_t n = (size_t)nx * (size_t)nz;
  mg->cg_r = calloc(n, sizeof(double));
  mg->cg_z = calloc(n, sizeof(double));
  mg->cg_p = calloc(n, sizeof(double));
  mg->cg_q = calloc(n, sizeof(double));
  mg->op0 = (mg_op_d){nx, nz, 0, false, L0->tx, L0->tz, L0->diag, mg->zero_d};
  if (!mg->chol || !mg->coarse_b || !mg->coarse_x || !mg->rowsum || !mg->rowsum2 || !mg->rowsum3 ||
      !mg->zero_d || !mg->cg_r || !mg->cg_z || !mg->cg_p || !mg->cg_q) {
    vfb_mg_free(mg);
    return NULL;
  }
  return mg;
}

void vfb_mg_free(vfb_mg *mg) {
  if (!mg) return;
  for (int l = 0; l < mg->nlev; l++) level_free(&mg->lev[l]);
  free(mg->chol);
  free(mg->coarse_b);
  free(mg->coarse_x);
  free(mg->rowsum);
  free(mg->rowsum2);
  free(mg->rowsum3);
  free(mg->zero_d);
  free(mg->cg_r);
  free(mg->cg_z);
  free(mg->cg_p);
  free(mg->cg_q);
  free(mg);
}

double *vfb_mg_tx(vfb_mg *mg) { return mg->lev[0].tx; }
double *vfb_mg_tz(vfb_mg *mg) { return mg->lev[0].tz; }
double *vfb_mg_diag(vfb_mg *mg) { return mg->lev[0].diag; }
int vfb_mg_levels(const vfb_mg *mg) { return mg->nlev; }
void vfb_mg_set_cycle(vfb_mg *mg, int gamma) { mg->gamma = gamma < 1 ? 1 : gamma > 2 ? 2 : gamma; }
void vfb_mg_set_w_depth(vfb_mg *mg, int depth) { mg->w_depth = depth < 0 ? 0 : depth; }

static inline int wrap_w(int i, int nx) { return i == 0 ? nx - 1 : i - 1; }

/* Rows between layouts: a natural double row into a level's layout in
 * mg_real (level_row_from), and back (level_row_to). */
static inline void level_row_to(const mg_level *L, const mg_real *restrict in,
                                double *restrict nat) {
  int nx = L->nx;
  if (L->split) {
    int nh = L->nh;
    for (int k = 0; k < nh; k++) {
      nat[2 * k] = (double)in[k];
      nat[2 * k + 1] = (double)in[nh + k];
    }
  } else {
    for (int i = 0; i < nx; i++) nat[i] = (double)in[i];
  }
}
static inline void level_row_from(const mg_level *L, const double *restrict nat,
                                  mg_real *restrict out) {
  int nx = L->nx;
  if (L->split) {
    int nh = L->nh;
    for (int k = 0; k < nh; k++) {
      out[k] = (mg_real)nat[2 * k];
      out[nh + k] = (mg_real)nat[2 * k + 1];
    }
  } else {
    for (int i = 0; i < nx; i++) out[i] = (mg_real)nat[i];
  }
}
/* A natural mg_real row into a split one. */
static inline void split_row_r(const mg_real *restrict nat, mg_real *restrict spl, int nx) {
  int nh = nx / 2;
  for (int k = 0; k < nh; k++) {
    spl[k] = nat[2 * k];
    spl[nh + k] = nat[2 * k + 1];
  }
}
/* The position of cell (i, j) in a level's layout. */
static inline size_t level_at(const mg_level *L, int i, int j) {
  size_t r0 = (size_t)j * (size_t)L->nx;
  return L->split ? r0 + (size_t)((i & 1) * L->nh + (i >> 1)) : r0 + (size_t)i;
}

/* 1 / s, or 0 where s <= 0 (s finite), as mg_real: the division taken
 * unconditionally, of 1 where s <= 0, and masked by products. A select
 * (s > 0 ? s : 1) next to the conversion to float is control flow to gcc
 * (trapping math), which left the loops below scalar. The same values. */
static inline mg_real inv_or_zero(double s) {
  double m = (double)(s > 0);
  return (mg_real)(m / (s * m + (1.0 - m)));
}

/* The smoother's 1 / (diag + all conductances) on row j (0 where that sum
 * is 0: a cell without coupling), summed in double from the level's
 * mg_real coefficients; the east face of the last cell is face 0
 * (periodic). */
static inline void level_dsum_row(mg_level *L, int j) {
  int nx = L->nx;
  size_t r0 = (size_t)j * (size_t)nx;
  const mg_real *dg = L->wdiag + r0, *ts = L->wtz + r0, *tn = ts + nx, *tx = L->wtx + r0;
  mg_real *inv = L->inv_dsum + r0;
  if (L->split) { /* cell k of half h: its east face is txo[k] (h = 0) or txo[k + 1] (h = 1) */
    int nh = L->nh;
    for (int h = 0; h < 2; h++) {
      size_t oh = (size_t)h * (size_t)nh, oo = (size_t)(1 - h) * (size_t)nh;
      const mg_real *restrict dgh = dg + oh, *restrict tsh = ts + oh, *restrict tnh = tn + oh,
                              *restrict txh = tx + oh, *restrict txe = tx + oo + h;
      mg_real *restrict invh = inv + oh;
      int kn = h == 0 ? nh : nh - 1; /* h = 1: the last cell's east face is face 0 */
      VFB_SIMD
      for (int k = 0; k < kn; k++) {
        double s = (double)dgh[k] + tsh[k] + tnh[k];
        s += (double)txh[k] + txe[k];
        invh[k] = inv_or_zero(s);
      }
      if (h == 1) {
        int k = nh - 1;
        double s = (double)dgh[k] + tsh[k] + tnh[k];
        s += (double)txh[k] + tx[0];
        invh[k] = inv_or_zero(s);
      }
    }
    return;
  }
  VFB_SIMD
  for (int i = 0; i < nx; i++) {
    double s = (double)dg[i] + ts[i] + tn[i];
    if (nx > 1) s += (double)tx[i] + tx[i + 1 < nx ? i + 1 : 0];
    inv[i] = inv_or_zero(s);
  }
}

/* The same for every row (the coarsest level; the others get theirs in the
 * pass that coarsens them). */
static void level_dsum(mg_level *L) {
  MG_FOR
  for (int j = 0; j < L->nz; j++) level_dsum_row(L, j);
}

/* The dot product of one row, and the sum of the row sums in row order:
 * every dot product is taken this way, so the result is the same on any
 * number of threads. A row's sum has eight partial sums (the cells i mod
 * 8), combined as a tree: one chain of dependent additions costs 4 cycles a
 * cell, as much as a Gauss-Seidel pair (a 200 x 160 W-cycle CG solve, both
 * threads: 0.70-0.74 of the earlier code's time with them, 0.79-0.81 without,
 * docs/performance.md). The CG's dot products are all taken on natural
 * rows. */
static inline double row_dot(const double *restrict a, const double *restrict b, int nx) {
  double s[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int i = 0;
  for (; i + 8 <= nx; i += 8)
    for (int k = 0; k < 8; k++) s[k] += a[i + k] * b[i + k];
  for (int k = 0; i < nx; i++, k++) s[k] += a[i] * b[i];
  return ((s[0] + s[4]) + (s[2] + s[6])) + ((s[1] + s[5]) + (s[3] + s[7]));
}
static double sum_rows(const double *rowsum, int nz) {
  double s = 0;
  for (int j = 0; j < nz; j++) s += rowsum[j];
  return s;
}

/* r = b - A x on a level (its mg_real operator). */
static void level_residual(const mg_level *L, const mg_real *x, const mg_real *b, mg_real *r) {
  MG_FOR
  for (int j = 0; j < L->nz; j++) apply_row_r(&L->op, x, j, b + j * L->nx, r + j * L->nx);
  sync_wait(L->sync);
}

/* Gauss-Seidel update of cell i of a natural row (row pointers as in
 * gs_row). A cell without coupling (inv_dsum = 0) keeps its value. */
static inline void gs_cell(mg_real *restrict xr, const mg_real *restrict xs,
                           const mg_real *restrict xn, const mg_real *restrict br,
                           const mg_real *restrict tx, const mg_real *restrict ts,
                           const mg_real *restrict tn, const mg_real *restrict inv, int i, int w,
                           int e) {
  /* summed as a tree: a shorter chain of dependent additions */
  mg_real s = (br[i] + tx[i] * xr[w]) + (tx[e] * xr[e] + (ts[i] * xs[i] + tn[i] * xn[i]));
  xr[i] = inv[i] > 0 ? s * inv[i] : xr[i];
}

/* One colour of Gauss-Seidel on natural row j: cells with (i + j) % 2 ==
 * colour. Beyond the bottom and top rows the zero row (Dirichlet 0, or a
 * zero conductance); the periodic ends of a row are done apart from its
 * interior. On a row of odd length the wrap joins cells 0 and nx-1, both of
 * the colour with i0 = 0, so their order matters: 0 first in the sweeps
 * before the coarse correction, nx-1 first (`reverse`) in those after it,
 * the adjoint order, without which the cycle is not symmetric and the CG it
 * preconditions stalls (tests/test_multigrid.c). */
static inline void gs_row(const mg_level *L, mg_real *x, const mg_real *b, int j, int colour,
                          bool reverse) {
  int nx = L->nx, nz = L->nz;
  int r0 = j * nx, i0 = (j + colour) % 2;
  const mg_real *tx = L->wtx + r0, *ts = L->wtz + r0, *tn = L->wtz + r0 + nx;
  const mg_real *inv = L->inv_dsum + r0, *br = b + r0;
  mg_real *xr = x + r0;
  const mg_real *xs = j > 0 ? x + r0 - nx : L->zero_row,
                *xn = j < nz - 1 ? x + r0 + nx : L->zero_row;
  if (nx < 3) { /* one or two cells: the generic neighbours (one cell: no x coupling) */
    for (int i = i0; i < nx; i += 2) {
      mg_real s = br[i] + ts[i] * xs[i] + tn[i] * xn[i];
      if (nx == 2) s += tx[i] * xr[1 - i] + tx[1 - i] * xr[1 - i];
      xr[i] = inv[i] > 0 ? s * inv[i] : xr[i];
    }
    return;
  }
  int i = i0;
  if (reverse && i == 0 && (nx & 1)) { /* the interior, then nx-1, then 0 */
    VFB_SIMD
    for (int c = 2; c < nx - 1; c += 2) gs_cell(xr, xs, xn, br, tx, ts, tn, inv, c, c - 1, c + 1);
    gs_cell(xr, xs, xn, br, tx, ts, tn, inv, nx - 1, nx - 2, 0);
    gs_cell(xr, xs, xn, br, tx, ts, tn, inv, 0, nx - 1, 1);
    return;
  }
  if (i == 0) {
    gs_cell(xr, xs, xn, br, tx, ts, tn, inv, 0, nx - 1, 1);
    i = 2;
  }
  /* the cells of one colour, whose neighbours are all of the other: independent */
  VFB_SIMD
  for (int c = i; c < nx - 1; c += 2) gs_cell(xr, xs, xn, br, tx, ts, tn, inv, c, c - 1, c + 1);
  i += (nx - 1 - i + 1) / 2 * 2;
  if (i == nx - 1) gs_cell(xr, xs, xn, br, tx, ts, tn, inv, nx - 1, nx - 2, 0);
}

/* The first colour of natural row j from x = 0 (the first sweep of a
 * cycle): that colour's cells b / dsum (a cell without coupling 0), the
 * other colour's 0. The values gs_row gives on a zero row, where its sum is
 * b + 0 (only a zero b may differ, in the sign of the zero), without the
 * pass that zeroes x first. On a row of odd length the periodic wrap joins
 * cells 0 and nx-1, both even: gs_row updates nx-1 from the new value at 0
 * (its neighbours in the rows above and below are of the other colour,
 * still 0: the zero row). */
static inline void gs_row_from_zero(const mg_level *L, mg_real *x, const mg_real *b, int j,
                                    int colour) {
  int nx = L->nx, r0 = j * nx, i0 = (j + colour) % 2;
  const mg_real *restrict inv = L->inv_dsum + r0, *restrict br = b + r0;
  mg_real *restrict xr = x + r0;
  VFB_SIMD
  for (int i = 0; i < nx; i++) xr[i] = ((i & 1) == i0 && inv[i] > 0) ? br[i] * inv[i] : 0;
  if (nx >= 3 && (nx & 1) && i0 == 0)
    gs_cell(xr, L->zero_row, L->zero_row, br, L->wtx + r0, L->wtz + r0, L->wtz + r0 + nx, inv,
            nx - 1, nx - 2, 0);
}

/* Gauss-Seidel at the cells of half h of row j of a split level: the cells
 * of one colour, whose neighbours are all of the other (read only). The
 * arithmetic of gs_cell. */
static inline void split_gs_cell(mg_real *restrict xh, const mg_real *restrict xo,
                                 const mg_real *restrict xs, const mg_real *restrict xn,
                                 const mg_real *restrict br, const mg_real *restrict txh,
                                 const mg_real *restrict txo, const mg_real *restrict ts,
                                 const mg_real *restrict tn, const mg_real *restrict inv, int k,
                                 int wi, int ei) {
  mg_real s = (br[k] + txh[k] * xo[wi]) + (txo[ei] * xo[ei] + (ts[k] * xs[k] + tn[k] * xn[k]));
  xh[k] = inv[k] > 0 ? s * inv[k] : xh[k];
}
static inline void split_gs_half(const mg_level *L, mg_real *x, const mg_real *b, int j, int h) {
  half_rows_r R = half_rows_at_r(&L->op, x, j, h);
  int nh = L->nh;
  mg_real *restrict xh = R.xh;
  const mg_real *restrict br = b + R.off, *restrict inv = L->inv_dsum + R.off;
#define SPLIT_GS(k, wi, ei)                                                                        \
  split_gs_cell(xh, R.xo, R.xs, R.xn, br, R.txh, R.txo, R.ts, R.tn, inv, k, wi, ei)
  if (h == 0) {
    SPLIT_GS(0, nh - 1, 0);
    VFB_SIMD
    for (int k = 1; k < nh; k++) SPLIT_GS(k, k - 1, k);
  } else {
    VFB_SIMD
    for (int k = 0; k < nh - 1; k++) SPLIT_GS(k, k, k + 1);
    SPLIT_GS(nh - 1, nh - 1, 0);
  }
#undef SPLIT_GS
}

/* A pass over the rows in two stages, the second one row behind the first:
 * a row's second stage may need the first stage of the rows j-1, j, j+1
 * only. In a team each thread takes a block of rows and makes that pass
 * over it, leaving the second stage of its first and last rows (whose
 * neighbours in the next blocks are another thread's) until the team has
 * done its first stages (a barrier); a barrier at the end. Inlined into
 * each caller, so that the stages are direct calls. */
typedef void (*row_stage)(void *ctx, int j);
static inline VFB_ALWAYS_INLINE void row_pipeline(int nz, mg_sync *sync, row_stage first,
                                                  row_stage second, void *ctx) {
  int nt = omp_get_num_threads();
  if (nt == 1) {
    for (int j = 0; j <= nz; j++) {
      if (j < nz) first(ctx, j);
      if (j > 0) second(ctx, j - 1);
    }
    return;
  }
  int t = omp_get_thread_num(), per = (nz + nt - 1) / nt;
  int j0 = t * per < nz ? t * per : nz, j1 = j0 + per < nz ? j0 + per : nz;
  for (int j = j0; j < j1; j++) {
    first(ctx, j);
    if (j - 1 > j0) second(ctx, j - 1); /* rows j0+1 .. j1-2 */
  }
  sync_wait(sync);
  if (j1 > j0) second(ctx, j0);
  if (j1 - 1 > j0) second(ctx, j1 - 1);
  sync_wait(sync);
}

/* A colour `first` sweep followed by a sweep of the other colour, as one
 * pass over the rows (row_pipeline): that gives exactly the values of two
 * separate sweeps, since a row's second-colour cells need the first colour
 * of the rows j-1, j, j+1 only; it halves the memory traffic.
 * `from_zero`: x is taken as 0 on entry (not read; the first colour is
 * b / dsum). `z`, where not NULL (the finest level's last sweep of a
 * preconditioning): each finished row of x also into z in double, and its
 * dot product with that of `r` into `rowsum` (the CG's z and r . z without
 * a pass of their own). */
typedef struct {
  const mg_level *L;
  mg_real *x;
  const mg_real *b;
  double *z, *rowsum;
  const double *r;
  int first;
  bool from_zero;
} gs_pass;
static void gs_first_stage(void *ctx, int j) {
  const gs_pass *g = ctx;
  if (!g->L->split) {
    if (g->from_zero)
      gs_row_from_zero(g->L, g->x, g->b, j, g->first);
    else
      gs_row(g->L, g->x, g->b, j, g->first, g->first == 1);
    return;
  }
  int h = (j + g->first) % 2, nh = g->L->nh;
  size_t r0 = (size_t)j * (size_t)g->L->nx;
  if (g->from_zero) { /* gs_row_from_zero's values */
    mg_real *restrict xh = g->x + r0 + h * nh;
    const mg_real *restrict bh = g->b + r0 + h * nh, *restrict inv = g->L->inv_dsum + r0 + h * nh;
    VFB_SIMD
    for (int k = 0; k < nh; k++) xh[k] = inv[k] > 0 ? bh[k] * inv[k] : 0;
    memset(g->x + r0 + (1 - h) * nh, 0, sizeof(mg_real) * (size_t)nh);
  } else {
    split_gs_half(g->L, g->x, g->b, j, h);
  }
}
static void gs_second_stage(void *ctx, int j) {
  const gs_pass *g = ctx;
  int nx = g->L->nx;
  size_t r0 = (size_t)j * (size_t)nx;
  if (g->L->split)
    split_gs_half(g->L, g->x, g->b, j, (j + 1 - g->first) % 2);
  else
    gs_row(g->L, g->x, g->b, j, 1 - g->first, g->first == 1);
  if (g->z) {
    level_row_to(g->L, g->x + r0, g->z + r0);
    g->rowsum[j] = row_dot(g->z + r0, g->r + r0, nx);
  }
}
static void gs_pair(const mg_level *L, mg_real *x, const mg_real *b, int first, bool from_zero,
                    const double *r, double *z, double *rowsum) {
  gs_pass g = {L, x, b, z, rowsum, r, first, from_zero};
  row_pipeline(L->nz, L->sync, gs_first_stage, gs_second_stage, &g);
}

/* Coarse operator by aggregation of rx x rz fine cells: diag summed; a
 * coarse face conductance is the mean of the fine faces on it, times the
 * ratio of the coarse face length to the coarse distance (rx, rz = 1 or 2);
 * in double, on the natural arrays, each coarse row then copied into the
 * coarse level's own (mg_real, its layout). The fine level's smoother
 * denominators in the same pass. */
static void coarsen(mg_level *F, mg_level *C) {
  int nx = C->nx, nz = C->nz, fx = F->nx, rx = F->rx, rz = F->rz;
  double sx = (double)rz / rx, sz = (double)rx / rz; /* face length / distance */
  if (rx == 2 && rz == 2) { /* the common case, as the loops below, unrolled: it vectorizes */
    MG_FOR
    for (int J = 0; J < nz; J++) {
      const double *d0 = F->diag + 2 * J * fx, *d1 = d0 + fx, *t0 = F->tx + 2 * J * fx,
                   *t1 = t0 + fx;
      double *cd = C->diag + J * nx, *ct = C->tx + J * nx;
      VFB_SIMD
      for (int I = 0; I < nx; I++) {
        double d = 0, t = 0;
        d += d0[2 * I];
        d += d0[2 * I + 1];
        t += t0[2 * I];
        d += d1[2 * I];
        d += d1[2 * I + 1];
        t += t1[2 * I];
        cd[I] = d;
        ct[I] = sx * t / 2;
      }
      level_row_from(C, cd, C->wdiag + J * nx);
      level_row_from(C, ct, C->wtx + J * nx);
      level_dsum_row(F, 2 * J);
      level_dsum_row(F, 2 * J + 1);
    }
  } else {
    MG_FOR
    for (int J = 0; J < nz; J++) {
      for (int I = 0; I < nx; I++) {
        int p = J * nx + I;
        double d = 0, t = 0;
        for (int b = 0; b < rz; b++) {
          for (int a = 0; a < rx; a++) d += F->diag[(rz * J + b) * fx + rx * I + a];
          t += F->tx[(rz * J + b) * fx + rx * I];
        }
        C->diag[p] = d;
        C->tx[p] = sx * t / rz;
      }
      level_row_from(C, C->diag + J * nx, C->wdiag + J * nx);
      level_row_from(C, C->tx + J * nx, C->wtx + J * nx);
      for (int b = 0; b < rz; b++) level_dsum_row(F, rz * J + b);
    }
  }
  MG_FOR
  for (int J = 0; J <= nz; J++) {
    const double *tf = F->tz + rz * J * fx;
    double *tc = C->tz + J * nx;
    if (rx == 2) {
      VFB_SIMD
      for (int I = 0; I < nx; I++) {
        double t = 0;
        t += tf[2 * I];
        t += tf[2 * I + 1];
        tc[I] = sz * t / 2;
      }
    } else {
      for (int I = 0; I < nx; I++) {
        double t = 0;
        for (int a = 0; a < rx; a++) t += tf[rx * I + a];
        tc[I] = sz * t / rx;
      }
    }
    level_row_from(C, tc, C->wtz + J * nx);
  }
  sync_wait(F->sync); /* the two loops above are independent: one barrier */
}

/* The finest level's own coefficients (mg_real, its layout) from the
 * caller's natural arrays; `diag_only` after a change of the diagonal
 * alone. */
static void level0_coefficients(vfb_mg *mg, bool diag_only) {
  mg_level *L = &mg->lev[0];
  int nx = L->nx;
  MG_FOR
  for (int j = 0; j <= L->nz; j++) {
    size_t r0 = (size_t)j * (size_t)nx;
    if (!diag_only) level_row_from(L, L->tz + r0, L->wtz + r0);
    if (j == L->nz) continue;
    level_row_from(L, L->diag + r0, L->wdiag + r0);
    if (!diag_only) level_row_from(L, L->tx + r0, L->wtx + r0);
  }
  sync_wait(L->sync);
}

static int factor_coarsest(vfb_mg *mg) {
  mg_level *C = &mg->lev[mg->nlev - 1];
  int n = C->n, nx = C->nx, bw = mg->bw, w1 = bw + 1;
  double *A = mg->chol;
  memset(A, 0, sizeof(double) * (size_t)n * (size_t)w1);
#define BAND(p, q) A[(size_t)(p)*w1 + (size_t)((q) - (p) + bw)]
  for (int j = 0; j < C->nz; j++)
    for (int i = 0; i < nx; i++) {
      int p = j * nx + i;
      BAND(p, p) += C->diag[p];
      if (j == 0) BAND(p, p) += C->tz[p];              /* bottom boundary */
      if (j == C->nz - 1) BAND(p, p) += C->tz[p + nx]; /* top boundary */
      if (j > 0) {                                     /* face (j-1, j) */
        double t = C->tz[p];
        BAND(p, p) += t;
        BAND(p - nx, p - nx) += t;
        BAND(p, p - nx) -= t;
      }
      if (nx > 1) { /* face (i-1, i), periodic */
        int w = j * nx + wrap_w(i, nx);
        double t = C->tx[p];
        BAND(p, p) += t;
        BAND(w, w) += t;
        int hi = p > w ? p : w, lo = p > w ? w : p;
        BAND(hi, lo) -= t;
      }
    }
  for (int p = 0; p < n; p++) {
    int q0 = p - bw < 0 ? 0 : p - bw;
    for (int q = q0; q <= p; q++) {
      double s = BAND(p, q);
      int r0 = (q - bw > q0) ? q - bw : q0;
      for (int r = r0; r < q; r++) s -= BAND(p, r) * BAND(q, r);
      if (q == p) {
        if (!(s > 0))
          VFB_ERROR(VFB_ESOLVER, "multigrid: the coarsest operator is not positive "
                                 "definite (a singular problem: pure Neumann and no diag?)");
        BAND(p, p) = sqrt(s);
      } else {
        BAND(p, q) = s / BAND(q, q);
      }
    }
  }
#undef BAND
  return VFB_SUCCESS;
}

/* x = the coarsest level's exact solution for b (mg_real), in double. */
static void solve_coarsest(vfb_mg *mg, mg_real *xr, const mg_real *br) {
  mg_level *C = &mg->lev[mg->nlev - 1];
  int n = C->n, bw = mg->bw, w1 = bw + 1;
  const double *A = mg->chol;
  double *x = mg->coarse_x;
  for (int p = 0; p < n; p++) mg->coarse_b[p] = (double)br[p];
  const double *b = mg->coarse_b;
#define BAND(p, q) A[(size_t)(p)*w1 + (size_t)((q) - (p) + bw)]
  for (int p = 0; p < n; p++) {
    double s = b[p];
    int q0 = p - bw < 0 ? 0 : p - bw;
    for (int q = q0; q < p; q++) s -= BAND(p, q) * x[q];
    x[p] = s / BAND(p, p);
  }
  for (int p = n - 1; p >= 0; p--) {
    double s = x[p];
    int q1 = p + bw > n - 1 ? n - 1 : p + bw;
    for (int q = p + 1; q <= q1; q++) s -= BAND(q, p) * x[q];
    x[p] = s / BAND(p, p);
  }
#undef BAND
  for (int p = 0; p < n; p++) xr[p] = (mg_real)x[p];
}

/* Row J of a coarse level's sums of rx x rz fine values (the fine array f,
 * natural, of row length fx; the coarse row has nx values): the coarse
 * diagonal. The 2 x 2 case unrolled: it vectorizes; the same sums in the
 * same order as the general loop. */
static inline void aggregate_row(const double *f, int fx, int rx, int rz, int J, int nx,
                                 double *restrict out) {
  if (rx == 2 && rz == 2) {
    const double *r0 = f + 2 * J * fx, *r1 = r0 + fx;
    VFB_SIMD
    for (int I = 0; I < nx; I++) {
      double s = 0;
      s += r0[2 * I];
      s += r0[2 * I + 1];
      s += r1[2 * I];
      s += r1[2 * I + 1];
      out[I] = s;
    }
  } else {
    for (int I = 0; I < nx; I++) {
      double s = 0;
      for (int b = 0; b < rz; b++)
        for (int a = 0; a < rx; a++) s += f[(rz * J + b) * fx + rx * I + a];
      out[I] = s;
    }
  }
}

/* The same for an mg_real vector of a level of either layout (the coarse
 * row natural): the restriction of a whole residual, which only levels
 * aggregated other than 2 x 2 take; the sums in
 * aggregate_row's order. */
static inline void aggregate_level_row(const mg_level *L, const mg_real *f, int J, int nc,
                                       mg_real *restrict out) {
  int rx = L->rx, rz = L->rz;
  for (int I = 0; I < nc; I++) {
    mg_real s = 0;
    for (int b = 0; b < rz; b++)
      for (int a = 0; a < rx; a++) s += f[level_at(L, rx * I + a, rz * J + b)];
    out[I] = s;
  }
}

/* The 2 x 2 restriction of the residual of `colour` onto coarse row J (a
 * natural fine level): row ja = 2J (even) has the cells of `colour` at
 * i = 2I + colour, row jb = 2J + 1 at i = 2I + 1 - colour. */
static inline void restrict_pair_natural(const mg_level *L, const mg_real *x, const mg_real *b,
                                         int J, int colour, int nc, mg_real *restrict cb) {
  int fx = L->nx, fz = L->nz;
  int ja = 2 * J, jb = ja + 1, ca = colour, cbo = 1 - colour;
  const mg_real *restrict xa = x + (size_t)ja * fx, *restrict xb = xa + fx;
  const mg_real *restrict xs = ja > 0 ? xa - fx : L->zero_row;
  const mg_real *restrict xn = jb < fz - 1 ? xb + fx : L->zero_row;
  const mg_real *restrict ba = b + (size_t)ja * fx, *restrict bb = ba + fx;
  const mg_real *restrict txa = L->wtx + (size_t)ja * fx, *restrict txb = txa + fx;
  const mg_real *restrict tza = L->wtz + (size_t)ja * fx, *restrict tzb = tza + fx,
                          *restrict tzc = tzb + fx;
  const mg_real *restrict dga = L->wdiag + (size_t)ja * fx, *restrict dgb = dga + fx;
#define RES_A(i, w, e) (ba[i] - apply_cell_r(xa, xs, xb, txa, tza, tzb, dga, i, w, e))
#define RES_B(i, w, e) (bb[i] - apply_cell_r(xb, xa, xn, txb, tzb, tzc, dgb, i, w, e))
  /* the periodic ends: cell 0 of row ja (colour 0) or cell fx-1 (colour 1) */
  {
    int i = ca, ib = cbo;
    cb[0] = RES_A(i, i == 0 ? fx - 1 : i - 1, i + 1) + RES_B(ib, ib == 0 ? fx - 1 : ib - 1, ib + 1);
  }
  VFB_SIMD
  for (int I = 1; I < nc - 1; I++) {
    int i = 2 * I + ca, ib = 2 * I + cbo;
    cb[I] = RES_A(i, i - 1, i + 1) + RES_B(ib, ib - 1, ib + 1);
  }
  {
    int I = nc - 1, i = 2 * I + ca, ib = 2 * I + cbo;
    cb[I] = RES_A(i, i - 1, i == fx - 1 ? 0 : i + 1) + RES_B(ib, ib - 1, ib == fx - 1 ? 0 : ib + 1);
  }
#undef RES_A
#undef RES_B
}

/* The same for a split fine level: row 2J's cells of `colour` are its half
 * of parity `colour`, row 2J + 1's the other half; coarse cell I takes cell
 * I of each. */
static inline void restrict_pair_split(const mg_level *L, const mg_real *x, const mg_real *b, int J,
                                       int colour, mg_real *restrict cb) {
  int ha = colour, hb = 1 - colour, nh = L->nh;
  half_rows_r A = half_rows_at_r(&L->op, (mg_real *)x, 2 * J, ha),
              B = half_rows_at_r(&L->op, (mg_real *)x, 2 * J + 1, hb);
  const mg_real *restrict ba = b + A.off, *restrict bb = b + B.off;
#define RES_SA(k, wi, ei)                                                                          \
  (ba[k] - split_apply_cell_r(A.xh, A.xo, A.xs, A.xn, A.txh, A.txo, A.ts, A.tn, A.dg, k, wi, ei))
#define RES_SB(k, wi, ei)                                                                          \
  (bb[k] - split_apply_cell_r(B.xh, B.xo, B.xs, B.xn, B.txh, B.txo, B.ts, B.tn, B.dg, k, wi, ei))
  cb[0] = RES_SA(0, ha == 0 ? nh - 1 : 0, ha) + RES_SB(0, hb == 0 ? nh - 1 : 0, hb);
  VFB_SIMD
  for (int I = 1; I < nh - 1; I++)
    cb[I] = RES_SA(I, I - 1 + ha, I + ha) + RES_SB(I, I - 1 + hb, I + hb);
  {
    int I = nh - 1;
    cb[I] = RES_SA(I, I - 1 + ha, ha == 1 ? 0 : I) + RES_SB(I, I - 1 + hb, hb == 1 ? 0 : I);
  }
#undef RES_SA
#undef RES_SB
}

/* The residual b - A x of level L restricted onto C->b (the aggregation's
 * sums), after a smoothing pass whose last sweep was of the other colour
 * than `colour`: each cell of that colour was just solved for its
 * neighbours, all of `colour`, so its residual is zero but for rounding.
 * With 2 x 2 aggregation only the cells of `colour` are evaluated, one in
 * each fine row of a coarse cell (half the work of the whole residual, and
 * no array of it); other aggregations take the whole residual into L->r,
 * row by row. Either way each coarse row is made from its own fine rows, so
 * no barrier stands between the residual and the restriction; a split
 * coarse level gets each row natural first, then split. */
static void restrict_residual(const mg_level *L, mg_level *C, const mg_real *x, const mg_real *b,
                              int colour) {
  int fx = L->nx, rx = L->rx, rz = L->rz, nc = C->nx;
  MG_FOR
  for (int J = 0; J < C->nz; J++) {
    mg_real *restrict cb = (C->split ? C->nat : C->b) + (size_t)J * nc;
    if (!(rx == 2 && rz == 2 && fx >= 4)) {
      for (int k = 0; k < rz; k++)
        apply_row_r(&L->op, x, rz * J + k, b + (size_t)(rz * J + k) * fx,
                    L->r + (size_t)(rz * J + k) * fx);
      aggregate_level_row(L, L->r, J, nc, cb);
    } else if (L->split) {
      restrict_pair_split(L, x, b, J, colour, cb);
    } else {
      restrict_pair_natural(L, x, b, J, colour, nc, cb);
    }
    if (C->split) split_row_r(cb, C->b + (size_t)J * nc, nc);
  }
  sync_wait(L->sync);
}

/* The coarse diag alone (the sums of coarsen, in the same order), and the
 * fine level's smoother denominators. */
static void coarsen_diag(mg_level *F, mg_level *C) {
  MG_FOR
  for (int J = 0; J < C->nz; J++) {
    aggregate_row(F->diag, F->nx, F->rx, F->rz, J, C->nx, C->diag + J * C->nx);
    level_row_from(C, C->diag + J * C->nx, C->wdiag + J * C->nx);
    for (int b = 0; b < F->rz; b++) level_dsum_row(F, F->rz * J + b);
  }
  sync_wait(F->sync);
}

int vfb_mg_setup_diag(vfb_mg *mg) {
#pragma omp parallel if (mg->lev[0].n >= VFB_MG_PAR_MIN_CELLS)
  {
    level0_coefficients(mg, true);
    for (int l = 0; l + 1 < mg->nlev; l++) coarsen_diag(&mg->lev[l], &mg->lev[l + 1]);
    level_dsum(&mg->lev[mg->nlev - 1]);
  }
  return factor_coarsest(mg);
}

int vfb_mg_setup(vfb_mg *mg) {
  /* the interior z-faces couple both cells; the boundary rows only one: the
     apply/GS code handles both, the coarsening averages them alike */
#pragma omp parallel if (mg->lev[0].n >= VFB_MG_PAR_MIN_CELLS)
  {
    /* each level's smoother denominators in the pass that coarsens it; the
       coarsest's after (the region's end joins the team) */
    level0_coefficients(mg, false);
    for (int l = 0; l + 1 < mg->nlev; l++) coarsen(&mg->lev[l], &mg->lev[l + 1]);
    level_dsum(&mg->lev[mg->nlev - 1]);
  }
  return factor_coarsest(mg);
}

/* The prolongation (piecewise constant) onto row j of level L: cell i takes
 * coarse cell i / rx of coarse row j / rz (+ the W-cycle's second
 * correction, where `ce`); either level of either layout. */
static inline void prolong_row(const mg_level *L, const mg_level *C, mg_real *x, const mg_real *ce,
                               int j) {
  int fx = L->nx, rx = L->rx, J = j / L->rz;
  mg_real *restrict xr = x + (size_t)j * fx;
  const mg_real *restrict cx = C->x + (size_t)J * C->nx;
  const mg_real *restrict cxe = ce ? ce + (size_t)J * C->nx : NULL;
  if (L->split && rx == 2 && !C->split) { /* both halves' cell k: coarse cell k */
    int nh = L->nh;
    for (int h = 0; h < 2; h++) {
      mg_real *restrict xh = xr + h * nh;
      if (cxe) {
        VFB_SIMD
        for (int k = 0; k < nh; k++) xh[k] += cx[k] + cxe[k];
      } else {
        VFB_SIMD
        for (int k = 0; k < nh; k++) xh[k] += cx[k];
      }
    }
  } else if (L->split && rx == 2) { /* coarse cell k: its half k % 2, at k / 2 */
    int nh = L->nh, ch = C->nh;
    for (int h = 0; h < 2; h++) {
      mg_real *restrict xh = xr + h * nh;
      if (cxe) {
        for (int m = 0; m < ch; m++) {
          xh[2 * m] += cx[m] + cxe[m];
          xh[2 * m + 1] += cx[ch + m] + cxe[ch + m];
        }
      } else {
        for (int m = 0; m < ch; m++) {
          xh[2 * m] += cx[m];
          xh[2 * m + 1] += cx[ch + m];
        }
      }
    }
  } else if (!L->split && !C->split && rx == 2) {
    if (cxe) {
      VFB_SIMD
      for (int i = 0; i < fx; i++) xr[i] += cx[i / 2] + cxe[i / 2];
    } else {
      VFB_SIMD
      for (int i = 0; i < fx; i++) xr[i] += cx[i / 2];
    }
  } else {
    for (int i = 0; i < fx; i++) {
      size_t pc = level_at(C, i / rx, J) - (size_t)J * C->nx,
             pf = level_at(L, i, j) - (size_t)j * fx;
      xr[pf] += cxe ? cx[pc] + cxe[pc] : cx[pc];
    }
  }
}

/* x = V- or W-cycle(b) from x = 0 on level l (x not read); called by every
 * thread of the team (or by one). `z`, where not NULL (the finest level):
 * x also into z in double, and the row sums of r . z into `rowsum` (the
 * CG's r . z; gs_pair). */
#if MG_SWEEPS < 1
#error "MG_SWEEPS must be at least 1 (the first sweep starts from x = 0)"
#endif
static void vcycle(vfb_mg *mg, int l, const mg_real *b, mg_real *x, const double *r, double *z,
                   double *rowsum) {
  mg_level *L = &mg->lev[l];
  if (l == mg->nlev - 1) {
    if (omp_get_thread_num() == 0) {
      solve_coarsest(mg, x, b);
      if (z)
        for (int j = 0; j < L->nz; j++) {
          size_t r0 = (size_t)j * (size_t)L->nx;
          for (int i = 0; i < L->nx; i++) z[r0 + i] = (double)x[r0 + i];
          rowsum[j] = row_dot(z + r0, r + r0, L->nx);
        }
    }
    sync_wait(&mg->sync);
    return;
  }
  if (omp_get_num_threads() > 1 && L->n < VFB_MG_PAR_MIN_CELLS) {
    /* this level and those below on one thread: an inactive nested region
       of one thread, to which the orphaned loops bind */
    if (omp_get_thread_num() == 0) {
#pragma omp parallel num_threads(1)
      vcycle(mg, l, b, x, r, z, rowsum);
    }
    sync_wait(&mg->sync);
    return;
  }
  /* pre-smoothing, red then black, the first sweep from x = 0 */
  for (int s = 0; s < MG_SWEEPS; s++) gs_pair(L, x, b, 0, s == 0, NULL, NULL, NULL);
  mg_level *C = &mg->lev[l + 1];
  restrict_residual(L, C, x, b, 0); /* the last sweep was black: red residuals only */
  vcycle(mg, l + 1, C->b, C->x, NULL, NULL, NULL);
  /* W-cycle (gamma = 2): a second cycle on the coarse level's own residual
     (not on the coarsest, solved exactly; with a w_depth only on the coarse
     levels 1 .. w_depth, a V-cycle below them) */
  int visits = mg->w_depth > 0 && l + 1 > mg->w_depth ? 1 : mg->gamma; /* gamma <= 2 */
  const mg_real *ce = NULL; /* the second visit's correction, added in the prolongation */
  if (visits > 1 && l + 2 < mg->nlev) {
    /* the whole residual: the red residuals the first visit's last sweep
       left are zero only to the float arithmetic's rounding, and near
       convergence that rounding is as large as the black residuals; taking
       the black ones alone made the preconditioner inconsistent enough to
       stall the CG of the gas pressure at 1e-5 (tests/test_multigrid.c) */
    level_residual(C, C->x, C->b, C->w);
    vcycle(mg, l + 1, C->w, C->e, NULL, NULL, NULL);
    ce = C->e;
  }
  MG_FOR
  for (int j = 0; j < L->nz; j++) prolong_row(L, C, x, ce, j);
  sync_wait(&mg->sync);
  for (int s = 0; s < MG_SWEEPS; s++) {
    bool last = s == MG_SWEEPS - 1;
    gs_pair(L, x, b, 1, false, last ? r : NULL, last ? z : NULL, last ? rowsum : NULL);
  }
}

void vfb_mg_residual(vfb_mg *mg, const double *f, const double *phi, double *r) {
  mg_level *L = &mg->lev[0];
  for (int j = 0; j < L->nz; j++) {
    size_t r0 = (size_t)j * (size_t)L->nx;
    apply_row_d(&mg->op0, phi, j, f + r0, r + r0);
  }
}

/* The CG's search direction and its image: p = z + beta p (p = z where
 * `copy`), q = A p and the row sums of p . q, in one pass over the rows
 * (row_pipeline: a row of q needs the rows j-1 .. j+1 of p). Each value is
 * that of the separate loops, in the same order. */
typedef struct {
  const vfb_mg *mg;
  const double *z;
  double *p, *q, *rowsum, beta;
  bool copy;
} direction_pass;
static void direction_update_stage(void *ctx, int j) {
  const direction_pass *d = ctx;
  int nx = d->mg->lev[0].nx;
  double *restrict pr = d->p + (size_t)j * nx;
  const double *restrict zr = d->z + (size_t)j * nx;
  const double beta = d->beta; /* a local: else the loop reloads it and stays scalar */
  if (d->copy)
    memcpy(pr, zr, sizeof(double) * (size_t)nx);
  else
    for (int i = 0; i < nx; i++) pr[i] = zr[i] + beta * pr[i];
}
static void direction_apply_stage(void *ctx, int j) {
  const direction_pass *d = ctx;
  size_t r0 = (size_t)j * (size_t)d->mg->lev[0].nx;
  apply_row_d(&d->mg->op0, d->p, j, NULL, d->q + r0);
  d->rowsum[j] = row_dot(d->p + r0, d->q + r0, d->mg->lev[0].nx);
}
static void direction_apply(vfb_mg *mg, const double *z, double beta, bool copy, double *p,
                            double *q, double *rowsum) {
  direction_pass d = {mg, z, p, q, rowsum, beta, copy};
  row_pipeline(mg->lev[0].nz, &mg->sync, direction_update_stage, direction_apply_stage, &d);
}

/* The outcome of the CG of one team (written by thread 0). */
typedef struct {
  int status; /* 0, 1 no convergence, 2 non-finite on entry, 3 non-finite, 4 breakdown */
  double pq, tol;
  vfb_mg_report rep;
} cg_out;

/* Preconditioned CG, run by every thread of the team: each computes the same
 * scalars and takes the same branches. The preconditioner's right-hand
 * side is r in mg_real (L->b), written where r is. */
#ifndef MG_CG_RESTART
#define MG_CG_RESTART 8
#endif
static void cg(vfb_mg *mg, const double *f, double *phi, double rtol, double atol, int max_iter,
               cg_out *out) {
  mg_level *L = &mg->lev[0];
  int nz = L->nz, nx = L->nx;
  double *r = mg->cg_r, *z = mg->cg_z, *p = mg->cg_p, *q = mg->cg_q;
  mg_real *br = L->b;
  /* r = f - A phi, f . f and r . r in one pass (row sums, added in row order) */
  MG_FOR
  for (int j = 0; j < nz; j++) {
    size_t r0 = (size_t)j * (size_t)nx;
    const double *fr = f + r0;
    double *rr = r + r0;
    apply_row_d(&mg->op0, phi, j, fr, rr);
    mg->rowsum[j] = row_dot(fr, fr, nx);
    mg->rowsum2[j] = row_dot(rr, rr, nx);
    level_row_from(L, rr, br + r0);
  }
  sync_wait(&mg->sync);
  double fnorm = sqrt(sum_rows(mg->rowsum, nz)), rnorm = sqrt(sum_rows(mg->rowsum2, nz));
  cg_out o = {0, 0, rtol * fnorm + atol, {0, rnorm, rnorm, fnorm}};
  if (!isfinite(rnorm)) {
    o.status = 2;
  } else if (rnorm > o.tol) {
    /* three row-sum buffers, each written again only after a barrier that
       follows every thread's reading of it: r . z (rowsum, taken by the
       preconditioner's last sweep), p . q (rowsum3), r . r (rowsum2) */
    vcycle(mg, 0, br, L->x, r, z, mg->rowsum);
    double rz = sum_rows(mg->rowsum, nz), beta = 0, r_check = rnorm;
    o.status = 1;
    for (int it = 1; it <= max_iter; it++) {
      /* p = z + beta p, q = A p and p . q in one pass over the rows */
      direction_apply(mg, z, beta, beta == 0.0, p, q, mg->rowsum3);
      double pq = sum_rows(mg->rowsum3, nz);
      if (!(pq > 0)) {
        o.status = 4, o.pq = pq;
        break;
      }
      double alpha = rz / pq;
      /* the update and r . r in one pass */
      MG_FOR
      for (int j = 0; j < nz; j++) {
        double *restrict phr = phi + j * nx, *restrict rr = r + j * nx;
        const double *restrict pr = p + j * nx, *restrict qr = q + j * nx;
        for (int i = 0; i < nx; i++) {
          phr[i] += alpha * pr[i];
          rr[i] -= alpha * qr[i];
        }
        level_row_from(L, rr, br + j * nx);
        mg->rowsum2[j] = row_dot(rr, rr, nx);
      }
      sync_wait(&mg->sync);
      rnorm = sqrt(sum_rows(mg->rowsum2, nz));
      o.rep.iterations = it;
      o.rep.res = rnorm;
      if (!isfinite(rnorm)) {
        o.status = 3;
        break;
      }
      if (rnorm <= o.tol) {
        o.status = 0;
        break;
      }
      /* a stall (the float cycle is symmetric only to its rounding, which
         can cost the directions their conjugacy: the gas pressure's CG
         stalled at 1e-5 in a bubbling bed, tests/test_multigrid.c): where
         MG_CG_RESTART iterations have not gained a factor 10, a restart from
         the true residual f - A phi */
      bool restart = false;
      if (it % MG_CG_RESTART == 0) {
        restart = rnorm > 0.1 * r_check;
        r_check = rnorm;
      }
      if (restart) {
        MG_FOR
        for (int j = 0; j < nz; j++) {
          size_t r0 = (size_t)j * (size_t)nx;
          apply_row_d(&mg->op0, phi, j, f + r0, r + r0);
          level_row_from(L, r + r0, br + r0);
        }
        sync_wait(&mg->sync);
      }
      vcycle(mg, 0, br, L->x, r, z, mg->rowsum);
      double rz_new = sum_rows(mg->rowsum, nz);
      beta = restart ? 0.0 : rz_new / rz;
      rz = rz_new;
    }
  }
  if (omp_get_thread_num() == 0) *out = o;
}

int vfb_mg_solve(vfb_mg *mg, const double *f, double *phi, double rtol, double atol, int max_iter,
                 vfb_mg_report *rep) {
  cg_out o;
#pragma omp parallel if (mg->lev[0].n >= VFB_MG_PAR_MIN_CELLS)
  cg(mg, f, phi, rtol, atol, max_iter, &o);
  if (rep) *rep = o.rep;
  switch (o.status) {
  case 0: return VFB_SUCCESS;
  case 2: VFB_ERROR(VFB_ESOLVER, "multigrid: non-finite residual on entry");
  case 3: VFB_ERROR(VFB_ESOLVER, "multigrid: non-finite residual");
  case 4: VFB_ERROR(VFB_ESOLVER, "multigrid: CG breakdown (p.Ap = %g)", o.pq);
  default:
    VFB_ERROR(VFB_EMAXITER, "multigrid: no convergence in %d iterations (|r| = %.3g, target %.3g)",
              max_iter, o.rep.res, o.tol);
  }
}
