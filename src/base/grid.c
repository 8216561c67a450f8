/* Grid and halos: the rank layout (at least GRID_MIN_CELLS_PER_RANK cells per rank and
 * direction, chosen to minimise the cut), the line communicators the compact solves need, and
 * the mirror-wall ghost fill (DM_BOUNDARY_GHOSTED plus our parity rule, not DM_BOUNDARY_MIRROR,
 * which mirrors about a grid point and is buggy in 3D in PETSc 3.18). */
#include "base/grid.h"

PetscErrorCode GridLayoutFromOptions(PetscInt layout[3])
{
  const char *keys[3] = {"-da_processors_x", "-da_processors_y", "-da_processors_z"};

  PetscFunctionBeginUser;
  for (int d = 0; d < 3; d++) {
    layout[d] = 0;
    PetscCall(PetscOptionsGetInt(NULL, NULL, keys[d], &layout[d], NULL));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The factorization of the rank count that cuts the fewest faces, honouring a given layout. */
static PetscErrorCode ChooseLayout(MPI_Comm comm, PetscInt dim, const PetscInt N[3], const PetscInt layout[3], PetscMPIInt P[3])
{
  PetscMPIInt size;
  PetscInt    force[3] = {0, 0, 0};
  double      best     = -1;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  /* a forced layout is for the distributed grid; one-rank grids (tests, references) ignore it */
  if (size > 1 && layout)
    for (int d = 0; d < dim; d++) force[d] = layout[d];
  P[0] = P[1] = P[2] = 1;
  for (PetscMPIInt p0 = 1; p0 <= size; p0++) {
    if (size % p0) continue;
    for (PetscMPIInt p1 = 1; p1 <= size / p0; p1++) {
      if ((size / p0) % p1) continue;
      PetscMPIInt p[3] = {p0, p1, size / (p0 * p1)};
      if (dim == 2 && p[2] != 1) continue;
      PetscBool ok   = PETSC_TRUE;
      double    cost = 0;
      for (int d = 0; d < dim; d++) {
        if (N[d] / p[d] < GRID_MIN_CELLS_PER_RANK || (force[d] && force[d] != p[d])) ok = PETSC_FALSE;
        double cross = 1;
        for (int e = 0; e < dim; e++)
          if (e != d) cross *= (double)N[e];
        cost += (p[d] - 1) * cross;
      }
      if (ok && (best < 0 || cost < best)) {
        best = cost;
        for (int d = 0; d < 3; d++) P[d] = p[d];
      }
    }
  }
  PetscCheck(best >= 0, comm, PETSC_ERR_USER_INPUT, "-cells: a %" PetscInt_FMT " x %" PetscInt_FMT "%s grid is too small for %d ranks (each rank needs at least %d cells along every direction)", N[0], N[1], dim == 3 ? " x ..." : "", size, GRID_MIN_CELLS_PER_RANK);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode GridCheckLayout(MPI_Comm comm, PetscInt dim, const PetscInt N[3], const PetscInt layout[3])
{
  PetscMPIInt P[3];

  PetscFunctionBeginUser;
  PetscCall(ChooseLayout(comm, dim, N, layout, P));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode GridCreate(MPI_Comm comm, PetscInt dim, PetscBool axisymmetric, const PetscInt N[3], const PetscReal L[3], const PetscInt layout[3], Grid *g)
{
  const PetscInt *l[3] = {NULL, NULL, NULL};
  PetscMPIInt     rank;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(g, sizeof *g));
  g->comm         = comm;
  g->dim          = dim;
  g->axisymmetric = axisymmetric;
  for (int d = 0; d < 3; d++) {
    g->N[d] = d < dim ? N[d] : 1;
    g->L[d] = d < dim ? L[d] : 1;
    g->h[d] = g->L[d] / g->N[d];
  }
  PetscCall(ChooseLayout(comm, dim, g->N, layout, g->P));
  if (dim == 2) PetscCall(DMDACreate2d(comm, DM_BOUNDARY_GHOSTED, DM_BOUNDARY_GHOSTED, DMDA_STENCIL_STAR, g->N[0], g->N[1], g->P[0], g->P[1], 1, 1, NULL, NULL, &g->da));
  else PetscCall(DMDACreate3d(comm, DM_BOUNDARY_GHOSTED, DM_BOUNDARY_GHOSTED, DM_BOUNDARY_GHOSTED, DMDA_STENCIL_STAR, g->N[0], g->N[1], g->N[2], g->P[0], g->P[1], g->P[2], 1, 1, NULL, NULL, NULL, &g->da));
  PetscCall(DMSetUp(g->da));
  PetscCall(DMDAGetCorners(g->da, &g->xs[0], &g->xs[1], &g->xs[2], &g->xm[0], &g->xm[1], &g->xm[2]));
  PetscCall(DMDAGetGhostCorners(g->da, &g->gxs[0], &g->gxs[1], &g->gxs[2], &g->gxm[0], &g->gxm[1], &g->gxm[2]));
  if (dim == 2) {
    g->xs[2] = g->gxs[2] = 0;
    g->xm[2] = g->gxm[2] = 1;
  }
  PetscCall(DMDAGetOwnershipRanges(g->da, &l[0], &l[1], &l[2]));
  g->nlocal = g->xm[0] * g->xm[1] * g->xm[2];
  for (int d = 0; d < 3; d++) {
    PetscCall(PetscMalloc1(g->P[d] + 1, &g->start[d]));
    g->start[d][0] = 0;
    for (PetscMPIInt p = 0; p < g->P[d]; p++) g->start[d][p + 1] = g->start[d][p] + (l[d] ? l[d][p] : 1);
    g->coord[d] = 0;
    for (PetscMPIInt p = 0; p < g->P[d]; p++)
      if (g->start[d][p] == g->xs[d]) g->coord[d] = p;
    PetscCall(PetscMalloc1(g->xm[d], &g->x[d]));
    for (PetscInt i = 0; i < g->xm[d]; i++) g->x[d][i] = (g->xs[d] + i + 0.5) * g->h[d];
  }
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  for (int d = 0; d < 3; d++) {
    int a = (d + 1) % 3, b = (d + 2) % 3;
    PetscCallMPI(MPI_Comm_split(comm, (int)(g->coord[a] + g->P[a] * g->coord[b]), (int)g->coord[d], &g->line[d]));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode GridDestroy(Grid *g)
{
  PetscFunctionBeginUser;
  for (int d = 0; d < 3; d++) {
    PetscCall(PetscFree(g->start[d]));
    PetscCall(PetscFree(g->x[d]));
    if (g->line[d] && g->line[d] != MPI_COMM_NULL) PetscCallMPI(MPI_Comm_free(&g->line[d])); /* zeroed: never made */
  }
  PetscCall(DMDestroy(&g->da));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode GridGlobalToLocal(Grid *g, Vec global, const PetscInt par[3], Vec local)
{
  PetscScalar *a;
  const PetscInt gs[3] = {1, g->gxm[0], g->gxm[0] * g->gxm[1]}; /* ghosted strides */

  PetscFunctionBeginUser;
  PetscCall(DMGlobalToLocalBegin(g->da, global, INSERT_VALUES, local));
  PetscCall(DMGlobalToLocalEnd(g->da, global, INSERT_VALUES, local));
  PetscCall(VecGetArray(local, &a));
  for (int d = 0; d < g->dim; d++) {
    int            e = (d + 1) % 3, f = (d + 2) % 3;
    const PetscInt o[3] = {g->xs[0] - g->gxs[0], g->xs[1] - g->gxs[1], g->xs[2] - g->gxs[2]};
    for (int side = 0; side < 2; side++) {
      PetscBool wall = side ? (PetscBool)(g->xs[d] + g->xm[d] == g->N[d]) : (PetscBool)(g->xs[d] == 0);
      if (!wall) continue;
      /* ghost at owned index -1 mirrors 0; ghost at xm mirrors xm - 1 */
      PetscInt ig = side ? g->xm[d] : -1, ii = side ? g->xm[d] - 1 : 0;
      for (PetscInt q = 0; q < g->xm[f]; q++)
        for (PetscInt p = 0; p < g->xm[e]; p++) {
          PetscInt base = (o[e] + p) * gs[e] + (o[f] + q) * gs[f] + o[d] * gs[d];
          a[base + ig * gs[d]] = par[d] * a[base + ii * gs[d]];
        }
    }
  }
  PetscCall(VecRestoreArray(local, &a));
  PetscFunctionReturn(PETSC_SUCCESS);
}
