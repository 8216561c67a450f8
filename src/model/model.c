/* The model's set-up chain: grid, differences, skip-bulk, energy model; torn down in reverse. */
#include "model/model.h"

static PetscErrorCode OnGrid(Grid *g, const Scene *s, Model *m)
{
  PetscFunctionBeginUser;
  PetscCall(DiffCreate(g, s->fd, &m->D));
  PetscCall(DiffSetSkipBulk(&m->D, s->skip_bulk));
  PetscCall(EnergyModelCreate(g, &m->D, s, &m->em));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ModelCreate(MPI_Comm comm, const Scene *s, Model *m)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(m, sizeof *m));
  PetscCall(GridCreate(comm, s->dim, (PetscBool)(s->geometry == GEOM_AXISYMMETRIC), s->cells, s->domain, s->layout, &m->g));
  m->own_grid = PETSC_TRUE;
  PetscCall(OnGrid(&m->g, s, m));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ModelCreateOnGrid(Grid *g, const Scene *s, Model *m)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(m, sizeof *m));
  PetscCall(OnGrid(g, s, m));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ModelDestroy(Model *m)
{
  PetscFunctionBeginUser;
  PetscCall(EnergyModelDestroy(&m->em));
  PetscCall(DiffDestroy(&m->D));
  if (m->own_grid) PetscCall(GridDestroy(&m->g));
  m->own_grid = PETSC_FALSE;
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Inner(void *ctx, Vec a, Vec b, PetscReal *ab)
{
  return ModelInner((EnergyModel *)ctx, a, b, ab);
}

Metric ModelMetric(EnergyModel *em)
{
  return (Metric){Inner, em, em->grid->comm, em->grid->nlocal};
}
