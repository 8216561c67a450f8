/* Components by a flood fill of the mask phi > 0 gathered on rank 0 (a diagnostic of a run's final
 * state, in its summary: one byte per cell), with the mirror-image count of the declared planes. */
#include "model/topology.h"

PetscReal TopologyEuler(PetscReal EG_unit)
{
  return 4 * EG_unit;
}

/* The flood fill of the gathered mask, on rank 0 alone. */
static PetscErrorCode CountComponents(const Scene *s, Grid *g, const PetscScalar *f, PetscInt *ncomp)
{
  PetscInt N0 = g->N[0], N1 = g->N[1], N2 = g->N[2], n = N0 * N1 * N2, *label, *stack, total = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc2(n, &label, n, &stack));
  for (PetscInt c = 0; c < n; c++) label[c] = f[c] > 0 ? 0 : -1;
  for (PetscInt c0 = 0; c0 < n; c0++) {
    if (label[c0]) continue;
    PetscInt top = 0, touches[3] = {0, 0, 0};
    stack[top++] = c0, label[c0] = 1;
    while (top) {
      PetscInt c = stack[--top], i = c % N0, j = (c / N0) % N1, k = c / (N0 * N1);
      PetscInt idx[3] = {i, j, k}, stride[3] = {1, N0, N0 * N1};
      for (int d = 0; d < g->dim; d++) {
        if (!idx[d]) touches[d] = 1;
        if (idx[d] > 0 && !label[c - stride[d]]) label[c - stride[d]] = 1, stack[top++] = c - stride[d];
        if (idx[d] < g->N[d] - 1 && !label[c + stride[d]]) label[c + stride[d]] = 1, stack[top++] = c + stride[d];
      }
    }
    PetscInt count = 1;
    for (int d = 0; d < g->dim; d++)
      if (s->symmetry[d] && !touches[d]) count *= 2;
    total += count;
  }
  PetscCall(PetscFree2(label, stack));
  *ncomp = total;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode TopologyComponents(const Scene *s, Grid *g, Vec phi, PetscInt *ncomp)
{
  Vec         nat, all;
  VecScatter  sc;
  PetscMPIInt rank;
  PetscInt    total = 0;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(g->comm, &rank));
  PetscCall(DMDACreateNaturalVector(g->da, &nat));
  PetscCall(DMDAGlobalToNaturalBegin(g->da, phi, INSERT_VALUES, nat));
  PetscCall(DMDAGlobalToNaturalEnd(g->da, phi, INSERT_VALUES, nat));
  PetscCall(VecScatterCreateToZero(nat, &sc, &all));
  PetscCall(VecScatterBegin(sc, nat, all, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(sc, nat, all, INSERT_VALUES, SCATTER_FORWARD));
  if (!rank) {
    const PetscScalar *f;
    PetscCall(VecGetArrayRead(all, &f));
    /* a failure on rank 0 (memory) must not leave the others waiting at the broadcast */
    if (CountComponents(s, g, f, &total)) total = -1;
    PetscCall(VecRestoreArrayRead(all, &f));
  }
  PetscCallMPI(MPI_Bcast(&total, 1, MPIU_INT, 0, g->comm));
  PetscCheck(total >= 0, g->comm, PETSC_ERR_MEM, "the component count of phi > 0 failed on rank 0 (out of memory?)");
  *ncomp = total;
  PetscCall(VecScatterDestroy(&sc));
  PetscCall(VecDestroy(&all));
  PetscCall(VecDestroy(&nat));
  PetscFunctionReturn(PETSC_SUCCESS);
}
