/**
 * # A x on one row of a multigrid level, for one floating-point type
 *
 * Included by multigrid.c once per type: the CG applies the finest operator
 * in double, the preconditioner its levels in mg_real. Before each
 * inclusion define MG_T (the type) and MG_SUF (a suffix for the names);
 * both are undefined at the end. Not a header of its own: no guard.
 *
 * The operator of multigrid.h on a row j of a level of either layout
 * (multigrid.c, mg_level): natural (cell i at j nx + i), or split by the
 * parity of i (even cells at j nx + k, odd ones at j nx + nh + k).
 */
#define MG_CAT2(a, b) a##_##b
#define MG_CAT(a, b)  MG_CAT2(a, b)
#define MG_FN(name)   MG_CAT(name, MG_SUF)
#define MG_OP         MG_FN(mg_op)

/* A level's operator in one type: the coefficients in the level's layout. */
typedef struct {
  int nx, nz, nh;
  bool split;
  const MG_T *tx, *tz, *dg; /* tx: nx * nz, tz: nx * (nz + 1), dg: nx * nz */
  const MG_T *zero;         /* nx zeros: beyond a Dirichlet boundary */
} MG_OP;

/* A x at cell (i, j) of a natural row: the generic form (any nx, the
 * periodic wrap). */
static inline MG_T MG_FN(apply_at)(const MG_OP *A, const MG_T *x, int i, int j) {
  int nx = A->nx, p = j * nx + i;
  MG_T xp = x[p];
  MG_T a = A->dg[p] * xp;
  if (nx > 1) {
    int w = i == 0 ? nx - 1 : i - 1, e = i == nx - 1 ? 0 : i + 1;
    a += A->tx[p] * (xp - x[j * nx + w]);
    a += A->tx[j * nx + e] * (xp - x[j * nx + e]);
  }
  a += A->tz[p] * (j > 0 ? xp - x[p - nx] : xp);
  a += A->tz[p + nx] * (j < A->nz - 1 ? xp - x[p + nx] : xp);
  return a;
}

/* A x at cell i of a natural row: row pointers (xs, xn: the rows below and
 * above, or the zero row beyond a Dirichlet boundary, where xp - 0 = xp). */
static inline MG_T MG_FN(apply_cell)(const MG_T *restrict xr, const MG_T *restrict xs,
                                     const MG_T *restrict xn, const MG_T *restrict tx,
                                     const MG_T *restrict ts, const MG_T *restrict tn,
                                     const MG_T *restrict dg, int i, int w, int e) {
  MG_T xp = xr[i];
  MG_T a = dg[i] * xp + tx[i] * (xp - xr[w]) + tx[e] * (xp - xr[e]);
  a += ts[i] * (xp - xs[i]);
  a += tn[i] * (xp - xn[i]);
  return a;
}

/* The same at cell k of a half of a split row: `xh` that half, `xo` the
 * other, whose cells wi and ei are the west and east neighbours (the east
 * face's conductance at txo[ei]); the operands and order of apply_cell. */
static inline MG_T MG_FN(split_apply_cell)(const MG_T *restrict xh, const MG_T *restrict xo,
                                           const MG_T *restrict xs, const MG_T *restrict xn,
                                           const MG_T *restrict txh, const MG_T *restrict txo,
                                           const MG_T *restrict ts, const MG_T *restrict tn,
                                           const MG_T *restrict dg, int k, int wi, int ei) {
  MG_T xp = xh[k];
  MG_T a = dg[k] * xp + txh[k] * (xp - xo[wi]) + txo[ei] * (xp - xo[ei]);
  a += ts[k] * (xp - xs[k]);
  a += tn[k] * (xp - xn[k]);
  return a;
}

/* The row pointers of half h of row j of a split level (vector x). */
typedef struct {
  MG_T *xh;
  const MG_T *xo, *xs, *xn, *txh, *txo, *ts, *tn, *dg;
  size_t off; /* the half's offset in the level's arrays */
} MG_FN(half_rows);
static inline MG_FN(half_rows) MG_FN(half_rows_at)(const MG_OP *A, MG_T *x, int j, int h) {
  int nx = A->nx, nh = A->nh;
  size_t r0 = (size_t)j * (size_t)nx, oh = r0 + (size_t)(h * nh), oo = r0 + (size_t)((1 - h) * nh);
  MG_FN(half_rows) R;
  R.off = oh;
  R.xh = x + oh;
  R.xo = x + oo;
  R.xs = (j > 0 ? x + r0 - nx : A->zero) + h * nh;
  R.xn = (j < A->nz - 1 ? x + r0 + nx : A->zero) + h * nh;
  R.txh = A->tx + oh;
  R.txo = A->tx + oo;
  R.ts = A->tz + oh;
  R.tn = A->tz + oh + nx;
  R.dg = A->dg + oh;
  return R;
}

