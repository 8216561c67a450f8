/* dE_B/dphi = k 3/(2 sqrt 2) eps [Lap Psi_B - Psi_B (3 phi^2 - 1 + 2 sqrt 2 eps m phi)],
 * dE_G/dphi = -k_G 105/(2 sqrt 2) eps^3 det H (r-z: H_thth = phi_r / r), and
 * dA/dphi = 3/(2 sqrt 2) eps [phi (phi^2 - 1) / eps^2 - Lap phi], in code units (k = 1/(8 pi)). */
#include "model/functional_derivative.h"

PetscErrorCode DerivativesCreate(EnergyModel *em, Derivatives *dv)
{
  PetscFunctionBeginUser;
  PetscCall(DMCreateGlobalVector(em->grid->da, &dv->muE));
  PetscCall(VecDuplicate(dv->muE, &dv->gA));
  for (int i = 0; i < 3; i++) PetscCall(VecDuplicate(dv->muE, &dv->work[i]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DerivativesDestroy(Derivatives *dv)
{
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&dv->muE));
  PetscCall(VecDestroy(&dv->gA));
  for (int i = 0; i < 3; i++) PetscCall(VecDestroy(&dv->work[i]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* sqrt of ModelInner's weight of every owned cell: u = sqrt(w) v makes ModelInner the 2-norm's
 * product (Newton's rows, the index's operator). */
PetscErrorCode ModelSqrtWeights(EnergyModel *em, Vec sqw)
{
  Grid        *g  = em->grid;
  PetscReal    wz = g->dim == 3 ? g->h[1] * g->h[2] : g->h[1];
  PetscScalar *s;

  PetscFunctionBeginUser;
  PetscCall(VecGetArray(sqw, &s));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) s[i + g->xm[0] * (j + g->xm[1] * k)] = PetscSqrtReal(em->wr[i] * wz * em->symfactor);
  PetscCall(VecRestoreArray(sqw, &s));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ModelInner(EnergyModel *em, Vec a, Vec b, PetscReal *ab)
{
  Grid              *g = em->grid;
  const PetscScalar *x, *y;
  PetscReal          loc = 0, wz = g->dim == 3 ? g->h[1] * g->h[2] : g->h[1];

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(a, &x));
  PetscCall(VecGetArrayRead(b, &y));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++) {
      PetscInt o = g->xm[0] * (j + g->xm[1] * k);
      for (PetscInt i = 0; i < g->xm[0]; i++) loc += em->wr[i] * x[o + i] * y[o + i];
    }
  PetscCall(VecRestoreArrayRead(a, &x));
  PetscCall(VecRestoreArrayRead(b, &y));
  PetscCallMPI(MPI_Allreduce(&loc, ab, 1, MPIU_REAL, MPIU_SUM, g->comm));
  *ab *= wz * em->symfactor;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Read access to the derivative vectors d1, d2, mixed (em's, the base's copies or k_G's field). */
static PetscErrorCode GetDerivatives(const Grid *g, Vec *d1, Vec *d2, Vec *mx, const PetscScalar *a1[3], const PetscScalar *a2[3], const PetscScalar *am[3], PetscBool get);

/* The Gaussian derivative with k_G's field, KGFieldTerm times its constant, into gG. */
static PetscErrorCode FieldTerms(EnergyModel *em, Vec gG)
{
  Grid              *g = em->grid;
  KGField           *kf = &em->kf;
  const PetscScalar *p1[3], *p2[3], *pm[3], *k1[3], *k2[3], *km[3], *k;
  PetscScalar       *gg;

  PetscFunctionBeginUser;
  PetscCall(GetDerivatives(g, em->d1, em->d2, em->mixed, p1, p2, pm, PETSC_TRUE));
  PetscCall(GetDerivatives(g, kf->d1, kf->d2, kf->mixed, k1, k2, km, PETSC_TRUE));
  PetscCall(VecGetArrayRead(kf->k, &k));
  PetscCall(VecGetArray(gG, &gg));
  for (PetscInt c = 0; c < g->xm[2]; c++)
    for (PetscInt b = 0; b < g->xm[1]; b++)
      for (PetscInt a = 0; a < g->xm[0]; a++) {
        PetscInt  n = a + g->xm[0] * (b + g->xm[1] * c);
        PetscReal gp[3], H[6], gk[3], K[6];
        KGFrame(g->axisymmetric, g->x[0][a], n, p1, p2, pm, gp, H);
        KGFrame(g->axisymmetric, g->x[0][a], n, k1, k2, km, gk, K);
        gg[n] = MODEL_GAUSS_C * KGFieldTerm(gp, H, k[n], gk, K);
      }
  PetscCall(VecRestoreArray(gG, &gg));
  PetscCall(VecRestoreArrayRead(kf->k, &k));
  PetscCall(GetDerivatives(g, kf->d1, kf->d2, kf->mixed, k1, k2, km, PETSC_FALSE));
  PetscCall(GetDerivatives(g, em->d1, em->d2, em->mixed, p1, p2, pm, PETSC_FALSE));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Pointwise: Psi_B into psi, the Gaussian derivative (without a constant k_G; with its field,
 * all of it) into gG, dA/dphi into gA. */
static PetscErrorCode PointTerms(EnergyModel *em, Vec phi, Vec psi, Vec gG, Vec gA)
{
  Grid              *g = em->grid;
  const PetscScalar *f, *g0, *h00, *h11, *h22 = NULL, *h01, *h02 = NULL, *h12 = NULL;
  PetscScalar       *ps, *gg, *ga;
  const PetscReal    cA = 3 / (2 * PETSC_SQRT2), sm = PETSC_SQRT2 * em->m, cG = MODEL_GAUSS_MU_C;

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(phi, &f));
  PetscCall(VecGetArrayRead(em->d1[0], &g0));
  PetscCall(VecGetArrayRead(em->d2[0], &h00));
  PetscCall(VecGetArrayRead(em->d2[1], &h11));
  PetscCall(VecGetArrayRead(em->mixed[0], &h01));
  if (g->dim == 3) {
    PetscCall(VecGetArrayRead(em->d2[2], &h22));
    PetscCall(VecGetArrayRead(em->mixed[1], &h02));
    PetscCall(VecGetArrayRead(em->mixed[2], &h12));
  }
  PetscCall(VecGetArray(psi, &ps));
  PetscCall(VecGetArray(gG, &gg));
  PetscCall(VecGetArray(gA, &ga));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt  n = i + g->xm[0] * (j + g->xm[1] * k);
        PetscReal p = f[n], lap, detH;
        if (g->axisymmetric) {
          PetscReal pr = g0[n] / g->x[0][i];
          lap          = h00[n] + pr + h11[n];
          detH         = pr * (h00[n] * h11[n] - h01[n] * h01[n]);
        } else {
          PetscReal xx = h00[n], yy = h11[n], zz = h22[n], xy = h01[n], xz = h02[n], yz = h12[n];
          lap          = xx + yy + zz;
          detH         = xx * (yy * zz - yz * yz) - xy * (xy * zz - yz * xz) + xz * (xy * yz - yy * xz);
        }
        ps[n] = lap - (p * p - 1) * (p + sm);
        gg[n] = -cG * detH;
        ga[n] = cA * (p * (p * p - 1) - lap);
      }
  PetscCall(VecRestoreArray(psi, &ps));
  PetscCall(VecRestoreArray(gG, &gg));
  PetscCall(VecRestoreArray(gA, &ga));
  PetscCall(VecRestoreArrayRead(phi, &f));
  PetscCall(VecRestoreArrayRead(em->d1[0], &g0));
  PetscCall(VecRestoreArrayRead(em->d2[0], &h00));
  PetscCall(VecRestoreArrayRead(em->d2[1], &h11));
  PetscCall(VecRestoreArrayRead(em->mixed[0], &h01));
  if (g->dim == 3) {
    PetscCall(VecRestoreArrayRead(em->d2[2], &h22));
    PetscCall(VecRestoreArrayRead(em->mixed[1], &h02));
    PetscCall(VecRestoreArrayRead(em->mixed[2], &h12));
  }
  if (em->kf.k) PetscCall(FieldTerms(em, gG));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The Laplacian of an even field as the energy takes it: sum of D2, plus D1_r / r in r-z. */
static PetscErrorCode Laplacian(EnergyModel *em, Vec u, Vec lap, Vec tmp)
{
  Grid          *g = em->grid;
  const PetscInt even[3] = {1, 1, 1};

  PetscFunctionBeginUser;
  PetscCall(DiffSetInput(em->diff, u, even));
  PetscCall(DiffCompute(em->diff, 0, 2, lap));
  for (PetscInt d = 1; d < g->dim; d++) {
    PetscCall(DiffCompute(em->diff, d, 2, tmp));
    PetscCall(VecAXPY(lap, 1.0, tmp));
  }
  if (g->axisymmetric) {
    PetscScalar *l;
    const PetscScalar *t;
    PetscCall(DiffCompute(em->diff, 0, 1, tmp));
    PetscCall(VecGetArray(lap, &l));
    PetscCall(VecGetArrayRead(tmp, &t));
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) l[i + g->xm[0] * j] += t[i + g->xm[0] * j] / g->x[0][i];
    PetscCall(VecRestoreArray(lap, &l));
    PetscCall(VecRestoreArrayRead(tmp, &t));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* out += the walls' d/dphi at phi (second: their second derivative at phi times v), when the
 * scene has walls. */
static PetscErrorCode WallTerms(EnergyModel *em, Vec phi, Vec v, Vec out, PetscBool second)
{
  const WallField   *wf = &em->walls;
  const PetscScalar *f, *h, *b, *u = NULL;
  PetscScalar       *o;
  PetscInt           n;

  PetscFunctionBeginUser;
  if (!wf->h) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(VecGetLocalSize(phi, &n));
  PetscCall(VecGetArrayRead(phi, &f));
  PetscCall(VecGetArrayRead(wf->h, &h));
  PetscCall(VecGetArrayRead(wf->g, &b));
  if (second) PetscCall(VecGetArrayRead(v, &u));
  PetscCall(VecGetArray(out, &o));
  for (PetscInt i = 0; i < n; i++) o[i] += second ? WallCurvature(wf, h[i], b[i], f[i]) * u[i] : WallGradient(wf, h[i], b[i], f[i]);
  PetscCall(VecRestoreArray(out, &o));
  if (second) PetscCall(VecRestoreArrayRead(v, &u));
  PetscCall(VecRestoreArrayRead(wf->g, &b));
  PetscCall(VecRestoreArrayRead(wf->h, &h));
  PetscCall(VecRestoreArrayRead(phi, &f));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DerivativesWalls(EnergyModel *em, Vec phi, Vec out)
{
  PetscFunctionBeginUser;
  PetscCall(VecSet(out, 0));
  PetscCall(WallTerms(em, phi, NULL, out, PETSC_FALSE));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DerivativesEvaluate(EnergyModel *em, Vec phi, Derivatives *dv, Energies *e)
{
  Vec                psi = dv->work[0], gG = dv->work[1], tmp = dv->work[2];
  const PetscReal    cB = MODEL_BENDING_C;
  PetscScalar       *mu;
  const PetscScalar *f, *ps;
  PetscInt           n;

  PetscFunctionBeginUser;
  PetscCall(EnergyEvaluate(em, phi, e)); /* leaves the derivatives of phi in em */
  PetscCall(PointTerms(em, phi, psi, gG, dv->gA));
  PetscCall(Laplacian(em, psi, dv->muE, tmp));
  PetscCall(VecGetLocalSize(phi, &n));
  PetscCall(VecGetArray(dv->muE, &mu));
  PetscCall(VecGetArrayRead(phi, &f));
  PetscCall(VecGetArrayRead(psi, &ps));
  for (PetscInt i = 0; i < n; i++) mu[i] = cB * (mu[i] - ps[i] * ModelWpp(f[i], em->m));
  PetscCall(VecRestoreArray(dv->muE, &mu));
  PetscCall(VecRestoreArrayRead(phi, &f));
  PetscCall(VecRestoreArrayRead(psi, &ps));
  if (em->kf.k) PetscCall(VecAXPY(dv->muE, 1, gG));
  else if (em->kG != 0) PetscCall(VecAXPY(dv->muE, em->kG, gG));
  PetscCall(WallTerms(em, phi, NULL, dv->muE, PETSC_FALSE));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The second variation's base and direction share the model's derivative vectors: the base's
 * are copied out first. In 2D only d1, d2 of r and z and the mixed phi_rz exist. */
static PetscInt MixedCount(const Grid *g)
{
  return g->dim == 3 ? 3 : 1;
}

PetscErrorCode SecondVariationCreate(EnergyModel *em, SecondVariation *sv)
{
  Grid *g = em->grid;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(sv, sizeof *sv));
  sv->em = em;
  PetscCall(DMCreateGlobalVector(g->da, &sv->phi));
  PetscCall(VecDuplicate(sv->phi, &sv->psi));
  PetscCall(VecDuplicate(sv->phi, &sv->dpsi));
  PetscCall(VecDuplicate(sv->phi, &sv->ddet));
  PetscCall(VecDuplicate(sv->phi, &sv->tmp));
  for (PetscInt d = 0; d < g->dim; d++) {
    PetscCall(VecDuplicate(sv->phi, &sv->b1[d]));
    PetscCall(VecDuplicate(sv->phi, &sv->b2[d]));
  }
  for (PetscInt d = 0; d < MixedCount(g); d++) PetscCall(VecDuplicate(sv->phi, &sv->bm[d]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode SecondVariationDestroy(SecondVariation *sv)
{
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&sv->phi));
  PetscCall(VecDestroy(&sv->psi));
  PetscCall(VecDestroy(&sv->dpsi));
  PetscCall(VecDestroy(&sv->ddet));
  PetscCall(VecDestroy(&sv->tmp));
  for (int d = 0; d < 3; d++) {
    PetscCall(VecDestroy(&sv->b1[d]));
    PetscCall(VecDestroy(&sv->b2[d]));
    PetscCall(VecDestroy(&sv->bm[d]));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The pointwise Laplacian of the derivatives in d1, d2 (r-z: with phi_r / r). */
static inline PetscReal PointLaplacian(const Grid *g, PetscInt i, PetscInt n, const PetscScalar *const d1[3], const PetscScalar *const d2[3])
{
  PetscReal lap = 0;
  for (PetscInt d = 0; d < g->dim; d++) lap += d2[d][n];
  if (g->axisymmetric) lap += d1[0][n] / g->x[0][i];
  return lap;
}

/* tr(adj(H) dH) = d det H, H and dH the Hessians of the base and the direction (r-z: of
 * (phi_r / r)(phi_rr phi_zz - phi_rz^2)). */
static inline PetscReal DetVariation(const Grid *g, PetscInt i, PetscInt n, const PetscScalar *const b1[3], const PetscScalar *const b2[3], const PetscScalar *const bm[3], const PetscScalar *const v1[3], const PetscScalar *const v2[3], const PetscScalar *const vm[3])
{
  if (g->axisymmetric) {
    PetscReal r = g->x[0][i], pr = b1[0][n] / r, dpr = v1[0][n] / r;
    PetscReal rr = b2[0][n], zz = b2[1][n], rz = bm[0][n];
    return dpr * (rr * zz - rz * rz) + pr * (v2[0][n] * zz + rr * v2[1][n] - 2 * rz * vm[0][n]);
  }
  PetscReal xx = b2[0][n], yy = b2[1][n], zz = b2[2][n], xy = bm[0][n], xz = bm[1][n], yz = bm[2][n];
  PetscReal A00 = yy * zz - yz * yz, A11 = xx * zz - xz * xz, A22 = xx * yy - xy * xy;
  PetscReal A01 = xz * yz - xy * zz, A02 = xy * yz - yy * xz, A12 = xy * xz - xx * yz;
  return A00 * v2[0][n] + A11 * v2[1][n] + A22 * v2[2][n] + 2 * (A01 * vm[0][n] + A02 * vm[1][n] + A12 * vm[2][n]);
}

static PetscErrorCode GetDerivatives(const Grid *g, Vec *d1, Vec *d2, Vec *mx, const PetscScalar *a1[3], const PetscScalar *a2[3], const PetscScalar *am[3], PetscBool get)
{
  PetscFunctionBeginUser;
  for (PetscInt d = 0; d < g->dim; d++) {
    if (get) PetscCall(VecGetArrayRead(d1[d], &a1[d]));
    else PetscCall(VecRestoreArrayRead(d1[d], &a1[d]));
    if (get) PetscCall(VecGetArrayRead(d2[d], &a2[d]));
    else PetscCall(VecRestoreArrayRead(d2[d], &a2[d]));
  }
  for (PetscInt d = 0; d < MixedCount(g); d++) {
    if (get) PetscCall(VecGetArrayRead(mx[d], &am[d]));
    else PetscCall(VecRestoreArrayRead(mx[d], &am[d]));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode SecondVariationSetBase(SecondVariation *sv, Vec phi)
{
  EnergyModel       *em = sv->em;
  Grid              *g  = em->grid;
  const PetscScalar *a1[3], *a2[3], *am[3], *f;
  PetscScalar       *ps;
  const PetscReal    sm = PETSC_SQRT2 * em->m;

  PetscFunctionBeginUser;
  PetscCall(VecCopy(phi, sv->phi));
  PetscCall(EnergyDerivatives(em, phi));
  for (PetscInt d = 0; d < g->dim; d++) {
    PetscCall(VecCopy(em->d1[d], sv->b1[d]));
    PetscCall(VecCopy(em->d2[d], sv->b2[d]));
  }
  for (PetscInt d = 0; d < MixedCount(g); d++) PetscCall(VecCopy(em->mixed[d], sv->bm[d]));
  PetscCall(GetDerivatives(g, sv->b1, sv->b2, sv->bm, a1, a2, am, PETSC_TRUE));
  PetscCall(VecGetArrayRead(phi, &f));
  PetscCall(VecGetArray(sv->psi, &ps));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt n = i + g->xm[0] * (j + g->xm[1] * k);
        ps[n]      = PointLaplacian(g, i, n, a1, a2) - (f[n] * f[n] - 1) * (f[n] + sm);
      }
  PetscCall(VecRestoreArray(sv->psi, &ps));
  PetscCall(VecRestoreArrayRead(phi, &f));
  PetscCall(GetDerivatives(g, sv->b1, sv->b2, sv->bm, a1, a2, am, PETSC_FALSE));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* k_G's field and its derivatives, read. */
typedef struct {
  const PetscScalar *k, *d1[3], *d2[3], *mx[3];
} KGArrays;

/* The linearized KGFieldTerm (times its constant) at cell n: base b, direction v. */
static inline PetscReal FieldVariation(const Grid *g, PetscInt i, PetscInt n, const PetscScalar *const b1[3], const PetscScalar *const b2[3], const PetscScalar *const bm[3], const PetscScalar *const v1[3], const PetscScalar *const v2[3], const PetscScalar *const vm[3], const KGArrays *ka)
{
  PetscReal gp[3], H[6], dg[3], dH[6], gk[3], K[6], r = g->x[0][i];
  KGFrame(g->axisymmetric, r, n, b1, b2, bm, gp, H);
  KGFrame(g->axisymmetric, r, n, v1, v2, vm, dg, dH);
  KGFrame(g->axisymmetric, r, n, ka->d1, ka->d2, ka->mx, gk, K);
  return MODEL_GAUSS_C * KGFieldTermVariation(gp, H, ka->k[n], gk, K, dg, dH);
}

/* d Psi_B, the Gaussian part of d mu and d(dA/dphi) of the direction whose derivatives are in em. */
static PetscErrorCode PointVariations(SecondVariation *sv, Vec v, Vec ddet, Vec dgA)
{
  EnergyModel       *em = sv->em;
  Grid              *g  = em->grid;
  const PetscScalar *b1[3], *b2[3], *bm[3], *v1[3], *v2[3], *vm[3], *f, *u;
  PetscScalar       *dp, *dd, *da = NULL;
  const PetscReal    cA = 3 / (2 * PETSC_SQRT2), cG = MODEL_GAUSS_MU_C;
  KGArrays           ka, *kf = NULL;

  PetscFunctionBeginUser;
  if (em->kf.k) {
    kf = &ka;
    PetscCall(VecGetArrayRead(em->kf.k, &ka.k));
    PetscCall(GetDerivatives(g, em->kf.d1, em->kf.d2, em->kf.mixed, ka.d1, ka.d2, ka.mx, PETSC_TRUE));
  }
  PetscCall(GetDerivatives(g, sv->b1, sv->b2, sv->bm, b1, b2, bm, PETSC_TRUE));
  PetscCall(GetDerivatives(g, em->d1, em->d2, em->mixed, v1, v2, vm, PETSC_TRUE));
  PetscCall(VecGetArrayRead(sv->phi, &f));
  PetscCall(VecGetArrayRead(v, &u));
  PetscCall(VecGetArray(sv->dpsi, &dp));
  PetscCall(VecGetArray(ddet, &dd));
  if (dgA) PetscCall(VecGetArray(dgA, &da));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt  n    = i + g->xm[0] * (j + g->xm[1] * k);
        PetscReal lapv = PointLaplacian(g, i, n, v1, v2);
        dp[n]          = lapv - ModelWpp(f[n], em->m) * u[n];
        dd[n]          = kf ? FieldVariation(g, i, n, b1, b2, bm, v1, v2, vm, kf) : em->kG != 0 ? -em->kG * cG * DetVariation(g, i, n, b1, b2, bm, v1, v2, vm) : 0;
        if (da) da[n] = cA * ((3 * f[n] * f[n] - 1) * u[n] - lapv);
      }
  if (dgA) PetscCall(VecRestoreArray(dgA, &da));
  PetscCall(VecRestoreArray(ddet, &dd));
  PetscCall(VecRestoreArray(sv->dpsi, &dp));
  PetscCall(VecRestoreArrayRead(v, &u));
  PetscCall(VecRestoreArrayRead(sv->phi, &f));
  PetscCall(GetDerivatives(g, em->d1, em->d2, em->mixed, v1, v2, vm, PETSC_FALSE));
  PetscCall(GetDerivatives(g, sv->b1, sv->b2, sv->bm, b1, b2, bm, PETSC_FALSE));
  if (kf) {
    PetscCall(GetDerivatives(g, em->kf.d1, em->kf.d2, em->kf.mixed, ka.d1, ka.d2, ka.mx, PETSC_FALSE));
    PetscCall(VecRestoreArrayRead(em->kf.k, &ka.k));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode SecondVariationApply(SecondVariation *sv, Vec v, Vec dmu, Vec dgA)
{
  EnergyModel       *em = sv->em;
  const PetscReal    cB = MODEL_BENDING_C, sm = PETSC_SQRT2 * em->m;
  const PetscScalar *f, *u, *ps, *dp, *dd;
  PetscScalar       *mu;
  PetscInt           n;
  Vec                ddet = sv->ddet;

  PetscFunctionBeginUser;
  PetscCall(EnergyDerivatives(em, v));
  PetscCall(PointVariations(sv, v, ddet, dgA));
  PetscCall(Laplacian(em, sv->dpsi, dmu, sv->tmp));
  PetscCall(VecGetLocalSize(v, &n));
  PetscCall(VecGetArray(dmu, &mu));
  PetscCall(VecGetArrayRead(sv->phi, &f));
  PetscCall(VecGetArrayRead(v, &u));
  PetscCall(VecGetArrayRead(sv->psi, &ps));
  PetscCall(VecGetArrayRead(sv->dpsi, &dp));
  PetscCall(VecGetArrayRead(ddet, &dd));
  for (PetscInt i = 0; i < n; i++) mu[i] = cB * (mu[i] - ModelWpp(f[i], em->m) * dp[i] - (6 * f[i] + 2 * sm) * u[i] * ps[i]) + dd[i];
  PetscCall(VecRestoreArrayRead(ddet, &dd));
  PetscCall(VecRestoreArrayRead(sv->dpsi, &dp));
  PetscCall(VecRestoreArrayRead(sv->psi, &ps));
  PetscCall(VecRestoreArrayRead(v, &u));
  PetscCall(VecRestoreArrayRead(sv->phi, &f));
  PetscCall(VecRestoreArray(dmu, &mu));
  PetscCall(WallTerms(em, sv->phi, v, dmu, PETSC_TRUE));
  PetscFunctionReturn(PETSC_SUCCESS);
}
