/**
 * # A geometric multigrid solver for 5-point flux-form operators (O(N))
 *
 * Solves, on an nx x nz cell grid periodic in x,
 *
 *     diag_P phi_P + sum over the faces of P of T_f (phi_P - phi_nb) = f_P
 *
 * i.e. the finite-volume form of  c phi - div(k grad phi) = f  integrated over
 * each cell (for square cells T = k on the face). `tx[j*nx + i]` is the
 * conductance of the face between cells (i-1, j) and (i, j) (i = 0 couples to
 * nx-1: periodic); `tz[j*nx + i]`, j = 0 .. nz, that of the face between
 * (i, j-1) and (i, j), where rows 0 and nz are the bottom and top boundaries:
 * a conductance there couples P to a Dirichlet value 0 beyond the boundary,
 * and 0 means no flux (Neumann). All T >= 0, diag >= 0, and the operator must
 * be non-singular (some diag > 0 or some boundary conductance > 0).
 *
 * Method: conjugate gradients preconditioned by one symmetric V(2,2) cycle
 * (or W(2,2), vfb_mg_set_cycle):
 * red-black Gauss-Seidel smoothing (red-black forward before the coarse
 * correction, black-red after, so the preconditioner is symmetric; the
 * first sweep from zero without zeroing, the residual after a sweep taken
 * only at the other colour's cells, where it is not zero by construction), cell
 * aggregation of 2 x 2 cells (2 x 1 or 1 x 2 when one dimension is odd:
 * semi-coarsening; coarse conductance = mean of the fine faces on the coarse
 * face times its length over the coarse distance, coarse diag = sum),
 * piecewise-constant transfer, and a banded Cholesky factorization on the
 * coarsest grid (half-bandwidth nx, the periodic wrap included). Coarsening
 * goes on while a dimension is even and the grid has more than 64 cells, so
 * grids of 2^k times a small number are fastest. The CG (its vectors, A p,
 * the dot products) is in double on the caller's arrays; the cycle that
 * preconditions it in float, its levels with an even row length split by
 * the parity of i (each colour of a row one contiguous half: the sweeps
 * vectorize); the coarsest factored in double (multigrid.c). Work per cycle is O(N); with the CG acceleration the iterations are
 * nearly independent of N (tests/test_multigrid.c bounds them). OpenMP over rows,
 * one parallel region per setup and per solve (grids of 3000 cells and more),
 * synchronized by a spinning barrier of our own (libgomp's costs 5 times
 * more here, multigrid.c), each Gauss-Seidel pair of colours one pass over
 * each thread's block of rows;
 * every sum is taken in a fixed order, so results depend neither on timing
 * nor on the number of threads (tests/test_multigrid.c).
 */
#ifndef VFB_GRID2D_MULTIGRID_H
#define VFB_GRID2D_MULTIGRID_H

typedef struct vfb_mg vfb_mg;

typedef struct {
  int iterations;   /* CG iterations taken */
  double res0, res; /* initial and final residual 2-norms */
  double fnorm;     /* 2-norm of f */
} vfb_mg_report;

/* A solver for an nx x nz grid (nx, nz >= 1); NULL when out of memory. */
vfb_mg *vfb_mg_create(int nx, int nz);
void vfb_mg_free(vfb_mg *mg);
/* The finest level's coefficient arrays, to be filled by the caller before
 * vfb_mg_setup: tx (nx*nz), tz (nx*(nz+1)), diag (nx*nz). */
double *vfb_mg_tx(vfb_mg *mg);
double *vfb_mg_tz(vfb_mg *mg);
double *vfb_mg_diag(vfb_mg *mg);
/* Build the coarse levels and factor the coarsest; VFB_ESOLVER if the
 * coarsest operator is not positive definite (a singular problem). */
int vfb_mg_setup(vfb_mg *mg);
/* The same after a vfb_mg_setup when only diag has changed since (tx and tz
 * as they were): the coarse diagonals, the smoother's denominators and the
 * coarsest factor anew, the coarse conductances kept (the Newton of the
 * solids pressure, whose iterations change the diagonal only). The same
 * operator, to the bit, as a full setup. */
int vfb_mg_setup_diag(vfb_mg *mg);
/* Solve A phi = f (phi holds the initial guess on entry) until
 * |r| <= rtol |f| + atol (2-norms); VFB_EMAXITER after max_iter iterations
 * (phi then holds the last iterate). `rep` may be NULL. */
int vfb_mg_solve(vfb_mg *mg, const double *f, double *phi, double rtol, double atol, int max_iter,
                 vfb_mg_report *rep);
/* r = f - A phi on the finest level (for tests). */
void vfb_mg_residual(vfb_mg *mg, const double *f, const double *phi, double *r);
/* The cycle of the preconditioner: gamma 1 is the V(2,2) cycle, 2 a
 * W(2,2) cycle (each coarse level but the coarsest visited twice, the second
 * time on its own residual: still symmetric, so CG stays valid). W costs
 * about 1.5 times a V cycle on a 2D grid and pays where a V needs many
 * iterations (the gas pressure: 34-47 % fewer, measured in
 * docs/performance.md); default 1. */
void vfb_mg_set_cycle(vfb_mg *mg, int gamma);
/* Truncate the W-cycle: only the coarse levels 1 .. depth (level 0 the
 * finest) are visited twice per visit of the level above them; below, the
 * cycle is a V (depth 0, the default: the whole W). On two threads the
 * levels under VFB_MG_PAR_MIN_CELLS run on one thread while the other waits,
 * and the full W visits them 2^l times: at 1 mm (200 x 160) depth 1 takes
 * 14 % more gas-pressure iterations than the full W but 9 % less time on 2
 * threads, the same on one (docs/performance.md). */
void vfb_mg_set_w_depth(vfb_mg *mg, int depth);
/* Number of levels (1 = direct solve only). */
int vfb_mg_levels(const vfb_mg *mg);

#endif
