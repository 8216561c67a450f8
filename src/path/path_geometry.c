/* Path geometry of the string method: chord arc lengths of the images in a Metric,
 * their re-placement at equal arc length as fixed linear combinations (linear or not-a-knot cubic
 * spline weights in that parameter), and unit tangents. */
#include "path/path_geometry.h"

const char *const PathInterpNames[] = {"linear", "cubic", NULL};

/* A vector of another grid would only show as a wrong norm (or a crash) far from here; the check
 * is collective so that a mismatch on one rank stops every rank. */
static PetscErrorCode CheckImages(const Metric *pm, PetscInt n, Vec *phi)
{
  MPI_Comm comm = pm->comm;
  PetscInt bad  = -1;

  PetscFunctionBeginUser;
  PetscCheck(n >= 2, comm, PETSC_ERR_ARG_OUTOFRANGE, "a path needs at least 2 images, got %" PetscInt_FMT, n);
  for (PetscInt i = 0; i < n && bad < 0; i++) {
    PetscInt nl = -1;
    if (phi[i]) PetscCall(VecGetLocalSize(phi[i], &nl));
    if (nl != pm->nlocal) bad = i;
  }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPIU_INT, MPI_MAX, comm));
  PetscCheck(bad < 0, comm, PETSC_ERR_ARG_WRONG, "image %" PetscInt_FMT " of the path is missing or not a vector of the model's grid", bad);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Distance(const Metric *pm, Vec a, Vec b, Vec work, PetscReal *d)
{
  PetscReal d2 = 0;

  PetscFunctionBeginUser;
  PetscCall(VecWAXPY(work, -1.0, a, b));
  PetscCall(pm->inner(pm->ctx, work, work, &d2));
  *d = PetscSqrtReal(d2);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PathArcLength(const Metric *pm, PetscInt n, Vec *phi, Vec work, PetscReal *s)
{
  PetscFunctionBeginUser;
  PetscCall(CheckImages(pm, n, phi));
  s[0] = 0;
  for (PetscInt i = 1; i < n; i++) {
    PetscReal d = 0;
    PetscCall(Distance(pm, phi[i - 1], phi[i], work, &d));
    s[i] = s[i - 1] + d;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A segment below the round-off of the path's length cannot be told from zero: the parameter
 * would not be single-valued there and the spline's divided differences would be noise. */
static PetscErrorCode CheckSegments(MPI_Comm comm, PetscInt n, const PetscReal *s)
{
  PetscFunctionBeginUser;
  PetscCheck(!PetscIsInfOrNanReal(s[n - 1]), comm, PETSC_ERR_FP, "the path's arc length is not finite: an image holds a NaN or an Inf");
  for (PetscInt i = 1; i < n; i++)
    PetscCheck(s[i] - s[i - 1] > PETSC_MACHINE_EPSILON * s[n - 1], comm, PETSC_ERR_ARG_WRONG, "images %" PetscInt_FMT " and %" PetscInt_FMT " of the path coincide (segment length %g of a path %g long): the arc-length parameter is not defined there", i - 1, i, (double)(s[i] - s[i - 1]), (double)s[n - 1]);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The cell [s_i, s_{i+1}] holding t, searched from the last one found: the targets increase. */
static PetscInt CellOf(PetscInt n, const PetscReal *s, PetscReal t, PetscInt i)
{
  while (i < n - 2 && s[i + 1] < t) i++;
  return i;
}

/* Target j of m, equally spaced over the n images' arc length. */
static PetscReal Target(PetscInt n, const PetscReal *s, PetscInt m, PetscInt j)
{
  return (PetscReal)j / (m - 1) * s[n - 1];
}

/* Row j (1 <= j <= m-2) of the m x n W: new image j as (1 - b) phi_i + b phi_{i+1}. */
static void LinearWeights(PetscInt n, const PetscReal *s, PetscInt m, PetscScalar *W)
{
  for (PetscInt j = 1, i = 0; j < m - 1; j++) {
    PetscReal t = Target(n, s, m, j), b;
    i                = CellOf(n, s, t, i);
    b                = (t - s[i]) / (s[i + 1] - s[i]);
    W[j * n + i]     = 1 - b;
    W[j * n + i + 1] = b;
  }
}

/* The moments M_i = S''(s_i) are linear in the values y: C = dM/dy, n x n. S' continuous at the
 * interior knots gives, for 1 <= i <= n-2,
 *   h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = r_i = 6 (y_{i+1} - y_i)/h_i - 6 (y_i - y_{i-1})/h_{i-1}.
 * Not-a-knot ends (S''' continuous at s_1 and at s_{n-2}: one cubic spans the first two cells,
 * one the last two) make M linear over those cells, M_0 = ((h_0 + h_1) M_1 - h_0 M_2)/h_1 and its
 * mirror. Natural ends (M_0 = 0) would put the path's curvature to zero there: an O(h^2) error in
 * the end cells, where not-a-knot's is O(h^4) like the rest. */

/* Row i of the system left for M_1 .. M_{n-2} (n >= 4) once M_0, M_{n-1} are substituted, rows 1
 * and n-2 scaled by h_1/(h_0 + h_1) and its mirror: coefficients abc of M_{i-1}, M_i, M_{i+1}, and
 * d r_i/dy in row (zero on entry). Every row is strictly diagonally dominant (h_0 + 2 h_1 >
 * |h_1 - h_0| on the end rows), so the elimination needs no pivoting. */
static void MomentRow(PetscInt n, const PetscReal *s, PetscInt i, PetscReal abc[3], PetscReal *row)
{
  PetscReal hl = s[i] - s[i - 1], hr = s[i + 1] - s[i], scale = 1;

  abc[0] = hl, abc[1] = 2 * (hl + hr), abc[2] = hr;
  if (i == 1) abc[0] = 0, abc[1] = hl + 2 * hr, abc[2] = hr - hl, scale = hr / (hl + hr);
  if (i == n - 2) abc[0] = hl - hr, abc[1] = 2 * hl + hr, abc[2] = 0, scale = hl / (hl + hr);
  row[i - 1] = 6 * scale / hl, row[i + 1] = 6 * scale / hr;
  row[i]     = -row[i - 1] - row[i + 1]; /* a constant has no curvature: the row sums to zero */
}

/* M_0 and M_{n-1} from their neighbours: M linear over the first two cells and the last two. */
static void EndMoments(PetscInt n, const PetscReal *s, PetscReal *C)
{
  PetscReal h0 = s[1] - s[0], h1 = s[2] - s[1], hm = s[n - 2] - s[n - 3], hn = s[n - 1] - s[n - 2];

  for (PetscInt k = 0; k < n; k++) {
    C[k]               = ((h0 + h1) * C[n + k] - h0 * C[2 * n + k]) / h1;
    C[(n - 1) * n + k] = ((hm + hn) * C[(n - 2) * n + k] - hn * C[(n - 3) * n + k]) / hm;
  }
}

/* n = 3: both conditions are the one at s_1, so the spline is the parabola through the three
 * images, M_0 = M_1 = M_2 = 2 y[s_0, s_1, s_2] = r_1/(3 (h_0 + h_1)). */
static void ParabolaMoments(const PetscReal *s, PetscReal *C)
{
  PetscReal h0 = s[1] - s[0], h1 = s[2] - s[1];

  C[3] = 2 / (h0 * (h0 + h1)), C[5] = 2 / (h1 * (h0 + h1)), C[4] = -C[3] - C[5];
  for (PetscInt k = 0; k < 3; k++) C[k] = C[6 + k] = C[3 + k];
}

/* The tridiagonal system solved for the n columns of its right side at once; n = 2 leaves C = 0
 * (the line through the two images; PathReparametrize has no image to move then anyway). */
static PetscErrorCode SplineMoments(PetscInt n, const PetscReal *s, PetscReal *C)
{
  PetscReal *c; /* the elimination's modified superdiagonal */

  PetscFunctionBeginUser;
  if (n == 3) ParabolaMoments(s, C);
  if (n < 4) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(PetscCalloc1(n, &c));
  for (PetscInt i = 1; i < n - 1; i++) {
    PetscReal abc[3], piv, *row = C + i * n, *prev = C + (i - 1) * n;
    MomentRow(n, s, i, abc, row);
    piv = abc[1] - abc[0] * c[i - 1];
    for (PetscInt k = 0; k < n; k++) row[k] = (row[k] - abc[0] * prev[k]) / piv;
    c[i] = abc[2] / piv;
  }
  for (PetscInt i = n - 3; i >= 1; i--)
    for (PetscInt k = 0; k < n; k++) C[i * n + k] -= c[i] * C[(i + 1) * n + k];
  EndMoments(n, s, C);
  PetscCall(PetscFree(c));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Row j of W: S(t) = a y_i + b y_{i+1} + h^2/6 ((a^3 - a) M_i + (b^3 - b) M_{i+1}) on cell i, with
 * a = (s_{i+1} - t)/h, b = 1 - a. The rows of C sum to zero (a constant has no curvature), so each
 * row of W sums to a + b = 1. */
static PetscErrorCode CubicWeights(PetscInt n, const PetscReal *s, PetscInt m, PetscScalar *W)
{
  PetscReal *C;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc1(n * n, &C));
  PetscCall(SplineMoments(n, s, C));
  for (PetscInt j = 1, i = 0; j < m - 1; j++) {
    PetscReal t = Target(n, s, m, j), h, a, b, ca, cb;
    i  = CellOf(n, s, t, i);
    h  = s[i + 1] - s[i];
    a  = (s[i + 1] - t) / h, b = 1 - a;
    ca = h * h / 6 * (a * a * a - a), cb = h * h / 6 * (b * b * b - b);
    for (PetscInt k = 0; k < n; k++) W[j * n + k] = ca * C[i * n + k] + cb * C[(i + 1) * n + k];
    W[j * n + i] += a;
    W[j * n + i + 1] += b;
  }
  PetscCall(PetscFree(C));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* out = sum_k w_k phi_k over the weights' support only: two images for linear, not n. */
static PetscErrorCode Combine(PetscInt n, const PetscScalar *w, Vec *phi, Vec out)
{
  PetscInt k0 = 0, k1 = n - 1;

  PetscFunctionBeginUser;
  while (k0 < k1 && w[k0] == 0) k0++;
  while (k1 > k0 && w[k1] == 0) k1--;
  PetscCall(VecSet(out, 0));
  PetscCall(VecMAXPY(out, k1 - k0 + 1, w + k0, phi + k0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PathReparametrize(const Metric *pm, PathInterp kind, PetscInt n, Vec *phi, Vec *work, PetscReal *s)
{
  PetscScalar *W;

  PetscFunctionBeginUser;
  PetscCheck(kind == PATH_LINEAR || kind == PATH_CUBIC, pm->comm, PETSC_ERR_ARG_OUTOFRANGE, "unknown path interpolation %d", (int)kind);
  PetscCall(PathArcLength(pm, n, phi, work[0], s));
  PetscCall(CheckSegments(pm->comm, n, s));
  PetscCall(PetscCalloc1(n * n, &W));
  if (kind == PATH_LINEAR) LinearWeights(n, s, n, W);
  else PetscCall(CubicWeights(n, s, n, W));
  /* every new image is made from the old ones before any is overwritten */
  for (PetscInt j = 1; j < n - 1; j++) PetscCall(Combine(n, W + j * n, phi, work[j - 1]));
  for (PetscInt j = 1; j < n - 1; j++) PetscCall(VecCopy(work[j - 1], phi[j]));
  PetscCall(PetscFree(W));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PathResample(const Metric *pm, PathInterp kind, PetscInt n, Vec *src, PetscInt m, Vec *dst, PetscReal *s)
{
  PetscScalar *W;

  PetscFunctionBeginUser;
  PetscCheck(m >= 2, pm->comm, PETSC_ERR_ARG_OUTOFRANGE, "a path needs at least 2 images, got %" PetscInt_FMT, m);
  PetscCall(PathArcLength(pm, n, src, dst[0], s));
  PetscCall(CheckSegments(pm->comm, n, s));
  PetscCall(PetscCalloc1(m * n, &W));
  if (kind == PATH_LINEAR || n == 2) LinearWeights(n, s, m, W);
  else PetscCall(CubicWeights(n, s, m, W));
  for (PetscInt j = 1; j < m - 1; j++) PetscCall(Combine(n, W + j * n, src, dst[j]));
  PetscCall(VecCopy(src[0], dst[0]));
  PetscCall(VecCopy(src[n - 1], dst[m - 1]));
  PetscCall(PetscFree(W));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PathSplineMax(PetscInt n, const PetscReal *s, const PetscReal *y, PetscReal *smax, PetscReal *ymax)
{
  PetscReal *C, *M;
  PetscInt   top = 0;

  PetscFunctionBeginUser;
  PetscCheck(n >= 2, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "a spline needs at least 2 points, got %" PetscInt_FMT, n);
  for (PetscInt i = 1; i < n; i++)
    if (y[i] > y[top]) top = i;
  *smax = s[top], *ymax = y[top];
  if (n < 3) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(PetscCalloc2(n * n, &C, n, &M));
  PetscCall(SplineMoments(n, s, C));
  for (PetscInt i = 0; i < n; i++)
    for (PetscInt k = 0; k < n; k++) M[i] += C[i * n + k] * y[k];
  /* the maximum of a smooth profile lies in a cell next to the highest point; sampled finely
   * enough that its error (quadratic in the sample spacing) is far below the spline's */
  for (PetscInt i = PetscMax(top - 1, 0); i <= PetscMin(top, n - 2); i++) {
    PetscReal h = s[i + 1] - s[i];
    for (PetscInt k = 0; k <= 4096; k++) {
      PetscReal b = (PetscReal)k / 4096, a = 1 - b;
      PetscReal v = a * y[i] + b * y[i + 1] + h * h / 6 * ((a * a * a - a) * M[i] + (b * b * b - b) * M[i + 1]);
      if (v > *ymax) *ymax = v, *smax = s[i] + b * h;
    }
  }
  PetscCall(PetscFree2(C, M));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PathTangent(const Metric *pm, PetscInt n, Vec *phi, PetscInt i, Vec tau)
{
  PetscInt  a = PetscMax(i - 1, 0), b = PetscMin(i + 1, n - 1);
  PetscReal norm = 0;

  PetscFunctionBeginUser;
  PetscCall(CheckImages(pm, n, phi));
  PetscCheck(i >= 0 && i < n, pm->comm, PETSC_ERR_ARG_OUTOFRANGE, "no image %" PetscInt_FMT " on a path of %" PetscInt_FMT, i, n);
  PetscCall(Distance(pm, phi[a], phi[b], tau, &norm));
  PetscCheck(norm > 0, pm->comm, PETSC_ERR_ARG_WRONG, "images %" PetscInt_FMT " and %" PetscInt_FMT " of the path coincide: no tangent at image %" PetscInt_FMT, a, b, i);
  PetscCall(VecScale(tau, 1 / norm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PathSplineSlopeWeights(PetscInt n, const PetscReal *s, PetscScalar *W)
{
  PetscReal *C;

  PetscFunctionBeginUser;
  PetscCheck(n >= 2, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "a spline needs at least 2 points, got %" PetscInt_FMT, n);
  PetscCall(CheckSegments(PETSC_COMM_SELF, n, s));
  PetscCall(PetscCalloc1(n * n, &C));
  PetscCall(SplineMoments(n, s, C));
  /* S' = (y_{c+1} - y_c)/h - h (2 M_c + M_{c+1})/6 at s_c, + h (M_c + 2 M_{c+1})/6 at s_{c+1}: each
   * knot read from the cell to its right, the last from the left */
  for (PetscInt i = 0; i < n; i++) {
    PetscInt     c = PetscMin(i, n - 2);
    PetscReal    h = s[c + 1] - s[c];
    PetscScalar *w = W + i * n;
    for (PetscInt k = 0; k < n; k++) w[k] = c == i ? -h / 6 * (2 * C[c * n + k] + C[(c + 1) * n + k]) : h / 6 * (C[c * n + k] + 2 * C[(c + 1) * n + k]);
    w[c] -= 1 / h, w[c + 1] += 1 / h;
  }
  PetscCall(PetscFree(C));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PathSplineTangent(const Metric *pm, PetscInt n, Vec *phi, const PetscScalar *w, Vec tau)
{
  PetscReal norm = 0;

  PetscFunctionBeginUser;
  PetscCall(CheckImages(pm, n, phi));
  PetscCall(Combine(n, w, phi, tau));
  PetscCall(pm->inner(pm->ctx, tau, tau, &norm));
  PetscCheck(norm > 0, pm->comm, PETSC_ERR_ARG_WRONG, "the spline through the path has no tangent there: its slope is zero");
  PetscCall(VecScale(tau, 1 / PetscSqrtReal(norm)));
  PetscFunctionReturn(PETSC_SUCCESS);
}
