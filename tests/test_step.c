/* Checks of the step's parts and of the state a run writes: the constraint projection converges
 * to its round-off tolerance and reports a target it cannot reach (taking its best iterate); a
 * field file's state attributes of every type come back bit for bit,
 * with every dataset; text files are whole or absent.
 * The string's step (StepTake, STEP_NORMAL) projects the residual normal to a tangent before it
 * preconditions.
 * usage: test_step projection | state | normal   (either on 1 or 2 ranks) */
#include "step/step.h"
#include "step/flow.h"
#include "model/shapes.h"
#include "model/field_io.h"
#include "base/text_file.h"
#include "model/model.h"
#include "checks.h"
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* -da_processors_* of the command line, for the grids on PETSC_COMM_WORLD */
static PetscInt world_layout[3];

static CheckCount counts;
#define Check(...) CheckLine(&counts, __VA_ARGS__)

typedef struct {
  Scene       s;
  Model        m;
  StepContext ctx;
  Image       im;
} Setup;

/* A sphere R = 10 on the axis and the z = 0 plane (r-z, h = 1/2), or its 3D octant (h = 1); with
 * free, no symmetry plane along z (the last direction), the box twice as long there and the
 * sphere at its middle. */
static PetscErrorCode SetupCreateAt(PetscInt dim, const StepMethod *kind, PetscBool free, Setup *u)
{
  StepOptions so = {kind, 1.0, 1, 1.5, PETSC_FALSE, SOLVER_PFMG, 1e-8, 1e-6, 0, {0}};
  Scene      *s  = &u->s;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(u, sizeof *u));
  s->geometry = dim == 2 ? GEOM_AXISYMMETRIC : GEOM_CARTESIAN;
  s->dim = dim, s->fd = FD_C4, s->kG = -1, s->m = -0.05, s->quadrature = QUAD_CORRECTED;
  for (int d = 0; d < 3; d++) {
    s->domain[d]   = d < dim ? 16 : 1;
    s->cells[d]    = d < dim ? (dim == 2 ? 32 : 16) : 1;
    s->symmetry[d] = (PetscBool)(dim == 3 || d == 1);
  }
  s->nshapes = 1, s->shapes[0].type = SHAPE_SPHERE, s->shapes[0].radius[0] = 10;
  if (free) {
    s->symmetry[dim - 1] = PETSC_FALSE, s->domain[dim - 1] *= 2, s->cells[dim - 1] *= 2;
    s->shapes[0].center[dim - 1] = s->domain[dim - 1] / 2;
  }
  for (int d = 0; d < 3; d++) s->layout[d] = world_layout[d];
  PetscCall(ModelCreate(PETSC_COMM_WORLD, s, &u->m));
  PetscCall(StepContextCreate(&u->m.em, &so, "test", &u->ctx));
  PetscCall(ImageCreate(u->ctx.R, 0, &u->im));
  PetscCall(ShapesFillField(s, &u->m.g, u->im.phi));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode SetupCreate(PetscInt dim, const StepMethod *kind, Setup *u)
{
  PetscFunctionBeginUser;
  PetscCall(SetupCreateAt(dim, kind, PETSC_FALSE, u));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode SetupDestroy(Setup *u)
{
  PetscFunctionBeginUser;
  PetscCall(ImageDestroy(&u->im));
  PetscCall(StepContextDestroy(&u->ctx));
  PetscCall(ModelDestroy(&u->m));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Targets a relative (dA, dV) off the field's own: one projected step must land on them to the
 * projection's tolerance. */
static PetscErrorCode ProjectionLands(PetscInt dim, const StepMethod *kind, PetscReal dA, PetscReal dV)
{
  Setup     u;
  Energies  e;
  PetscReal tol;

  PetscFunctionBeginUser;
  PetscCall(SetupCreate(dim, kind, &u));
  PetscCall(EnergyEvaluate(&u.m.em, u.im.phi, &e));
  u.im.con = (Constraints){.method = CONSTRAINT_PROJECTION, .area = PETSC_TRUE, .volume = PETSC_TRUE, .A0 = e.A * (1 + dA), .V0 = e.V * (1 + dV), .started = PETSC_FALSE};
  PetscCall(StepTake(&u.ctx, &u.im, &(StepAsk){.role = STEP_FREE}));
  PetscCall(EnergyEvaluate(&u.m.em, u.im.phi, &e));
  tol = ConstraintsProjectTolerance((PetscInt64)u.m.g.N[0] * u.m.g.N[1] * u.m.g.N[2]);
  PetscReal eA = PetscAbsReal(e.A / u.im.con.A0 - 1), eV = PetscAbsReal(e.V / u.im.con.V0 - 1);
  Check((PetscBool)(eA <= tol && eV <= tol), "projection %s %s, targets off by %.0e (A), %.0e (V): after one step |A/A0 - 1| = %.1e, |V/V0 - 1| = %.1e (need <= %.1e, 8 sqrt(N) eps)", dim == 2 ? "r-z" : "3D", kind->name, (double)dA, (double)dV, (double)eA, (double)eV, (double)tol);
  PetscCall(SetupDestroy(&u));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* An area a tenth of the field's cannot be reached by adding multiples of the area correction
 * (A along it is a parabola with a positive minimum): the projection must not pretend. It takes
 * the best of its iterates, reports that iterate's constraint error, and leaves phi and the
 * multipliers consistent with it; the volume, linear, is still met. */
/* A held centroid along z: dG/dphi = (z - c)/2 is G's exact derivative (G is linear in phi), and
 * one projected step from a target 0.05 eps off (A and V off too) lands on all three targets. */
static PetscErrorCode CentroidLands(PetscInt dim, const StepMethod *kind)
{
  Setup             u;
  Energies          e, e1;
  ConstraintOptions o = {.method = CONSTRAINT_PROJECTION, .centroid = PETSC_TRUE};
  PetscReal         tol, gr, t = 1e-3, eta;
  Vec               dir;
  PetscInt          z = CON_CENTROID + dim - 1;

  PetscFunctionBeginUser;
  PetscCall(SetupCreateAt(dim, kind, PETSC_TRUE, &u));
  PetscCall(StepEvaluate(&u.ctx, &u.im));
  e = u.im.e;
  u.im.con = (Constraints){.method = CONSTRAINT_PROJECTION, .area = PETSC_TRUE, .volume = PETSC_TRUE, .A0 = e.A * (1 + 1e-3), .V0 = e.V * (1 - 2e-3)};
  PetscCall(ConstraintsSetCentroid(PETSC_COMM_WORLD, &u.im.con, &o, &u.s, &e));
  Check((PetscBool)(u.im.con.centroid[dim - 1] && !u.im.con.centroid[0] && PetscAbsReal(u.im.con.c0[dim - 1] - u.s.shapes[0].center[dim - 1]) < 1e-9), "centroid %s: held along z only, at the sphere's centre (%.12g, drawn at %g)", dim == 2 ? "r-z" : "3D", (double)u.im.con.c0[dim - 1], (double)u.s.shapes[0].center[dim - 1]);
  /* the derivative along a direction that is not odd about the centre */
  PetscCall(VecDuplicate(u.im.phi, &dir));
  PetscCall(ConstraintsGradient(&u.im.con, &u.m.em, &u.ctx.dv, z, dir));
  PetscCall(VecShift(dir, 0.3));
  PetscCall(ConstraintsGradient(&u.im.con, &u.m.em, &u.ctx.dv, z, u.ctx.work));
  PetscCall(ModelInner(&u.m.em, u.ctx.work, dir, &gr));
  PetscCall(VecAXPY(u.im.phi, t, dir));
  PetscCall(EnergyEvaluate(&u.m.em, u.im.phi, &e1));
  PetscCall(VecAXPY(u.im.phi, -t, dir));
  eta = PetscAbsReal((ConstraintsError(&u.im.con, &e1, z) - ConstraintsError(&u.im.con, &e, z)) / t - gr) / PetscAbsReal(gr);
  Check((PetscBool)(eta < 1e-8), "centroid %s: <dG/dphi, v> against G's difference along v: relative gap %.1e (need < 1e-8: G is linear)", dim == 2 ? "r-z" : "3D", (double)eta);
  PetscCall(VecDestroy(&dir));
  u.im.con.c0[dim - 1] += 0.05;
  PetscCall(StepTake(&u.ctx, &u.im, &(StepAsk){.role = STEP_FREE}));
  PetscCall(EnergyEvaluate(&u.m.em, u.im.phi, &e1));
  tol = ConstraintsProjectTolerance((PetscInt64)u.m.g.N[0] * u.m.g.N[1] * u.m.g.N[2]);
  PetscReal eA = PetscAbsReal(e1.A / u.im.con.A0 - 1), eV = PetscAbsReal(e1.V / u.im.con.V0 - 1), eG = PetscAbsReal(ConstraintsError(&u.im.con, &e1, z) / ConstraintsScale(&u.im.con, z));
  PetscReal moved = e1.X[dim - 1] / e1.V - e.X[dim - 1] / e.V;
  Check((PetscBool)(eA <= tol && eV <= tol && eG <= tol && u.im.miss == 0 && PetscAbsReal(moved - 0.05) < 1e-9), "centroid %s %s: one step to a target 0.05 eps off moves the centroid %.12f; |A/A0 - 1| = %.1e, |V/V0 - 1| = %.1e, |G|/V0^(4/3) = %.1e (need <= %.1e)", dim == 2 ? "r-z" : "3D", kind->name, (double)moved, (double)eA, (double)eV, (double)eG, (double)tol);
  PetscCall(SetupDestroy(&u));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ProjectionMisses(PetscInt dim)
{
  Setup     u;
  Energies  e;
  PetscReal A1, V1;

  PetscFunctionBeginUser;
  PetscCall(SetupCreate(dim, &StepStabilized, &u));
  PetscCall(EnergyEvaluate(&u.m.em, u.im.phi, &e));
  u.im.con = (Constraints){.method = CONSTRAINT_PROJECTION, .area = PETSC_TRUE, .volume = PETSC_TRUE, .A0 = 0.1 * e.A, .V0 = e.V, .started = PETSC_TRUE};
  PetscCall(StepTake(&u.ctx, &u.im, &(StepAsk){.role = STEP_FREE}));
  PetscCall(EnergyAreaVolume(&u.m.em, u.im.phi, &A1, &V1, NULL));
  PetscReal eA = PetscAbsReal(A1 / u.im.con.A0 - 1), eV = PetscAbsReal(V1 / u.im.con.V0 - 1);
  /* the volume is traded against the unreachable area by the merit the backtracking minimises
   * (measured 4e-5 to 6e-5), so it is not at round-off; the area must have improved on the 9 of
   * the field the step started from */
  Check((PetscBool)(u.im.miss > 0.5 && PetscAbsReal(eA - u.im.miss) <= 1e-12 && eA < 9 && eV <= 1e-3 && u.im.con.gamma != 0),
        "projection %s, an area target of A/10: miss %.4f reported (need > 0.5: out of reach), the field's |A/A0 - 1| = %.4f (need = miss, < 9 where it started), |V/V0 - 1| = %.1e (need <= 1e-3), gamma moved to %.3g", dim == 2 ? "r-z" : "3D", (double)u.im.miss, (double)eA, (double)eV,
        (double)u.im.con.gamma);
  PetscCall(SetupDestroy(&u));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* tau: a smooth unit field carried by the membrane (not a multiple of the residual). */
static PetscErrorCode SmoothTangent(Setup *u, Vec tau)
{
  PetscScalar       *a;
  const PetscScalar *f;
  Grid              *g = &u->m.g;
  PetscReal          nn;

  PetscFunctionBeginUser;
  PetscCall(VecGetArray(tau, &a));
  PetscCall(VecGetArrayRead(u->im.phi, &f));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt  n = i + g->xm[0] * (j + g->xm[1] * k);
        PetscReal b = 1 - f[n] * f[n];
        a[n]        = b * b * (PetscCosReal(PETSC_PI * g->x[1][j] / g->L[1]) + 0.4);
      }
  PetscCall(VecRestoreArrayRead(u->im.phi, &f));
  PetscCall(VecRestoreArray(tau, &a));
  PetscCall(ModelInner(&u->m.em, tau, tau, &nn));
  PetscCall(VecScale(tau, 1 / PetscSqrtReal(nn)));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The string's step projects first and preconditions after: P delta = -dt M (R - <R, tau> tau), so
 * <P delta, tau> = 0 (P is symmetric in the model's inner product with the midpoint rule), where
 * the plain step's is of the order of |P delta|; a tangent along the residual leaves the field as
 * it is. */
static PetscErrorCode NormalStep(PetscInt dim)
{
  Setup     u;
  Vec       tau, before, Pd;
  PetscReal pt, pn, rr, moved;

  PetscFunctionBeginUser;
  StepOptions so = {&StepStabilized, 1.0, 1, 1.5, PETSC_FALSE, SOLVER_PFMG, 1e-13, 1e-6, 0, {0}}; /* P^{-1} to round-off */

  PetscCall(SetupCreate(dim, &StepStabilized, &u));
  u.s.quadrature = QUAD_MIDPOINT;
  PetscCall(StepContextDestroy(&u.ctx));
  PetscCall(EnergyModelDestroy(&u.m.em));
  PetscCall(EnergyModelCreate(&u.m.g, &u.m.D, &u.s, &u.m.em));
  PetscCall(StepContextCreate(&u.m.em, &so, "test", &u.ctx));
  PetscCall(VecDuplicate(u.im.phi, &tau));
  PetscCall(VecDuplicate(u.im.phi, &before));
  PetscCall(VecDuplicate(u.im.phi, &Pd));
  PetscCall(SmoothTangent(&u, tau));
  for (int normal = 0; normal < 2; normal++) {
    PetscCall(ShapesFillField(&u.s, &u.m.g, u.im.phi));
    PetscCall(VecCopy(u.im.phi, before));
    if (normal) PetscCall(StepTake(&u.ctx, &u.im, &(StepAsk){.role = STEP_NORMAL, .tau = tau}));
    else PetscCall(StepTake(&u.ctx, &u.im, &(StepAsk){.role = STEP_FREE}));
    PetscCall(VecAYPX(before, -1.0, u.im.phi)); /* delta */
    PetscCall(HelmholtzApply(&u.ctx.H, before, Pd));
    PetscCall(HelmholtzApply(&u.ctx.H, Pd, Pd));
    PetscCall(ModelInner(&u.m.em, Pd, tau, &pt));
    PetscCall(ModelInner(&u.m.em, Pd, Pd, &pn));
    pt /= PetscSqrtReal(pn);
    if (normal) Check((PetscBool)(PetscAbsReal(pt) < 1e-12), "normal step %s: <P delta, tau> / |P delta| = %.1e (need < 1e-12; the plain step's is above)", dim == 2 ? "r-z" : "3D", (double)pt);
    else Check((PetscBool)(PetscAbsReal(pt) > 1e-3), "plain step %s: <P delta, tau> / |P delta| = %.2e (need > 1e-3: the test can tell)", dim == 2 ? "r-z" : "3D", (double)pt);
  }
  /* a tangent along the residual itself: nothing is left to move */
  PetscCall(ShapesFillField(&u.s, &u.m.g, u.im.phi));
  PetscCall(StepMeasure(&u.ctx, &u.im));
  PetscCall(ConstraintsResidual(&u.im.con, &u.m.em, &u.im.e, &u.ctx.dv, tau));
  PetscCall(ModelInner(&u.m.em, tau, tau, &rr));
  PetscCall(VecScale(tau, 1 / PetscSqrtReal(rr)));
  PetscCall(VecCopy(u.im.phi, before));
  PetscCall(StepTake(&u.ctx, &u.im, &(StepAsk){.role = STEP_NORMAL, .tau = tau}));
  PetscCall(VecAXPY(before, -1.0, u.im.phi));
  PetscCall(VecNorm(before, NORM_INFINITY, &moved));
  Check((PetscBool)(moved < 1e-14 && u.im.resnorm < 1e-12 * PetscSqrtReal(rr)), "normal step %s with tau along the residual: phi moved by %.1e (need < 1e-14), normal residual %.1e of the full one (need < 1e-12)", dim == 2 ? "r-z" : "3D", (double)moved, (double)(u.im.resnorm / PetscSqrtReal(rr)));
  /* with exact constraints the directions the multipliers move along are normal too, and A and
   * V still land on their targets */
  Energies  e;
  PetscReal A1, V1, tol = ConstraintsProjectTolerance((PetscInt64)u.m.g.N[0] * u.m.g.N[1] * u.m.g.N[2]);
  PetscCall(ShapesFillField(&u.s, &u.m.g, u.im.phi));
  PetscCall(SmoothTangent(&u, tau));
  PetscCall(EnergyEvaluate(&u.m.em, u.im.phi, &e));
  u.im.con = (Constraints){.method = CONSTRAINT_PROJECTION, .area = PETSC_TRUE, .volume = PETSC_TRUE, .A0 = e.A * (1 + 1e-3), .V0 = e.V * (1 - 2e-3), .started = PETSC_FALSE};
  PetscCall(StepTake(&u.ctx, &u.im, &(StepAsk){.role = STEP_NORMAL, .tau = tau}));
  PetscCall(EnergyAreaVolume(&u.m.em, u.im.phi, &A1, &V1, NULL));
  PetscReal eA = PetscAbsReal(A1 / u.im.con.A0 - 1), eV = PetscAbsReal(V1 / u.im.con.V0 - 1);
  Check((PetscBool)(eA <= tol && eV <= tol && u.im.miss == 0), "normal step %s with exact constraints: |A/A0 - 1| = %.1e, |V/V0 - 1| = %.1e (need <= %.1e)", dim == 2 ? "r-z" : "3D", (double)eA, (double)eV, (double)tol);
  PetscCall(VecDestroy(&tau));
  PetscCall(VecDestroy(&before));
  PetscCall(VecDestroy(&Pd));
  PetscCall(SetupDestroy(&u));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestNormal(void)
{
  PetscFunctionBeginUser;
  for (PetscInt dim = 2; dim <= 3; dim++) PetscCall(NormalStep(dim));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestProjection(void)
{
  PetscFunctionBeginUser;
  for (PetscInt dim = 2; dim <= 3; dim++) {
    PetscCall(ProjectionLands(dim, &StepStabilized, 1e-3, -2e-3));
    PetscCall(ProjectionLands(dim, &StepLinearized, -5e-3, 1e-2));
    PetscCall(ProjectionMisses(dim));
    PetscCall(CentroidLands(dim, &StepStabilized));
    PetscCall(CentroidLands(dim, &StepLinearized));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A table of every attribute type, with values a careless conversion would change. */
typedef struct {
  PetscReal third, tiny, big, neg;
  PetscInt  step, count;
  PetscBool on, off;
} State;

static void StateTable(State *x, StateAttrs *t)
{
  t->n = 0;
  StateAttrsReal(t, "third", &x->third);
  StateAttrsReal(t, "tiny", &x->tiny);
  StateAttrsReal(t, "big", &x->big);
  StateAttrsReal(t, "neg", &x->neg);
  StateAttrsInt(t, "step", &x->step);
  StateAttrsInt(t, "count", &x->count);
  StateAttrsBool(t, "on", &x->on);
  StateAttrsBool(t, "off", &x->off);
}

/* Two datasets with their own state written together come back bit for bit. */
static PetscErrorCode StateRoundTrip(PetscInt dim, const char *dir)
{
  Setup      u;
  State      a[2] = {{1.0 / 3, 4.9e-324, 1.7e308, -2.5e-17, 123456789, 1 << 30, PETSC_TRUE, PETSC_FALSE}, {0.1, -1e-300, 6.02e23, -0.0, 0, 7, PETSC_FALSE, PETSC_TRUE}}, b[2];
  StateAttrs ta[2], tb[2];
  Vec        second, back;
  char       path[PETSC_MAX_PATH_LEN];
  PetscReal  d0, d1;

  PetscFunctionBeginUser;
  PetscCall(SetupCreate(dim, &StepStabilized, &u));
  PetscCall(VecDuplicate(u.im.phi, &second));
  PetscCall(VecDuplicate(u.im.phi, &back));
  PetscCall(VecCopy(u.im.phi, second));
  PetscCall(VecScale(second, -0.7));
  PetscCall(VecShift(second, 1.0 / 3));
  PetscCall(PetscMemzero(b, sizeof b));
  for (int i = 0; i < 2; i++) StateTable(&a[i], &ta[i]), StateTable(&b[i], &tb[i]);
  FieldData f[2] = {{u.im.phi, "phi", &ta[0]}, {second, "image_001", &ta[1]}};
  PetscCall(PetscSNPrintf(path, sizeof path, "%s/state_%dd.h5", dir, (int)dim));
  PetscCall(FieldWrite(&u.s, &u.m.g, path, 2, f));
  PetscCall(FieldCheck(PETSC_COMM_WORLD, &u.s, "-restart", path, "image_001"));
  PetscCall(FieldReadState(&u.m.g, "-restart", path, "phi", &tb[0]));
  PetscCall(FieldReadState(&u.m.g, "-restart", path, "image_001", &tb[1]));
  PetscCall(FieldRead(&u.m.g, path, "phi", back));
  PetscCall(VecAXPY(back, -1.0, u.im.phi));
  PetscCall(VecNorm(back, NORM_INFINITY, &d0));
  PetscCall(FieldRead(&u.m.g, path, "image_001", back));
  PetscCall(VecAXPY(back, -1.0, second));
  PetscCall(VecNorm(back, NORM_INFINITY, &d1));
  PetscBool same = (PetscBool)(!memcmp(&a[0], &b[0], sizeof a[0]) && !memcmp(&a[1], &b[1], sizeof a[1]));
  Check(same, "state %dD: 8 attributes (real, int, bool) of 2 datasets written and read back bit for bit (1/3, 4.9e-324, 1.7e308, -0.0, 2^30, ...)", (int)dim);
  Check((PetscBool)(d0 == 0 && d1 == 0), "state %dD: both datasets read back bit for bit (max differences %.1e, %.1e)", (int)dim, (double)d0, (double)d1);
  PetscCall(VecDestroy(&second));
  PetscCall(VecDestroy(&back));
  PetscCall(SetupDestroy(&u));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A text file that cannot be written leaves nothing: no file, no temporary. */
static PetscErrorCode TextFiles(const char *dir)
{
  char path[PETSC_MAX_PATH_LEN], tmp[PETSC_MAX_PATH_LEN + 8], back[64] = "";
  int  err;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof path, "%s/text.json", dir));
  err = TextFileWrite(path, "{\"a\": 1}\n");
  FILE *fp = fopen(path, "r");
  if (fp) {
    if (!fgets(back, sizeof back, fp)) back[0] = 0;
    fclose(fp);
  }
  Check((PetscBool)(!err && !strcmp(back, "{\"a\": 1}\n")), "text file written whole (errno %d, read back '%.20s')", err, back);
  PetscCall(PetscSNPrintf(path, sizeof path, "%s/no/such/folder/text.json", dir));
  PetscCall(PetscSNPrintf(tmp, sizeof tmp, "%s.tmp", path));
  err = TextFileWrite(path, "x");
  Check((PetscBool)(err == ENOENT && access(path, F_OK) && access(tmp, F_OK)), "text file into a missing folder: errno %d (need %d, ENOENT) and no file or temporary left", err, ENOENT);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestState(void)
{
  char        dir[PETSC_MAX_PATH_LEN] = "";
  PetscMPIInt rank;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  if (!rank) PetscCheck(mkdtemp(strcpy(dir, "/tmp/vesicle-state-XXXXXX")), PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot make a temporary folder");
  PetscCallMPI(MPI_Bcast(dir, sizeof dir, MPI_CHAR, 0, PETSC_COMM_WORLD));
  for (PetscInt dim = 2; dim <= 3; dim++) PetscCall(StateRoundTrip(dim, dir));
  if (!rank) PetscCall(TextFiles(dir));
  if (!rank) {
    char cmd[PETSC_MAX_PATH_LEN + 16];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    if (system(cmd)) PetscCall(PetscPrintf(PETSC_COMM_SELF, "could not remove %s\n", dir));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

int main(int argc, char **argv)
{
  const char *what = argc > 1 ? argv[1] : "";

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(GridLayoutFromOptions(world_layout));
  if (!strcmp(what, "projection")) PetscCall(TestProjection());
  else if (!strcmp(what, "state")) PetscCall(TestState());
  else if (!strcmp(what, "normal")) PetscCall(TestNormal());
  else SETERRQ(PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG, "usage: test_step projection|state|normal");
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%d passed, %d failed\n", counts.passed, counts.failed));
  PetscCall(PetscFinalize());
  return counts.failed ? 1 : 0;
}
