/* Checks of the model's functional derivatives: <mu, eta> against the directional derivative of
 * the discrete energy (fourth-order differences in epsilon), on three grids, in r-z and 3D, with
 * and without m and k_G, for shapes cut by walls; the gap must shrink at the scheme's order.
 * usage: test_model gradient */
#include "functional_derivative.h"
#include "shapes.h"
#include "checks.h"
#include <string.h>

/* -da_processors_* of the command line, for the grids on PETSC_COMM_WORLD */
static PetscInt world_layout[3];

static CheckCount counts;
#define Check(...) CheckLine(&counts, __VA_ARGS__)

typedef struct {
  const char *name;
  PetscInt    dim;
  ShapeType   type;
  PetscReal   L[3], center[3], radius[2], length, m, kG;
  PetscBool   sym[3];
} Case;

/* A smooth mirror-even perturbation carried by the membrane: (1 - phi^2)^2 keeps it off the
 * bulk and off the centre of a shape, where the tanh of a distance has a kink of size
 * 2 exp(-sqrt 2 R) that would otherwise set a floor under the gap. */
static PetscErrorCode Perturbation(Grid *g, Vec phi, Vec eta)
{
  PetscScalar       *a;
  const PetscScalar *f;

  PetscFunctionBeginUser;
  PetscCall(VecGetArray(eta, &a));
  PetscCall(VecGetArrayRead(phi, &f));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscReal x[3] = {g->x[0][i], g->x[1][j], g->x[2][k]}, v = 1;
        for (int d = 0; d < g->dim; d++) v *= PetscCosReal(PETSC_PI * (d + 1) * x[d] / g->L[d]) + 0.3;
        PetscInt  n = i + g->xm[0] * (j + g->xm[1] * k);
        PetscReal b = 1 - f[n] * f[n];
        a[n]        = b * b * v;
      }
  PetscCall(VecRestoreArrayRead(phi, &f));
  PetscCall(VecRestoreArray(eta, &a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Relative gap |dE/de - <mu, eta>| / |<mu, eta>| at spacing h. */
static PetscErrorCode Gap(const Case *c, PetscReal h, PetscReal *gap)
{
  Scene       s;
  Grid        g;
  Diff        D;
  EnergyModel em;
  Derivatives dv;
  Energies    e, ep[4];
  Vec         phi, eta, tmp;
  PetscReal   mueta, eps = 1e-3, w[4] = {1, -8, 8, -1}, st[4] = {-2, -1, 1, 2};

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&s, sizeof s));
  s.geometry = c->dim == 2 ? GEOM_AXISYMMETRIC : GEOM_CARTESIAN;
  s.dim = c->dim, s.fd = FD_C4, s.kG = c->kG, s.m = c->m;
  s.quadrature = QUAD_CORRECTED;
  for (int d = 0; d < 3; d++) {
    s.domain[d] = d < c->dim ? c->L[d] : 1;
    s.cells[d]  = d < c->dim ? (PetscInt)(c->L[d] / h + 0.5) : 1;
    s.symmetry[d] = c->sym[d];
  }
  s.nshapes = 1;
  s.shapes[0].type = c->type, s.shapes[0].length = c->length, s.shapes[0].axis = c->dim == 2 ? 1 : 2;
  s.shapes[0].radius[0] = c->radius[0], s.shapes[0].radius[1] = c->radius[1];
  for (int d = 0; d < 3; d++) s.shapes[0].center[d] = c->center[d];
  PetscCall(GridCreate(PETSC_COMM_WORLD, s.dim, (PetscBool)(c->dim == 2), s.cells, s.domain, world_layout, &g));
  PetscCall(DiffCreate(&g, FD_C4, &D));
  PetscCall(EnergyModelCreate(&g, &D, &s, &em));
  PetscCall(DerivativesCreate(&em, &dv));
  PetscCall(DMCreateGlobalVector(g.da, &phi));
  PetscCall(VecDuplicate(phi, &eta));
  PetscCall(VecDuplicate(phi, &tmp));
  PetscCall(ShapesFillField(&s, &g, phi));
  PetscCall(Perturbation(&g, phi, eta));
  PetscCall(DerivativesEvaluate(&em, phi, &dv, &e));
  PetscCall(ModelInner(&em, dv.muE, eta, &mueta));
  PetscReal dE = 0;
  for (int q = 0; q < 4; q++) {
    PetscCall(VecWAXPY(tmp, st[q] * eps, eta, phi));
    PetscCall(EnergyEvaluate(&em, tmp, &ep[q]));
    dE += w[q] * ep[q].E;
  }
  dE /= 12 * eps;
  *gap = PetscAbsReal(dE - mueta) / PetscAbsReal(mueta);
  PetscCall(VecDestroy(&phi));
  PetscCall(VecDestroy(&eta));
  PetscCall(VecDestroy(&tmp));
  PetscCall(DerivativesDestroy(&dv));
  PetscCall(EnergyModelDestroy(&em));
  PetscCall(DiffDestroy(&D));
  PetscCall(GridDestroy(&g));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestGradient(void)
{
  /* fields smooth under mirroring: shapes centred on a wall, or 12 eps or more from it */
  const Case cases[] = {
    {"r-z torus on the wall z = 0, m = 0", 2, SHAPE_TORUS, {30, 20, 0}, {0, 0, 0}, {12, 6}, 0, 0, -1, {0, 1, 0}},
    {"r-z sphere on the axis and wall z, m = 0.1", 2, SHAPE_SPHERE, {20, 20, 0}, {0, 0, 0}, {8, 0}, 0, 0.1, -1, {0, 1, 0}},
    {"r-z sphere, k_G = 0, m = -0.05", 2, SHAPE_SPHERE, {20, 44, 0}, {0, 22, 0}, {8, 0}, 0, -0.05, 0, {0, 0, 0}},
    {"3D sphere in a corner, m = 0.1", 3, SHAPE_SPHERE, {20, 20, 20}, {0, 0, 0}, {8, 0}, 0, 0.1, -1, {1, 1, 1}},
    {"3D torus in a corner, m = 0", 3, SHAPE_TORUS, {24, 24, 16}, {0, 0, 0}, {8, 4}, 0, 0, -1, {1, 1, 1}},
    {"3D sphere off the walls, k_G = -0.5", 3, SHAPE_SPHERE, {20, 20, 30}, {0, 0, 15}, {8, 0}, 0, 0, -0.5, {1, 1, 0}},
  };

  PetscFunctionBeginUser;
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    PetscReal gap[3];
    for (int r = 0; r < 3; r++) PetscCall(Gap(&cases[c], 0.5 / (1 << r), &gap[r]));
    PetscReal p1 = PetscLog2Real(gap[0] / gap[1]), p2 = PetscLog2Real(gap[1] / gap[2]);
    Check((PetscBool)(PetscMin(p1, p2) >= 3.8 && gap[2] < 1e-4), "gradient %-44s gap |dE - <mu,eta>| / |<mu,eta>| = %.2e %.2e %.2e at h = 1/2, 1/4, 1/8, orders %.2f %.2f (need >= 3.8, last < 1e-4)", cases[c].name, (double)gap[0], (double)gap[1], (double)gap[2], (double)p1, (double)p2);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

int main(int argc, char **argv)
{
  const char *what = argc > 1 ? argv[1] : "";

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(GridLayoutFromOptions(world_layout));
  if (!strcmp(what, "gradient")) PetscCall(TestGradient());
  else SETERRQ(PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG, "usage: test_model gradient");
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%d passed, %d failed\n", counts.passed, counts.failed));
  PetscCall(PetscFinalize());
  return counts.failed ? 1 : 0;
}