/* out = b - A x (b may be NULL: out = A x) on half h of row j of a split
 * level; `b` and `out` point at that half. For h = 0 the west neighbour of
 * cell k is k - 1 of the other half (k = 0: its last cell, the periodic
 * wrap), the east one k; for h = 1 the west one k, the east one k + 1 (the
 * last: cell 0). */
static inline void MG_FN(split_apply_half)(const MG_OP *A, const MG_T *x, int j, int h,
                                           const MG_T *restrict b, MG_T *restrict out) {
  MG_FN(half_rows) R = MG_FN(half_rows_at)(A, (MG_T *)x, j, h);
  int nh = A->nh;
  const MG_T *xh = R.xh;
#define SPLIT_A(k, wi, ei)                                                                         \
  MG_FN(split_apply_cell)(xh, R.xo, R.xs, R.xn, R.txh, R.txo, R.ts, R.tn, R.dg, k, wi, ei)
  if (h == 0) {
    out[0] = b ? b[0] - SPLIT_A(0, nh - 1, 0) : SPLIT_A(0, nh - 1, 0);
    if (b) {
      VFB_SIMD
      for (int k = 1; k < nh; k++) out[k] = b[k] - SPLIT_A(k, k - 1, k);
    } else {
      VFB_SIMD
      for (int k = 1; k < nh; k++) out[k] = SPLIT_A(k, k - 1, k);
    }
  } else {
    if (b) {
      VFB_SIMD
      for (int k = 0; k < nh - 1; k++) out[k] = b[k] - SPLIT_A(k, k, k + 1);
    } else {
      VFB_SIMD
      for (int k = 0; k < nh - 1; k++) out[k] = SPLIT_A(k, k, k + 1);
    }
    out[nh - 1] = b ? b[nh - 1] - SPLIT_A(nh - 1, nh - 1, 0) : SPLIT_A(nh - 1, nh - 1, 0);
  }
#undef SPLIT_A
}

/* out = A x on row j, or out = b - A x where b (that row of b) is given.
 * Natural rows of nx >= 3: the periodic ends apart, the interior without
 * the wrap test (it vectorizes). A missing neighbour row is Dirichlet 0. */
static inline void MG_FN(apply_row)(const MG_OP *A, const MG_T *x, int j, const MG_T *restrict b,
                                    MG_T *restrict out) {
  int nx = A->nx, nz = A->nz, r0 = j * nx;
  if (A->split) {
    MG_FN(split_apply_half)(A, x, j, 0, b, out);
    MG_FN(split_apply_half)(A, x, j, 1, b ? b + A->nh : NULL, out + A->nh);
    return;
  }
  if (nx < 3) {
    for (int i = 0; i < nx; i++)
      out[i] = b ? b[i] - MG_FN(apply_at)(A, x, i, j) : MG_FN(apply_at)(A, x, i, j);
    return;
  }
  const MG_T *tx = A->tx + r0, *ts = A->tz + r0, *tn = A->tz + r0 + nx, *dg = A->dg + r0;
  const MG_T *xr = x + r0;
  const MG_T *xs = j > 0 ? x + r0 - nx : A->zero, *xn = j < nz - 1 ? x + r0 + nx : A->zero;
  MG_T a0 = MG_FN(apply_cell)(xr, xs, xn, tx, ts, tn, dg, 0, nx - 1, 1);
  MG_T a1 = MG_FN(apply_cell)(xr, xs, xn, tx, ts, tn, dg, nx - 1, nx - 2, 0);
  if (b) {
    out[0] = b[0] - a0;
    for (int i = 1; i < nx - 1; i++)
      out[i] = b[i] - MG_FN(apply_cell)(xr, xs, xn, tx, ts, tn, dg, i, i - 1, i + 1);
    out[nx - 1] = b[nx - 1] - a1;
  } else {
    out[0] = a0;
    for (int i = 1; i < nx - 1; i++)
      out[i] = MG_FN(apply_cell)(xr, xs, xn, tx, ts, tn, dg, i, i - 1, i + 1);
    out[nx - 1] = a1;
  }
}

#undef MG_OP
#undef MG_FN
#undef MG_CAT
#undef MG_CAT2
#undef MG_T
#undef MG_SUF
