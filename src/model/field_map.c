/* A field carried to another grid by a scaling about the origin, through its signed distance
 * (the tanh profile redrawn at width eps) or as values. */
#include "model/field_map.h"

/* |phi| of the bulk; its atanh (14) is far beyond the profile's reach */
#define MAP_CLIP (1 - 1e-12)

/* The source in natural order (x fastest) on every rank. */
static PetscErrorCode GatherNatural(Grid *g, Vec src, Vec *all)
{
  Vec        nat;
  VecScatter sc;

  PetscFunctionBeginUser;
  PetscCall(DMDACreateNaturalVector(g->da, &nat));
  PetscCall(DMDAGlobalToNaturalBegin(g->da, src, INSERT_VALUES, nat));
  PetscCall(DMDAGlobalToNaturalEnd(g->da, src, INSERT_VALUES, nat));
  PetscCall(VecScatterCreateToAll(nat, &sc, all));
  PetscCall(VecScatterBegin(sc, nat, *all, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(sc, nat, *all, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterDestroy(&sc));
  PetscCall(VecDestroy(&nat));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The cell below x along direction d and the weight of the one above, constant beyond the
 * outermost centres. */
static void Locate(const Grid *g, int d, PetscReal x, PetscInt *i0, PetscReal *w)
{
  PetscReal t = x / g->h[d] - 0.5;

  if (g->N[d] == 1) {
    *i0 = 0, *w = 0;
    return;
  }
  t   = PetscMin(PetscMax(t, 0), (PetscReal)(g->N[d] - 1));
  *i0 = PetscMin((PetscInt)t, g->N[d] - 2);
  *w  = t - (PetscReal)*i0;
}

PetscErrorCode FieldMapScaled(Grid *from, Vec src, PetscReal s, Grid *to, PetscBool profile, Vec dst)
{
  Vec                all;
  const PetscScalar *a;
  PetscScalar       *o;
  const PetscInt     N0 = from->N[0], N1 = from->N[1];

  PetscFunctionBeginUser;
  PetscCheck(s > 0 && from->dim == to->dim && from->axisymmetric == to->axisymmetric, to->comm, PETSC_ERR_ARG_WRONG, "FieldMapScaled: a positive scale between grids of one geometry");
  PetscCall(GatherNatural(from, src, &all));
  PetscCall(VecGetArrayRead(all, &a));
  PetscCall(VecGetArray(dst, &o));
  for (PetscInt k = 0, c = 0; k < to->xm[2]; k++)
    for (PetscInt j = 0; j < to->xm[1]; j++)
      for (PetscInt i = 0; i < to->xm[0]; i++, c++) {
        PetscReal x[3] = {to->x[0][i], to->x[1][j], to->dim == 3 ? to->x[2][k] : 0}, w[3], v = 0;
        PetscInt  i0[3];
        for (int d = 0; d < 3; d++) Locate(from, d, x[d] / s, &i0[d], &w[d]);
        for (int corner = 0; corner < 8; corner++) {
          PetscInt  ii[3];
          PetscReal wt = 1;
          for (int d = 0; d < 3; d++) {
            int up = (corner >> d) & 1;
            if (up && from->N[d] == 1) wt = 0;
            ii[d] = i0[d] + up, wt *= up ? w[d] : 1 - w[d];
          }
          if (wt == 0) continue;
          PetscReal f = a[(ii[2] * N1 + ii[1]) * N0 + ii[0]];
          v += wt * (profile ? PETSC_SQRT2 * PetscAtanhReal(PetscMax(-MAP_CLIP, PetscMin(MAP_CLIP, f))) : f);
        }
        o[c] = profile ? PetscTanhReal(s * v / PETSC_SQRT2) : v;
      }
  PetscCall(VecRestoreArray(dst, &o));
  PetscCall(VecRestoreArrayRead(all, &a));
  PetscCall(VecDestroy(&all));
  PetscFunctionReturn(PETSC_SUCCESS);
}
