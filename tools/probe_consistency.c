/* How far the residual is from the derivative of the discrete energy, along a field's mode: the
 * gaps of E_B, E_G and A between a fourth-order difference of the energy and <mu, mode>, the mode
 * as an eigenvector of the constrained Lagrangian's Hessian, and (r-z) the exact discrete gradients
 * of E_B and E_G (the transposed differences) against the continuum-form mu the model uses; and
 * what the bulk skip changes in mu (-skip_bulk: the scene's threshold against none).
 *   probe_consistency SCENE-KEYS [-init saddle.h5 -probe saddle.h5] [-del 0.5]
 * With -probe the field and its "mode" come from a file vesicle wrote (a stage's saddle.h5);
 * without, the scene's shapes and a smooth perturbation carried by the membrane. */
#include "model/model.h"
#include "model/field_io.h"
#include "model/shapes.h"
#include "commands/keys.h"
#include "base/options.h"

typedef struct {
  Scene       s;
  Model       m;
  Derivatives dv;
  Vec         phi, mode, muB, t[10];
} Probe;

static PetscErrorCode Inner(Probe *p, Vec a, Vec b, PetscReal *ab)
{
  PetscFunctionBeginUser;
  PetscCall(ModelInner(&p->m.em, a, b, ab));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* (1 - phi^2)^2 (cos(pi r / L_r) + 0.3)(cos(2 pi z / L_z) + 0.3), unit in ModelInner's norm */
static PetscErrorCode SmoothMode(Probe *p)
{
  Grid              *g = &p->m.g;
  PetscScalar       *a;
  const PetscScalar *f;
  PetscReal          nn;

  PetscFunctionBeginUser;
  PetscCall(VecGetArray(p->mode, &a));
  PetscCall(VecGetArrayRead(p->phi, &f));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt  n = i + g->xm[0] * (j + g->xm[1] * k);
        PetscReal b = 1 - f[n] * f[n];
        a[n]        = b * b * (PetscCosReal(PETSC_PI * g->x[0][i] / g->L[0]) + 0.3) * (PetscCosReal(2 * PETSC_PI * g->x[1][j] / g->L[1]) + 0.3);
      }
  PetscCall(VecRestoreArrayRead(p->phi, &f));
  PetscCall(VecRestoreArray(p->mode, &a));
  PetscCall(Inner(p, p->mode, p->mode, &nn));
  PetscCall(VecScale(p->mode, 1 / PetscSqrtReal(nn)));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* d/ds of the energies at phi + s mode, s = 0, by the fourth-order difference of step del */
static PetscErrorCode Directional(Probe *p, PetscReal del, Energies *d)
{
  const PetscReal c[4] = {-2, -1, 1, 2}, w[4] = {1, -8, 8, -1};
  Energies        e;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(d, sizeof *d));
  for (int i = 0; i < 4; i++) {
    PetscCall(VecWAXPY(p->t[0], c[i] * del, p->mode, p->phi));
    PetscCall(EnergyEvaluate(&p->m.em, p->t[0], &e));
    d->EB += w[i] * e.EB / (12 * del), d->EG += w[i] * e.EG / (12 * del), d->E += w[i] * e.E / (12 * del), d->A += w[i] * e.A / (12 * del);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* u = W^-1 sum_k D_k^T (W P_k): the cell weights W, the derivatives' transposes by parity (a first
 * derivative's transpose is minus the derivative of the output's parity, a second one's itself:
 * the c4 and e2 schemes are those of the mirrored periodic extension) */
typedef struct {
  PetscInt dir[2], order, par[3]; /* the operator D_k = D_dir[1] D_dir[0] (dir[1] < 0: one) */
} Term;

static PetscErrorCode Transposed(Probe *p, PetscInt nt, const Term *terms, Vec *P, Vec out)
{
  EnergyModel *em = &p->m.em;
  Grid        *g  = &p->m.g;
  PetscReal    wz = g->h[1];
  PetscScalar *o;

  PetscFunctionBeginUser;
  PetscCall(VecSet(out, 0));
  for (PetscInt k = 0; k < nt; k++) {
    const Term *T  = &terms[k];
    PetscReal   sg = T->order == 1 ? -1 : 1;
    if (T->dir[1] >= 0) { /* (D_b D_a)^T = D_a^T D_b^T: first along b from the product's parity */
      PetscInt mid[3] = {T->par[0], T->par[1], T->par[2]};
      mid[T->dir[1]] *= -1;
      PetscCall(DiffApply(em->diff, P[k], T->par, T->dir[1], 1, p->t[1]));
      PetscCall(DiffApply(em->diff, p->t[1], mid, T->dir[0], 1, p->t[2]));
      sg = 1;
    } else PetscCall(DiffApply(em->diff, P[k], T->par, T->dir[0], T->order, p->t[2]));
    PetscCall(VecAXPY(out, sg, p->t[2]));
  }
  PetscCall(VecGetArray(out, &o));
  for (PetscInt j = 0; j < g->xm[1]; j++)
    for (PetscInt i = 0; i < g->xm[0]; i++) o[i + g->xm[0] * j] /= em->wr[i] * wz;
  PetscCall(VecRestoreArray(out, &o));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The exact W-gradients of E_B and of E_G (k_G = 1) in r-z, from E_B = c_B/2 sum W Psi_B^2 and
 * E_G = C sum W Psi_G with the derivatives the energy takes (energy.c). */
static PetscErrorCode ExactGradientsRZ(Probe *p, Vec muBx, Vec muGx)
{
  EnergyModel       *em = &p->m.em;
  Grid              *g  = &p->m.g;
  const PetscScalar *f, *a0, *a1, *b00, *b11, *b01;
  PetscScalar       *q[6];
  PetscReal          wz = g->h[1], sm = PETSC_SQRT2 * em->m;
  Vec               *P  = &p->t[3]; /* five densities: g0, g1, h00, h11, h01 */
  Vec                psi = p->t[0];

  PetscFunctionBeginUser;
  PetscCall(EnergyDerivatives(em, p->phi));
  PetscCall(VecGetArrayRead(p->phi, &f));
  PetscCall(VecGetArrayRead(em->d1[0], &a0));
  PetscCall(VecGetArrayRead(em->d1[1], &a1));
  PetscCall(VecGetArrayRead(em->d2[0], &b00));
  PetscCall(VecGetArrayRead(em->d2[1], &b11));
  PetscCall(VecGetArrayRead(em->mixed[0], &b01));
  for (int k = 0; k < 5; k++) PetscCall(VecGetArray(P[k], &q[k]));
  PetscCall(VecGetArray(psi, &q[5]));
  for (PetscInt j = 0; j < g->xm[1]; j++)
    for (PetscInt i = 0; i < g->xm[0]; i++) {
      PetscInt  n = i + g->xm[0] * j;
      PetscReal r = g->x[0][i], W = em->wr[i] * wz, g0 = a0[n], g1 = a1[n], pr = g0 / r;
      PetscReal Q = b11[n] * g0 * g0 - 2 * b01[n] * g0 * g1 + b00[n] * g1 * g1;
      q[0][n]     = W * (2 * Q / r + 2 * pr * (2 * b11[n] * g0 - 2 * b01[n] * g1));
      q[1][n]     = W * 2 * pr * (2 * b00[n] * g1 - 2 * b01[n] * g0);
      q[2][n]     = W * 2 * pr * g1 * g1;
      q[3][n]     = W * 2 * pr * g0 * g0;
      q[4][n]     = W * -4 * pr * g0 * g1;
      q[5][n]     = b00[n] + pr + b11[n] - (f[n] * f[n] - 1) * (f[n] + sm);
    }
  for (int k = 0; k < 5; k++) PetscCall(VecRestoreArray(P[k], &q[k]));
  PetscCall(VecRestoreArray(psi, &q[5]));
  PetscCall(VecRestoreArrayRead(em->d1[0], &a0));
  PetscCall(VecRestoreArrayRead(em->d1[1], &a1));
  PetscCall(VecRestoreArrayRead(em->d2[0], &b00));
  PetscCall(VecRestoreArrayRead(em->d2[1], &b11));
  PetscCall(VecRestoreArrayRead(em->mixed[0], &b01));
  const Term G[5] = {{{0, -1}, 1, {-1, 1, 1}}, {{1, -1}, 1, {1, -1, 1}}, {{0, -1}, 2, {1, 1, 1}}, {{1, -1}, 2, {1, 1, 1}}, {{0, 1}, 1, {-1, -1, 1}}};
  PetscCall(Transposed(p, 5, G, P, muGx));
  PetscCall(VecScale(muGx, MODEL_GAUSS_C));
  /* E_B: Psi_B's densities W Psi (h00, h11) and W Psi / r (g0) */
  PetscScalar *u, *v;
  PetscCall(VecRestoreArrayRead(p->phi, &f));
  PetscCall(VecGetArrayRead(psi, &f)); /* f: Psi_B from here */
  PetscCall(VecGetArray(P[0], &u));
  PetscCall(VecGetArray(P[2], &v));
  for (PetscInt j = 0; j < g->xm[1]; j++)
    for (PetscInt i = 0; i < g->xm[0]; i++) {
      PetscInt n = i + g->xm[0] * j;
      v[n]       = em->wr[i] * wz * f[n];
      u[n]       = v[n] / g->x[0][i];
    }
  PetscCall(VecRestoreArray(P[0], &u));
  PetscCall(VecRestoreArray(P[2], &v));
  PetscCall(VecRestoreArrayRead(psi, &f));
  PetscCall(VecCopy(P[2], P[3]));
  const Term B[3] = {{{0, -1}, 1, {-1, 1, 1}}, {{0, -1}, 2, {1, 1, 1}}, {{1, -1}, 2, {1, 1, 1}}};
  Vec        PB[3] = {P[0], P[2], P[3]};
  PetscCall(Transposed(p, 3, B, PB, muBx));
  const PetscScalar *ps;
  PetscCall(VecGetArray(muBx, &u));
  PetscCall(VecGetArrayRead(psi, &ps));
  PetscCall(VecGetArrayRead(p->phi, &f));
  for (PetscInt n = 0; n < g->xm[0] * g->xm[1]; n++) u[n] = MODEL_BENDING_C * (u[n] - ModelWpp(f[n], em->m) * ps[n]);
  PetscCall(VecRestoreArrayRead(p->phi, &f));
  PetscCall(VecRestoreArrayRead(psi, &ps));
  PetscCall(VecRestoreArray(muBx, &u));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* |x - y|_W / |y|_W, and the share of |x - y|_W^2 in the two cells next to the axis */
static PetscErrorCode Compare(Probe *p, Vec x, Vec y, PetscReal *rel, PetscReal *axis)
{
  Grid        *g = &p->m.g;
  PetscReal    yy, dd;
  PetscScalar *d;

  PetscFunctionBeginUser;
  PetscCall(VecWAXPY(p->t[1], -1, y, x));
  PetscCall(Inner(p, y, y, &yy));
  PetscCall(Inner(p, p->t[1], p->t[1], &dd));
  *rel = PetscSqrtReal(dd / yy);
  PetscCall(VecGetArray(p->t[1], &d));
  for (PetscInt j = 0; j < g->xm[1]; j++)
    for (PetscInt i = 0; i < g->xm[0]; i++)
      if (g->xs[0] + i >= 2) d[i + g->xm[0] * j] = 0;
  PetscCall(VecRestoreArray(p->t[1], &d));
  PetscCall(Inner(p, p->t[1], p->t[1], axis));
  *axis /= dd;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The mode against the Hessian of the Lagrangian E - gamma A - dp V (the multipliers by least
 * squares from mu), projected on the constraints' tangent: rho = <v, PHv> and |PHv - rho v|. */
static PetscErrorCode ModeResidual(Probe *p, PetscReal *rho, PetscReal *res)
{
  SecondVariation sv;
  Vec             gV = p->t[4], Hv = p->t[5], dgA = p->t[6], Q[2] = {p->t[1], p->t[2]};
  PetscReal       G[3], b[2], gam, det, c;

  PetscFunctionBeginUser;
  PetscCall(VecSet(gV, 0.5));
  PetscCall(Inner(p, p->dv.gA, p->dv.gA, &G[0]));
  PetscCall(Inner(p, p->dv.gA, gV, &G[1]));
  PetscCall(Inner(p, gV, gV, &G[2]));
  PetscCall(Inner(p, p->dv.gA, p->dv.muE, &b[0]));
  PetscCall(Inner(p, gV, p->dv.muE, &b[1]));
  det = G[0] * G[2] - G[1] * G[1], gam = (b[0] * G[2] - b[1] * G[1]) / det;
  PetscCall(SecondVariationCreate(&p->m.em, &sv));
  PetscCall(SecondVariationSetBase(&sv, p->phi));
  PetscCall(SecondVariationApply(&sv, p->mode, Hv, dgA));
  PetscCall(VecAXPY(Hv, -gam, dgA));
  PetscCall(SecondVariationDestroy(&sv));
  Vec B[2] = {p->dv.gA, gV};
  for (int k = 0; k < 2; k++) { /* Q: the constraints' normals, orthonormal in W */
    PetscCall(VecCopy(B[k], Q[k]));
    if (k) {
      PetscCall(Inner(p, Q[1], Q[0], &c));
      PetscCall(VecAXPY(Q[1], -c, Q[0]));
    }
    PetscCall(Inner(p, Q[k], Q[k], &c));
    PetscCall(VecScale(Q[k], 1 / PetscSqrtReal(c)));
    PetscCall(Inner(p, Hv, Q[k], &c));
    PetscCall(VecAXPY(Hv, -c, Q[k]));
  }
  PetscCall(Inner(p, p->mode, Hv, rho));
  PetscCall(VecAXPY(Hv, -*rho, p->mode));
  PetscCall(Inner(p, Hv, Hv, res));
  *res = PetscSqrtReal(*res);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Report(Probe *p, PetscReal del)
{
  Energies  e, d;
  PetscReal dB, dT, dA, kG = p->m.em.kG;
  MPI_Comm  comm = p->m.g.comm;

  PetscFunctionBeginUser;
  p->m.em.kG = 0;
  PetscCall(DerivativesEvaluate(&p->m.em, p->phi, &p->dv, &e));
  PetscCall(VecCopy(p->dv.muE, p->muB));
  p->m.em.kG = kG;
  PetscCall(DerivativesEvaluate(&p->m.em, p->phi, &p->dv, &e));
  PetscCall(Inner(p, p->muB, p->mode, &dB));
  PetscCall(Inner(p, p->dv.muE, p->mode, &dT));
  PetscCall(Inner(p, p->dv.gA, p->mode, &dA));
  PetscCall(Directional(p, del, &d));
  PetscCall(PetscPrintf(comm, "field: E %.12f E_B %.10f E_G %.10f; the difference's step %g\n", (double)e.E, (double)e.EB, (double)e.EG, (double)del));
  PetscCall(PetscPrintf(comm, "d/ds E_B %+.6e <mu_B, mode> %+.6e gap %+.3e\n", (double)d.EB, (double)dB, (double)(d.EB - dB)));
  PetscCall(PetscPrintf(comm, "d/ds E_G %+.6e <mu_G, mode> %+.6e gap %+.3e\n", (double)d.EG, (double)(dT - dB), (double)(d.EG - dT + dB)));
  PetscCall(PetscPrintf(comm, "d/ds E   %+.6e <mu, mode>   %+.6e gap %+.3e\n", (double)d.E, (double)dT, (double)(d.E - dT)));
  PetscCall(PetscPrintf(comm, "d/ds A   %+.6e <gA, mode>   %+.6e gap %+.3e\n", (double)d.A, (double)dA, (double)(d.A - dA)));
  PetscReal tau = p->m.D.skip_tau, dmu;
  PetscCall(VecCopy(p->dv.muE, p->t[1]));
  PetscCall(DiffSetSkipBulk(&p->m.D, 0));
  PetscCall(DerivativesEvaluate(&p->m.em, p->phi, &p->dv, &e));
  PetscCall(VecAXPY(p->t[1], -1, p->dv.muE));
  PetscCall(Inner(p, p->t[1], p->t[1], &dmu));
  PetscCall(PetscPrintf(comm, "|mu(skip_bulk %g) - mu(0)|_W %.3e\n", (double)tau, (double)PetscSqrtReal(dmu)));
  PetscReal rho, res;
  PetscCall(ModeResidual(p, &rho, &res));
  PetscCall(PetscPrintf(comm, "the mode under the Lagrangian's Hessian: rho %+.4e, |P H v - rho v| %.3e\n", (double)rho, (double)res));
  if (!p->m.g.axisymmetric) PetscFunctionReturn(PETSC_SUCCESS);
  Vec       muBx = p->t[8], muGx = p->t[9];
  PetscReal dBx, dGx, rel, axis;
  PetscCall(ExactGradientsRZ(p, muBx, muGx));
  PetscCall(Inner(p, muBx, p->mode, &dBx));
  PetscCall(Inner(p, muGx, p->mode, &dGx));
  PetscCall(PetscPrintf(comm, "exact E_B gradient: <., mode> %+.9e, gap %+.3e", (double)dBx, (double)(d.EB - dBx)));
  PetscCall(Compare(p, muBx, p->muB, &rel, &axis));
  PetscCall(PetscPrintf(comm, "; against mu_B %.3e (relative, W), %.0f %% of it in the 2 cells at the axis\n", (double)rel, (double)(100 * axis)));
  PetscCall(VecWAXPY(p->t[0], -1, p->muB, p->dv.muE));
  PetscCall(VecScale(p->t[0], 1 / kG));
  PetscCall(VecCopy(p->t[0], p->t[5]));
  PetscCall(PetscPrintf(comm, "exact E_G gradient: <., mode> %+.9e, gap %+.3e", (double)(kG * dGx), (double)(d.EG - kG * dGx)));
  PetscCall(Compare(p, muGx, p->t[5], &rel, &axis));
  PetscCall(PetscPrintf(comm, "; against mu_G %.3e (relative, W), %.0f %% of it in the 2 cells at the axis\n", (double)rel, (double)(100 * axis)));
  PetscFunctionReturn(PETSC_SUCCESS);
}

int main(int argc, char **argv)
{
  Probe     p;
  char      file[PETSC_MAX_PATH_LEN] = "";
  PetscReal del = 0.5;
  PetscBool has;

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  OptionsSetTable(VesicleKeys, VesicleKeyCount, "energy", NULL);
  PetscCall(PetscMemzero(&p, sizeof p));
  PetscCall(PetscOptionsGetString(NULL, NULL, "-probe", file, sizeof file, &has));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-del", &del, NULL));
  PetscCall(SceneFromOptions(PETSC_COMM_WORLD, &p.s));
  PetscCall(ModelCreate(PETSC_COMM_WORLD, &p.s, &p.m));
  PetscCall(DMCreateGlobalVector(p.m.g.da, &p.phi));
  Vec *v[] = {&p.mode, &p.muB, &p.t[0], &p.t[1], &p.t[2], &p.t[3], &p.t[4], &p.t[5], &p.t[6], &p.t[7], &p.t[8], &p.t[9]};
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) PetscCall(VecDuplicate(p.phi, v[i]));
  PetscCall(DerivativesCreate(&p.m.em, &p.dv));
  if (has) {
    PetscCall(FieldRead(&p.m.g, file, "phi", p.phi));
    PetscCall(FieldRead(&p.m.g, file, "mode", p.mode));
  } else {
    PetscCall(ShapesFillField(&p.s, &p.m.g, p.phi));
    PetscCall(SmoothMode(&p));
  }
  PetscCall(Report(&p, del));
  PetscCall(DerivativesDestroy(&p.dv));
  PetscCall(VecDestroy(&p.phi));
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) PetscCall(VecDestroy(v[i]));
  PetscCall(ModelDestroy(&p.m));
  PetscCall(PetscFinalize());
  return 0;
}
