/* Checks of the model's functional derivatives: <mu, eta> against the directional derivative of
 * the discrete energy (fourth-order differences in epsilon), on three grids, in r-z and 3D, with
 * and without m and k_G, for shapes cut by walls; the gap must shrink at the scheme's order.
 * area_volume does the same for dA/dphi and dV/dphi = 1/2; energy_to_go checks the Aitken
 * estimate on exact exponentials and the histories it must refuse; anderson checks the mixing's
 * small solve and its end-to-end gain on a linear fixed-point map.
 * hessian checks the second variation (the Newton step's analytic Jacobian) against central
 * differences of mu and dA/dphi, at order 2 in the step, also with walls. walls checks the walls'
 * part of mu against the difference of the energy with and without them (pointwise: exact).
 * kg_field does both for the Gaussian part with k_G as a field.
 * usage: test_model gradient | area_volume | energy_to_go | anderson | hessian | walls | kg_field */
#include "model/functional_derivative.h"
#include "model/shapes.h"
#include "run/energy_to_go.h"
#include "solve/anderson.h"
#include "base/dense.h"
#include "model/model.h"
#include "model/field_io.h"
#include <stdio.h>
#include <unistd.h>
#include "checks.h"
#include <math.h>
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
  PetscInt    walls; /* 0: mirrors; 1: the last direction's lower face solid; 2: a ball substrate */
  PetscInt    field; /* k_G's patches (KGPatches): 0 none */
} Case;

/* fields smooth under mirroring: shapes centred on a wall, or 12 eps or more from it */
static const Case cases[] = {
  {"r-z torus on the wall z = 0, m = 0", 2, SHAPE_TORUS, {30, 20, 0}, {0, 0, 0}, {12, 6}, 0, 0, -1, {0, 1, 0}, 0, 0},
  {"r-z sphere on the axis and wall z, m = 0.1", 2, SHAPE_SPHERE, {20, 20, 0}, {0, 0, 0}, {8, 0}, 0, 0.1, -1, {0, 1, 0}, 0, 0},
  {"r-z sphere, k_G = 0, m = -0.05", 2, SHAPE_SPHERE, {20, 44, 0}, {0, 22, 0}, {8, 0}, 0, -0.05, 0, {0, 0, 0}, 0, 0},
  {"3D sphere in a corner, m = 0.1", 3, SHAPE_SPHERE, {20, 20, 20}, {0, 0, 0}, {8, 0}, 0, 0.1, -1, {1, 1, 1}, 0, 0},
  {"3D torus in a corner, m = 0", 3, SHAPE_TORUS, {24, 24, 16}, {0, 0, 0}, {8, 4}, 0, 0, -1, {1, 1, 1}, 0, 0},
  {"3D sphere off the walls, k_G = -0.5", 3, SHAPE_SPHERE, {20, 20, 30}, {0, 0, 15}, {8, 0}, 0, 0, -0.5, {1, 1, 0}, 0, 0},
};

/* Shapes in the adhesive band of a solid face or a ball substrate (W = 0.01): 3 eps from the face,
 * so the mirrored field has a kink that the gradient's order test would see (walls needs none). */
static const Case wall_cases[] = {
  {"r-z sphere 3 eps over a solid wall z = 0", 2, SHAPE_SPHERE, {20, 30, 0}, {0, 11, 0}, {8, 0}, 0, 0.05, -1, {0, 0, 0}, 1, 0},
  {"3D sphere over a solid wall z = 0", 3, SHAPE_SPHERE, {16, 16, 24}, {0, 0, 11}, {8, 0}, 0, 0, -1, {1, 1, 0}, 1, 0},
  {"3D sphere beside a ball substrate", 3, SHAPE_SPHERE, {16, 16, 24}, {0, 0, 12}, {8, 0}, 0, 0, -1, {1, 1, 0}, 2, 0},
};

/* k_G / k varying across and along the membrane: a ball where the sphere meets the axis, a slab
 * about the sphere's equator (r-z); in 3D also a slab normal to x and a cylinder along y, so every
 * derivative of k is non-zero. All are even at the symmetry planes; where one comes nearer the
 * other faces than the command line's check allows (the 3D ball, 4 widths from z = 30), the
 * membrane is far from that face. The last, a patch of strength 0, is a constant. */
static const Case field_cases[] = {
  {"r-z sphere, k_G ball and slab", 2, SHAPE_SPHERE, {20, 44, 0}, {0, 22, 0}, {8, 0}, 0, 0.05, -1, {0, 0, 0}, 0, 1},
  {"3D sphere, k_G ball, slabs, cylinder", 3, SHAPE_SPHERE, {20, 20, 30}, {0, 0, 15}, {8, 0}, 0, 0, -1, {1, 1, 0}, 0, 2},
};

static void KGPatches(const Case *c, Scene *s)
{
  GaussModulus *f = &s->kG_field;
  const KGPatch rz[2] = {{PATCH_BALL, {0, 29, 0}, 3, 1.5, 0.6, 1, 0}, {PATCH_SLAB, {0, 22, 0}, 4, 2, -0.5, 1, 1}};
  const KGPatch cart[4] = {{PATCH_BALL, {0, 0, 21}, 3, 1.5, 0.6, 2, 0}, {PATCH_SLAB, {0, 0, 15}, 3, 1.5, -0.4, 2, 1}, {PATCH_SLAB, {0, 0, 0}, 4, 2, -0.5, 0, 2}, {PATCH_CYLINDER, {0, 0, 15}, 4, 1, 0.4, 1, 3}};
  const KGPatch zero = {PATCH_BALL, {0, 22, 0}, 3, 1.5, 0, 1, 0};

  if (!c->field) return;
  f->on = PETSC_TRUE;
  if (c->field == 1) f->npatch = 2, f->patch[0] = rz[0], f->patch[1] = rz[1];
  else if (c->field == 2)
    for (int i = 0; i < 4; i++) f->patch[f->npatch++] = cart[i];
  else f->npatch = 1, f->patch[0] = zero;
}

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

/* One case at spacing h: the scene, grid, model, phi, the perturbation eta, and the derivatives. */
typedef struct {
  Scene       s;
  Model        m;
  Derivatives dv;
  Energies    e;
  Vec         phi, eta, tmp;
} Fixture;

static PetscErrorCode SceneOfCase(const Case *c, PetscReal h, Scene *s)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(s, sizeof *s));
  s->geometry = c->dim == 2 ? GEOM_AXISYMMETRIC : GEOM_CARTESIAN;
  s->dim = c->dim, s->fd = FD_C4, s->kG = c->kG, s->m = c->m;
  s->quadrature = QUAD_CORRECTED;
  for (int d = 0; d < 3; d++) {
    s->domain[d] = d < c->dim ? c->L[d] : 1;
    s->cells[d]  = d < c->dim ? (PetscInt)(c->L[d] / h + 0.5) : 1;
    s->symmetry[d] = c->sym[d];
  }
  s->nshapes = 1;
  s->shapes[0].type = c->type, s->shapes[0].length = c->length, s->shapes[0].axis = c->dim == 2 ? 1 : 2;
  s->shapes[0].radius[0] = c->radius[0], s->shapes[0].radius[1] = c->radius[1];
  for (int d = 0; d < 3; d++) s->shapes[0].center[d] = c->center[d];
  if (c->walls) {
    Walls *w = &s->walls;
    w->on = PETSC_TRUE, w->W = 0.01, w->range = 4, w->gap = 1, w->stiffness = 0.3;
    if (c->walls == 1) w->solid[c->dim - 1][0] = PETSC_TRUE;
    else {
      w->nsub = 1, w->sub[0].type = SUBSTRATE_SPHERE;
      w->sub[0].body.type = SHAPE_SPHERE, w->sub[0].body.radius[0] = 2; /* centred at the origin */
    }
  }
  KGPatches(c, s);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* M is not to be moved once created: its model points at its grid and differences. */
static PetscErrorCode FixtureCreateFrom(Fixture *M)
{
  PetscFunctionBeginUser;
  for (int d = 0; d < 3; d++) M->s.layout[d] = world_layout[d];
  PetscCall(ModelCreate(PETSC_COMM_WORLD, &M->s, &M->m));
  PetscCall(DerivativesCreate(&M->m.em, &M->dv));
  PetscCall(DMCreateGlobalVector(M->m.g.da, &M->phi));
  PetscCall(VecDuplicate(M->phi, &M->eta));
  PetscCall(VecDuplicate(M->phi, &M->tmp));
  PetscCall(ShapesFillField(&M->s, &M->m.g, M->phi));
  PetscCall(Perturbation(&M->m.g, M->phi, M->eta));
  PetscCall(DerivativesEvaluate(&M->m.em, M->phi, &M->dv, &M->e));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The case's scene at spacing h. */
static PetscErrorCode FixtureCreate(const Case *c, PetscReal h, Fixture *M)
{
  PetscFunctionBeginUser;
  PetscCall(SceneOfCase(c, h, &M->s));
  PetscCall(FixtureCreateFrom(M));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode FixtureDestroy(Fixture *M)
{
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&M->phi));
  PetscCall(VecDestroy(&M->eta));
  PetscCall(VecDestroy(&M->tmp));
  PetscCall(DerivativesDestroy(&M->dv));
  PetscCall(ModelDestroy(&M->m));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* d/de of E, A and V along phi + e eta at e = 0, by the fourth-order difference of step eps:
 * exact for a quartic in e (A, E_G, V), O(eps^4) for E_B (a sextic). */
static PetscErrorCode DirectionalDerivative(Fixture *M, PetscReal eps, Energies *d)
{
  const PetscReal w[4] = {1, -8, 8, -1}, st[4] = {-2, -1, 1, 2};
  Energies        ep;

  PetscFunctionBeginUser;
  d->E = d->A = d->V = 0;
  for (int q = 0; q < 4; q++) {
    PetscCall(VecWAXPY(M->tmp, st[q] * eps, M->eta, M->phi));
    PetscCall(EnergyEvaluate(&M->m.em, M->tmp, &ep));
    d->E += w[q] * ep.E, d->A += w[q] * ep.A, d->V += w[q] * ep.V;
  }
  d->E /= 12 * eps, d->A /= 12 * eps, d->V /= 12 * eps;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Relative gap |dE/de - <mu, eta>| / |<mu, eta>| at spacing h. */
static PetscErrorCode Gap(const Case *c, PetscReal h, PetscReal *gap)
{
  Fixture     M;
  Energies  d;
  PetscReal mueta;

  PetscFunctionBeginUser;
  PetscCall(FixtureCreate(c, h, &M));
  PetscCall(ModelInner(&M.m.em, M.dv.muE, M.eta, &mueta));
  PetscCall(DirectionalDerivative(&M, 1e-3, &d));
  *gap = PetscAbsReal(d.E - mueta) / PetscAbsReal(mueta);
  PetscCall(FixtureDestroy(&M));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestGradient(void)
{
  PetscFunctionBeginUser;
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    PetscReal gap[3];
    for (int r = 0; r < 3; r++) PetscCall(Gap(&cases[c], 0.5 / (1 << r), &gap[r]));
    PetscReal p1 = PetscLog2Real(gap[0] / gap[1]), p2 = PetscLog2Real(gap[1] / gap[2]);
    Check((PetscBool)(PetscMin(p1, p2) >= 3.8 && gap[2] < 1e-4), "gradient %-44s gap |dE - <mu,eta>| / |<mu,eta>| = %.2e %.2e %.2e at h = 1/2, 1/4, 1/8, orders %.2f %.2f (need >= 3.8, last < 1e-4)", cases[c].name, (double)gap[0], (double)gap[1], (double)gap[2], (double)p1, (double)p2);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* At one spacing: the relative gaps of <dA/dphi, eta> and <1/2, eta> from dA/de and dV/de, V's
 * round-off scale, and how far EnergyAreaVolume (the projection's A and V) is from EnergyEvaluate. */
typedef struct {
  PetscReal A, V, Vround, agree;
} AreaVolumeGap;

/* A(phi + e eta) is a quartic in e and V linear, so the difference in e is exact for any step:
 * a step of 1 keeps the differences of the sums well above their round-off. The sums' round-off,
 * a random walk over N cells, sets V's gap at about sqrt(N) u V / |dV/de|. */
static PetscErrorCode AreaVolumeGaps(const Case *c, PetscReal h, AreaVolumeGap *gap)
{
  Fixture     M;
  Energies  d;
  PetscReal gAeta, heta, A, V, X[3], N;

  PetscFunctionBeginUser;
  PetscCall(FixtureCreate(c, h, &M));
  PetscCall(ModelInner(&M.m.em, M.dv.gA, M.eta, &gAeta));
  PetscCall(VecSet(M.tmp, 0.5));
  PetscCall(ModelInner(&M.m.em, M.tmp, M.eta, &heta));
  PetscCall(EnergyAreaVolume(&M.m.em, M.phi, &A, &V, X));
  gap->agree = PetscMax(PetscAbsReal(A - M.e.A) / M.e.A, PetscAbsReal(V - M.e.V) / M.e.V);
  /* the first moments, relative to V times the box's size (a centroid near 0 has a small X) */
  for (PetscInt d = 0; d < 3; d++) gap->agree = PetscMax(gap->agree, PetscAbsReal(X[d] - M.e.X[d]) / (M.e.V * M.s.domain[PetscMin(d, M.s.dim - 1)]));
  PetscCall(DirectionalDerivative(&M, 1.0, &d));
  N           = (PetscReal)M.s.cells[0] * M.s.cells[1] * M.s.cells[2];
  gap->A      = PetscAbsReal(d.A - gAeta) / PetscAbsReal(gAeta);
  gap->V      = PetscAbsReal(d.V - heta) / PetscAbsReal(heta);
  gap->Vround = PetscSqrtReal(N) * PETSC_MACHINE_EPSILON * M.e.V / PetscAbsReal(heta);
  PetscCall(FixtureDestroy(&M));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* gA takes the Laplacian from the compact D2 (and D1_r / r in r-z) where the discrete A's exact
 * gradient has W^-1 D1^T W D1 (W: the weights): two fourth-order approximations of one operator,
 * so the gap must shrink at order 4 (measured 4.04 to 4.24; the bar 3.9 allows for the approach to
 * the asymptote). V's gap is round-off only (measured at most 0.54 of its scale), and the two
 * evaluations of A and V are the same sums in the same order (measured 0; reordered, they would
 * differ by about sqrt(N) u, below 1e-12 on these grids). */
static PetscErrorCode TestAreaVolume(void)
{
  PetscFunctionBeginUser;
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    AreaVolumeGap g[3];
    PetscReal     vr = 0, ag = 0;
    for (int r = 0; r < 3; r++) {
      PetscCall(AreaVolumeGaps(&cases[c], 0.5 / (1 << r), &g[r]));
      vr = PetscMax(vr, g[r].V / g[r].Vround), ag = PetscMax(ag, g[r].agree);
    }
    PetscReal p1 = PetscLog2Real(g[0].A / g[1].A), p2 = PetscLog2Real(g[1].A / g[2].A);
    Check((PetscBool)(PetscMin(p1, p2) >= 3.9 && g[2].A < 5e-5), "area   %-44s gap |dA - <gA,eta>| / |<gA,eta>| = %.2e %.2e %.2e at h = 1/2, 1/4, 1/8, orders %.2f %.2f (need >= 3.9, last < 5e-5)", cases[c].name, (double)g[0].A, (double)g[1].A, (double)g[2].A, (double)p1, (double)p2);
    Check((PetscBool)(vr < 2), "volume %-44s gap |dV - <1/2,eta>| / |<1/2,eta>| = %.2e %.2e %.2e, at most %.2f of the round-off scale sqrt(N) u V / |<1/2,eta>| (need < 2)", cases[c].name, (double)g[0].V, (double)g[1].V, (double)g[2].V, (double)vr);
    Check((PetscBool)(ag < 1e-12), "A,V,X %-44s EnergyAreaVolume against EnergyEvaluate: relative difference at most %.2e (need < 1e-12)", cases[c].name, (double)ag);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* E_n = E_inf + a exp(-n dt / tau) for n < N. */
typedef struct {
  PetscReal Einf, a, tau, dt;
  PetscInt  N;
} Decay;

static PetscReal DecayE(const Decay *c, PetscInt n)
{
  return c->Einf + c->a * PetscExpReal(-(PetscReal)n * c->dt / c->tau);
}

static void DecayHistory(const Decay *c, EnergyHistory *h)
{
  EnergyHistoryInit(h);
  for (PetscInt n = 0; n < c->N; n++) EnergyHistoryAdd(h, DecayE(c, n));
}

/* Aitken's estimate is exact for a pure exponential, so its error is the round-off of the samples
 * it differences: u |E| / d1 in d1 (d1 = E[last - k] - E[last]), amplified by 1 / (1 - q) in
 * q / (1 - q) and by 1 / |log q| ~ 1 / (1 - q) in tau; the bar is 10 times that scale (one ulp of
 * each sample and the three-sample propagation give up to ~6). The decays take in a stride of 2
 * and of 8 (N > 1024, with the newest sample not stored: the estimate is that of the last stored
 * one), a negative E (rel is relative to |E|), tau 25 times the run (q near 1), and the shortest
 * history with an estimate (20 samples: window 2). */
static PetscErrorCode TestEnergyToGoDecays(void)
{
  const Decay decays[] = {
    {2, 1, 5, 0.01, 300},
    {-1, 0.5, 2, 0.05, 200},
    {3, 2, 100, 0.1, 1501},
    {1, 1, 1000, 0.1, 5000},
    {1, 1, 500, 0.02, 1000},
    {2, 1, 5, 0.1, 20},
  };

  PetscFunctionBeginUser;
  for (size_t c = 0; c < sizeof decays / sizeof decays[0]; c++) {
    const Decay  *D = &decays[c];
    EnergyHistory h;
    PetscReal     rel, tau;
    DecayHistory(D, &h);
    PetscBool ok = EnergyToGo(&h, D->dt, &rel, &tau);
    PetscInt  ns = h.stride * (h.n - 1), k = h.n / 10;
    PetscReal E = DecayE(D, ns), exact = (E - D->Einf) / PetscAbsReal(E);
    PetscReal q = PetscExpReal(-(PetscReal)(k * h.stride) * D->dt / D->tau), d1 = (E - D->Einf) * (1 / q - 1);
    PetscReal scale = PETSC_MACHINE_EPSILON * PetscAbsReal(E) / d1 / (1 - q);
    PetscReal erel = PetscAbsReal(rel / exact - 1), etau = PetscAbsReal(tau / D->tau - 1);
    Check((PetscBool)(ok && erel < 10 * scale && etau < 10 * scale), "energy_to_go decay E_inf %g a %g tau %g dt %g N %d (stride %d, last stored step %d): rel %.6e against %.6e, error %.2e; tau %.6g, error %.2e (need PETSC_TRUE, errors < 10 x round-off scale %.2e)", (double)D->Einf, (double)D->a, (double)D->tau, (double)D->dt, (int)D->N, (int)h.stride, (int)ns, (double)rel, (double)exact, (double)erel, (double)tau, (double)etau, (double)scale);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* E_n = 1 - 0.5 exp(-n / 100) cos(pi n / P + 0.3), with P the window k = N / 10: the three samples
 * alternate about 1, and the newest is below, so d1 > 0 and only d2 > d1 can refuse it. */
static void Oscillating(PetscInt N, EnergyHistory *h)
{
  EnergyHistoryInit(h);
  for (PetscInt n = 0; n < N; n++) EnergyHistoryAdd(h, 1 - 0.5 * PetscExpReal(-0.01 * n) * PetscCosReal(PETSC_PI * n / (N / 10) + 0.3));
}

/* d1 and d2 of EnergyToGo, to show which of its tests a history meets (n >= 3). */
static void Increments(const EnergyHistory *h, PetscReal *d1, PetscReal *d2)
{
  PetscInt k = PetscMax(h->n / 10, 1), last = h->n - 1;
  *d1 = h->E[last - k] - h->E[last], *d2 = h->E[last - 2 * k] - h->E[last - k];
}

static void CheckRefused(const char *what, const EnergyHistory *h, PetscReal dt)
{
  PetscReal rel, tau, d1, d2;
  PetscBool ok = EnergyToGo(h, dt, &rel, &tau);
  Increments(h, &d1, &d2);
  Check((PetscBool)!ok, "energy_to_go %s: %s, d1 %.2e d2 %.2e (need PETSC_FALSE)", what, ok ? "PETSC_TRUE" : "PETSC_FALSE", (double)d1, (double)d2);
}

static void CheckNothingToGo(const char *what, const EnergyHistory *h, PetscReal dt)
{
  PetscReal rel, tau;
  PetscBool ok = EnergyToGo(h, dt, &rel, &tau);
  Check((PetscBool)(ok && rel == 0 && tau == 0), "energy_to_go %s: %s, rel %g, tau %g (need PETSC_TRUE, 0, 0)", what, ok ? "PETSC_TRUE" : "PETSC_FALSE", (double)rel, (double)tau);
}

/* The histories that must not give an estimate (the 20-sample decay, window 2, is among the
 * decays above), and the two at round-off that must give 0. */
static void TestEnergyToGoRefusals(void)
{
  const Decay   rising = {1, -0.5, 5, 0.1, 200}, faster = {2, -0.01, -5, 0.1, 200}, shortd = {2, 1, 5, 0.1, 19};
  const Decay   flat = {3, 0, 1, 0.1, 200}, done = {1, 1, 1, 1, 200};
  EnergyHistory h;

  DecayHistory(&rising, &h), CheckRefused("rising E = 1 - 0.5 exp(-t/5)", &h, rising.dt);
  DecayHistory(&faster, &h), CheckRefused("falling ever faster E = 2 - 0.01 exp(t/5)", &h, faster.dt);
  Oscillating(200, &h), CheckRefused("oscillating with half-period the window", &h, 0.1);
  DecayHistory(&shortd, &h), CheckRefused("a decay of 19 samples (window 1)", &h, shortd.dt);
  DecayHistory(&flat, &h), CheckNothingToGo("constant E = 3", &h, flat.dt);
  DecayHistory(&done, &h), CheckNothingToGo("decayed to round-off E = 1 + exp(-n), 200 steps", &h, done.dt);
}

/* ResidualToGo on r_n = q^n, E_n = E_inf + c q^n: |dE| is largest at the window's first step,
 * so the estimate is c q^(n - W + 1) / |E_n| with W = max(20, n/10) steps (stride 1: n <= 1024),
 * the true remainder c q^n / |E_n| times q^(1 - W): cautious by design. With the stride doubled
 * (n > 1024) the window's edges fall on samples, so only the bracket is checked there. */
static void TestResidualToGo(void)
{
  const PetscReal q = 0.995, c = 0.3, Einf = 1.2;
  const PetscInt  Ns[3] = {300, 1000, 5000};

  for (int t = 0; t < 3; t++) {
    ResidualHistory h;
    PetscInt        N = Ns[t], W = PetscMax(20, N / 10);
    PetscReal       est, En = Einf + c * PetscPowReal(q, N), exact = c * PetscPowReal(q, N - W + 1) / En, truth = c * PetscPowReal(q, N) / En;
    ResidualHistoryInit(&h);
    for (PetscInt n = 1; n <= N; n++) ResidualHistoryAdd(&h, PetscPowReal(q, n), c * (PetscPowReal(q, n) - PetscPowReal(q, n - 1)));
    PetscBool ok = ResidualToGo(&h, En, &est);
    if (N <= RESIDUAL_HISTORY) Check((PetscBool)(ok && PetscAbsReal(est / exact - 1) < 1e-12), "ResidualToGo, q = %g, %d steps: estimate %.6e, exact %.6e (rel. diff %.1e, need < 1e-12: q^n round-off); true remainder %.3e", (double)q, (int)N, (double)est, (double)exact, (double)PetscAbsReal(est / exact - 1), (double)truth);
    else Check((PetscBool)(ok && est >= truth && est <= truth * PetscPowReal(q, -2.0 * W)), "ResidualToGo, q = %g, %d steps (stride %d): estimate %.3e within [true %.3e, true q^-2W %.3e]", (double)q, (int)N, (int)h.stride, (double)est, (double)truth, (double)(truth * PetscPowReal(q, -2.0 * W)));
  }
  /* a residual that does not fall, or a history of 20 steps, gives no estimate: not steady */
  ResidualHistory h;
  PetscReal       est;
  ResidualHistoryInit(&h);
  for (PetscInt n = 1; n <= 200; n++) ResidualHistoryAdd(&h, 1e-6 * (1 + 1e-3 * n), 1e-12);
  Check((PetscBool)!ResidualToGo(&h, 1.0, &est), "ResidualToGo: a residual that grows gives no estimate (refused)");
  ResidualHistoryInit(&h);
  for (PetscInt n = 1; n <= 20; n++) ResidualHistoryAdd(&h, PetscPowReal(0.5, n), 1e-12);
  Check((PetscBool)!ResidualToGo(&h, 1.0, &est), "ResidualToGo: 20 steps are too few to tell (refused)");
}

static PetscErrorCode TestEnergyToGo(void)
{
  PetscFunctionBeginUser;
  PetscCall(TestEnergyToGoDecays());
  TestEnergyToGoRefusals();
  TestResidualToGo();
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Solve A x = b (n <= 5) for b = A x_true with a copy of A; the backward error
 * |b - A x|_inf / (|A|_inf |x|_inf) and the forward error |x - x_true|_inf / |x_true|_inf. */
static void SolveKnown(PetscInt n, const PetscReal *A, const PetscReal *xt, PetscBool *ok, PetscReal *back, PetscReal *fwd)
{
  PetscReal M[25], x[5], Anorm = 0, r = 0, xn = 0, e = 0, xtn = 0;

  for (PetscInt i = 0; i < n; i++) {
    x[i] = 0;
    for (PetscInt j = 0; j < n; j++) x[i] += A[i * n + j] * xt[j];
  }
  for (PetscInt i = 0; i < n * n; i++) M[i] = A[i];
  *ok = AndersonSolveSmall(n, M, x);
  for (PetscInt i = 0; i < n; i++) {
    PetscReal ri = 0, ai = 0;
    for (PetscInt j = 0; j < n; j++) ri += A[i * n + j] * (x[j] - xt[j]), ai += PetscAbsReal(A[i * n + j]);
    r = PetscMax(r, PetscAbsReal(ri)), Anorm = PetscMax(Anorm, ai), xn = PetscMax(xn, PetscAbsReal(x[i]));
    e = PetscMax(e, PetscAbsReal(x[i] - xt[i])), xtn = PetscMax(xtn, PetscAbsReal(xt[i]));
  }
  *back = r / (Anorm * xn), *fwd = e / xtn;
}

/* The forward error is bounded by cond_inf(A) u at a backward error of u: cond_inf is 26.8 for
 * Lehmer's 5x5 min(i,j)/max(i,j) and 943656 for Hilbert's 5x5 (both from the exact inverses).
 * Elimination without pivoting on an SPD matrix has a backward error of order n u. */
static PetscErrorCode TestAndersonSolve(void)
{
  const PetscReal xt[5] = {1, -2, 3, -4, 5}, u = PETSC_MACHINE_EPSILON;
  PetscReal       lehmer[25], hilbert[25], back, fwd;
  PetscBool       ok;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < 5; i++)
    for (PetscInt j = 0; j < 5; j++) {
      lehmer[i * 5 + j]  = (PetscReal)(PetscMin(i, j) + 1) / (PetscMax(i, j) + 1);
      hilbert[i * 5 + j] = 1.0 / (i + j + 1);
    }
  SolveKnown(5, lehmer, xt, &ok, &back, &fwd);
  Check((PetscBool)(ok && back < 5 * u && fwd < 26.8 * u), "anderson solve Lehmer 5x5: backward error %.2e, forward error %.2e (need PETSC_TRUE, < 5 u = %.1e, < cond u = %.1e)", (double)back, (double)fwd, (double)(5 * u), (double)(26.8 * u));
  SolveKnown(5, hilbert, xt, &ok, &back, &fwd);
  Check((PetscBool)(ok && back < 5 * u && fwd < 943656 * u), "anderson solve Hilbert 5x5: backward error %.2e, forward error %.2e (need PETSC_TRUE, < 5 u = %.1e, < cond u = %.1e)", (double)back, (double)fwd, (double)(5 * u), (double)(943656 * u));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* DenseSolve (the multipliers' blocks, base/dense.h) pivots: a nonsymmetric 3 x 3 whose first
 * pivot is 0 (no elimination without row exchanges solves it) to a backward error of order n u,
 * and an exactly singular one refused. */
static PetscErrorCode TestDenseSolve(void)
{
  const PetscReal u = PETSC_MACHINE_EPSILON, A[9] = {0, 2, 1, 3, -1, 4, 1, 5, -2}, xt[3] = {1, -2, 3};
  PetscReal       M[9], b[3], sing[9] = {1, 2, 3, 2, 4, 6, 1, 0, 1}, r = 0, an = 0;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < 3; i++) {
    b[i] = 0;
    for (PetscInt j = 0; j < 3; j++) b[i] += A[i * 3 + j] * xt[j], M[i * 3 + j] = A[i * 3 + j];
  }
  PetscBool ok = DenseSolve(3, M, b);
  for (PetscInt i = 0; i < 3; i++) {
    PetscReal ri = 0, ai = 0;
    for (PetscInt j = 0; j < 3; j++) ri += A[i * 3 + j] * (b[j] - xt[j]), ai += PetscAbsReal(A[i * 3 + j]);
    r = PetscMax(r, PetscAbsReal(ri)), an = PetscMax(an, ai);
  }
  r /= an * 3; /* |x|_inf = 3 */
  Check((PetscBool)(ok && r < 3 * u), "dense solve, first pivot 0: backward error %.2e (need PETSC_TRUE, < 3 u = %.1e)", (double)r, (double)(3 * u));
  PetscReal x[3] = {1, 1, 1};
  ok = DenseSolve(3, sing, x);
  Check((PetscBool)!ok, "dense solve, rows 1 and 2 dependent: %s (need PETSC_FALSE)", ok ? "PETSC_TRUE" : "PETSC_FALSE");
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Matrices that are not positive definite, with the pivot that is not positive: first, second
 * (exactly 0: the Gram matrix of two equal differences, unshifted), second (negative), last (of
 * five, after four positive), and a NaN (which a test "pivot <= 0" would let through). */
static PetscErrorCode TestAndersonBreakdown(void)
{
  PetscReal zero[4] = {0, 1, 1, 1}, equal[4] = {1, 1, 1, 1}, indef[4] = {1, 2, 2, 1}, nan[4] = {NAN, 0, 0, 1};
  PetscReal lehmer[25], M[25], b[5] = {1, 1, 1, 1, 1};
  struct {
    const char *name;
    PetscInt    n;
    PetscReal  *A;
  } bad[] = {
    {"[[0, 1], [1, 1]] (first pivot 0)", 2, zero},
    {"[[1, 1], [1, 1]] (second pivot 0)", 2, equal},
    {"[[1, 2], [2, 1]] (second pivot -3)", 2, indef},
    {"Lehmer 5x5, A_55 less twice its last pivot (last pivot < 0)", 5, lehmer},
    {"[[NaN, 0], [0, 1]]", 2, nan},
  };

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < 25; i++) lehmer[i] = M[i] = (PetscReal)(PetscMin(i / 5, i % 5) + 1) / (PetscMax(i / 5, i % 5) + 1);
  PetscCheck(AndersonSolveSmall(5, M, b), PETSC_COMM_SELF, PETSC_ERR_PLIB, "the Lehmer matrix is SPD");
  lehmer[24] -= 2 * M[24]; /* M[24] is the last pivot after elimination */
  for (size_t c = 0; c < sizeof bad / sizeof bad[0]; c++) {
    PetscReal x[5] = {1, 1, 1, 1, 1};
    for (PetscInt i = 0; i < bad[c].n * bad[c].n; i++) M[i] = bad[c].A[i];
    PetscBool ok = AndersonSolveSmall(bad[c].n, M, x);
    Check((PetscBool)!ok, "anderson solve %s: %s (need PETSC_FALSE)", bad[c].name, ok ? "PETSC_TRUE" : "PETSC_FALSE");
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* x -> G x + b with G = Q diag(d) Q, Q = I - 2 u u^T (|u| = 1): symmetric, not diagonal, with
 * the eigenvalues d; b is set so that the fixed point is xs. */
typedef struct {
  Vec u, d, xs, b;
} LinearMap;

#define MAP_N 20

static PetscErrorCode Reflect(const LinearMap *L, Vec x)
{
  PetscScalar ux;

  PetscFunctionBeginUser;
  PetscCall(VecDot(x, L->u, &ux));
  PetscCall(VecAXPY(x, -2 * ux, L->u));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* y = G y. */
static PetscErrorCode MapLinear(const LinearMap *L, Vec y)
{
  PetscFunctionBeginUser;
  PetscCall(Reflect(L, y));
  PetscCall(VecPointwiseMult(y, L->d, y));
  PetscCall(Reflect(L, y));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* x = G x + b: the step. */
static PetscErrorCode MapApply(const LinearMap *L, Vec x)
{
  PetscFunctionBeginUser;
  PetscCall(MapLinear(L, x));
  PetscCall(VecAXPY(x, 1.0, L->b));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* G's eigenvalues are d; u is a generic direction, so that G is not diagonal. */
static PetscErrorCode MapCreate(const PetscReal *d, LinearMap *L)
{
  PetscReal unorm;

  PetscFunctionBeginUser;
  PetscCall(VecCreateSeq(PETSC_COMM_SELF, MAP_N, &L->u));
  PetscCall(VecDuplicate(L->u, &L->d));
  PetscCall(VecDuplicate(L->u, &L->xs));
  PetscCall(VecDuplicate(L->u, &L->b));
  for (PetscInt i = 0; i < MAP_N; i++) {
    PetscCall(VecSetValue(L->u, i, 1 + 0.1 * i, INSERT_VALUES));
    PetscCall(VecSetValue(L->d, i, d[i], INSERT_VALUES));
    PetscCall(VecSetValue(L->xs, i, 1 + PetscSinReal((PetscReal)i), INSERT_VALUES));
  }
  for (int v = 0; v < 3; v++) {
    Vec w = v == 0 ? L->u : v == 1 ? L->d : L->xs;
    PetscCall(VecAssemblyBegin(w));
    PetscCall(VecAssemblyEnd(w));
  }
  PetscCall(VecNormalize(L->u, &unorm));
  PetscCall(VecCopy(L->xs, L->b));
  PetscCall(MapLinear(L, L->b));
  PetscCall(VecAYPX(L->b, -1.0, L->xs)); /* b = xs - G xs */
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode MapDestroy(LinearMap *L)
{
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&L->u));
  PetscCall(VecDestroy(&L->d));
  PetscCall(VecDestroy(&L->xs));
  PetscCall(VecDestroy(&L->b));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* |x - xs| / |xs|. */
static PetscErrorCode MapError(const LinearMap *L, Vec x, Vec work, PetscReal *err)
{
  PetscReal xn;

  PetscFunctionBeginUser;
  PetscCall(VecWAXPY(work, -1.0, L->xs, x));
  PetscCall(VecNorm(work, NORM_2, err));
  PetscCall(VecNorm(L->xs, NORM_2, &xn));
  *err /= xn;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Iterate from x = 0 with Anderson of this depth (0: plain) until the error is below tol or for
 * at most maxit steps; the steps taken, the error reached and Anderson's restarts. */
static PetscErrorCode MapIterate(const LinearMap *L, PetscInt depth, PetscReal tol, PetscInt maxit, PetscInt *its, PetscReal *err, PetscInt *restarts)
{
  Anderson a;
  Vec      x, work;

  PetscFunctionBeginUser;
  PetscCall(VecDuplicate(L->u, &x));
  PetscCall(VecDuplicate(L->u, &work));
  PetscCall(VecSet(x, 0));
  PetscCall(AndersonCreate(x, depth, &a));
  PetscCall(MapError(L, x, work, err));
  for (*its = 0; *its < maxit && *err >= tol; ++*its) {
    PetscCall(AndersonBegin(&a, x));
    PetscCall(MapApply(L, x));
    PetscCall(AndersonMix(&a, x));
    PetscCall(MapError(L, x, work, err));
  }
  *restarts = a.restarts;
  PetscCall(AndersonDestroy(&a));
  PetscCall(VecDestroy(&x));
  PetscCall(VecDestroy(&work));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Anderson against the plain iteration from x = 0 to an error 1e-10 of the fixed point: the plain
 * one must still be far (7 orders) after as many steps, and need ten times as many or more. */
static PetscErrorCode AndersonAgainstPlain(const char *name, const PetscReal *d, PetscInt depth, PetscInt bar)
{
  LinearMap L;
  PetscInt  its, pits, r, pr;
  PetscReal err, perr, pfar;

  PetscFunctionBeginUser;
  PetscCall(MapCreate(d, &L));
  PetscCall(MapIterate(&L, depth, 1e-10, 100000, &its, &err, &r));
  PetscCall(MapIterate(&L, 0, 0, its, &pits, &pfar, &pr));
  PetscCall(MapIterate(&L, 0, 1e-10, 100000, &pits, &perr, &pr));
  Check((PetscBool)(err < 1e-10 && its <= bar && pfar > 1e-3 && pits > 10 * its), "anderson mix %s, depth %d: error |x - x*| / |x*| %.1e after %d steps (%d restarts); plain iteration %.2e after as many, 1e-10 after %d (need < 1e-10 within %d steps; plain > 1e-3 and > 10 times the steps)", name, (int)depth, (double)err, (int)its, (int)r, (double)pfar, (int)pits, (int)bar);
  PetscCall(MapDestroy(&L));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Four slow modes (0.999 to 0.99: the plain iteration needs ~2e4 steps), and the other sixteen
 * either at one eigenvalue or at -0.5 and 0.05 to 0.9. With five distinct eigenvalues, depth 5
 * spans the error's Krylov space: about 6 steps in exact arithmetic, 17 measured (the differences
 * grow nearly dependent and the Gram shift 1e-12 trace then slows it: 4 steps stall at 1.3e-9).
 * With depth 20 = n Anderson is GMRES (Walker & Ni): about n + 1 = 21 steps in exact arithmetic,
 * 29 measured (23 with the shift set to 0).
 * With depth 5 and the spread spectrum the window truncates the Krylov space: 1415 steps measured,
 * still 13 times fewer than plain. The bars are about 1.3 to 1.5 times the measured counts. */
static PetscErrorCode TestAndersonMap(void)
{
  PetscReal clustered[MAP_N] = {0.999, 0.998, 0.995, 0.99}, spread[MAP_N] = {0.999, 0.998, 0.995, 0.99, -0.5};

  PetscFunctionBeginUser;
  for (PetscInt i = 4; i < MAP_N; i++) clustered[i] = 0.5;
  for (PetscInt i = 5; i < MAP_N; i++) spread[i] = 0.05 + 0.85 * (i - 5) / (MAP_N - 6);
  PetscCall(AndersonAgainstPlain("x -> G x + b, 20 entries, eigenvalues 0.999 0.998 0.995 0.99 and 0.5 (x16)", clustered, 5, 25));
  PetscCall(AndersonAgainstPlain("x -> G x + b, 20 entries, eigenvalues 0.999 0.998 0.995 0.99 -0.5, 0.05 to 0.9 (x15)", spread, 20, 40));
  PetscCall(AndersonAgainstPlain("x -> G x + b, 20 entries, eigenvalues 0.999 0.998 0.995 0.99 -0.5, 0.05 to 0.9 (x15)", spread, 5, 1800));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Relative gaps of the second variation from the central difference of mu and dA/dphi along
 * eta with step e: || (g(phi + e eta) - g(phi - e eta)) / 2e - H eta || / || H eta ||. */
static PetscErrorCode HessianGap(Fixture *M, Vec Hmu, Vec HgA, PetscReal e, PetscReal gap[2])
{
  Vec       fd[2], an[2] = {Hmu, HgA};
  Energies  en;
  PetscReal nn, dd;

  PetscFunctionBeginUser;
  for (int k = 0; k < 2; k++) PetscCall(VecDuplicate(M->phi, &fd[k]));
  for (int q = 0; q < 2; q++) {
    PetscCall(VecWAXPY(M->tmp, q ? -e : e, M->eta, M->phi));
    PetscCall(DerivativesEvaluate(&M->m.em, M->tmp, &M->dv, &en));
    PetscCall(VecAXPY(fd[0], q ? -1 / (2 * e) : 1 / (2 * e), M->dv.muE));
    PetscCall(VecAXPY(fd[1], q ? -1 / (2 * e) : 1 / (2 * e), M->dv.gA));
  }
  for (int k = 0; k < 2; k++) {
    PetscCall(VecAXPY(fd[k], -1.0, an[k]));
    PetscCall(ModelInner(&M->m.em, fd[k], fd[k], &dd));
    PetscCall(ModelInner(&M->m.em, an[k], an[k], &nn));
    gap[k] = PetscSqrtReal(dd / nn);
    PetscCall(VecDestroy(&fd[k]));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The second variation against central differences of mu and dA/dphi (a quartic and cubic in
 * e plus the exact linear part: the gap is O(e^2)), in r-z and 3D, with and without k_G and m,
 * shapes on walls and the axis: the gap must fall at order 2 in e down to e = 1e-3. */
static PetscErrorCode HessianCase(const Case *cs);

static PetscErrorCode TestHessian(void)
{
  PetscFunctionBeginUser;
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) PetscCall(HessianCase(&cases[c]));
  for (size_t c = 0; c < sizeof wall_cases / sizeof wall_cases[0]; c++) PetscCall(HessianCase(&wall_cases[c]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode HessianCase(const Case *cs)
{
  PetscFunctionBeginUser;
  {
    Fixture           M;
    SecondVariation sv;
    Vec             Hmu, HgA;
    PetscReal       gap[3][2], e[3] = {4e-3, 2e-3, 1e-3};
    PetscCall(FixtureCreate(cs, 0.5, &M));
    PetscCall(SecondVariationCreate(&M.m.em, &sv));
    PetscCall(VecDuplicate(M.phi, &Hmu));
    PetscCall(VecDuplicate(M.phi, &HgA));
    PetscCall(SecondVariationSetBase(&sv, M.phi));
    PetscCall(SecondVariationApply(&sv, M.eta, Hmu, HgA));
    for (int r = 0; r < 3; r++) PetscCall(HessianGap(&M, Hmu, HgA, e[r], gap[r]));
    for (int k = 0; k < 2; k++) {
      PetscReal p1 = PetscLog2Real(gap[0][k] / gap[1][k]), p2 = PetscLog2Real(gap[1][k] / gap[2][k]);
      Check((PetscBool)(PetscMin(p1, p2) >= 1.9 && gap[2][k] < 1e-4), "hessian %-44s %s: |FD - H eta| / |H eta| = %.2e %.2e %.2e at e = 4e-3, 2e-3, 1e-3, orders %.2f %.2f (need >= 1.9, last < 1e-4)", cs->name, k ? "d(dA/dphi)" : "d mu      ", (double)gap[0][k], (double)gap[1][k], (double)gap[2][k], (double)p1, (double)p2);
    }
    PetscCall(VecDestroy(&Hmu));
    PetscCall(VecDestroy(&HgA));
    PetscCall(SecondVariationDestroy(&sv));
    PetscCall(FixtureDestroy(&M));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A part of the second variation (the model M minus the same model M0 without that part, on the
 * same phi) against central differences of that part of mu along eta, at e = 4e-3, 2e-3, 1e-3:
 * the relative gaps, which fall at order 2 (mu's part is a cubic in e plus the linear part). */
static PetscErrorCode PartHessianGaps(Fixture *M, Fixture *M0, PetscReal hgap[3])
{
  SecondVariation sv, sv0;
  Vec             H, fd, t;
  PetscReal       e[3] = {4e-3, 2e-3, 1e-3}, nn, dd;

  PetscFunctionBeginUser;
  PetscCall(SecondVariationCreate(&M->m.em, &sv));
  PetscCall(SecondVariationCreate(&M0->m.em, &sv0));
  PetscCall(VecDuplicate(M->phi, &H));
  PetscCall(VecDuplicate(M->phi, &fd));
  PetscCall(VecDuplicate(M->phi, &t));
  PetscCall(SecondVariationSetBase(&sv, M->phi));
  PetscCall(SecondVariationSetBase(&sv0, M0->phi));
  PetscCall(SecondVariationApply(&sv, M->eta, H, NULL));
  PetscCall(SecondVariationApply(&sv0, M0->eta, t, NULL));
  PetscCall(VecAXPY(H, -1.0, t));
  for (int r = 0; r < 3; r++) {
    Energies en;
    PetscCall(VecSet(fd, 0));
    for (int q = 0; q < 2; q++) {
      PetscReal sgn = q ? -1 : 1;
      PetscCall(VecWAXPY(M->tmp, sgn * e[r], M->eta, M->phi));
      PetscCall(DerivativesEvaluate(&M->m.em, M->tmp, &M->dv, &en));
      PetscCall(DerivativesEvaluate(&M0->m.em, M->tmp, &M0->dv, &en));
      PetscCall(VecAXPY(fd, sgn / (2 * e[r]), M->dv.muE));
      PetscCall(VecAXPY(fd, -sgn / (2 * e[r]), M0->dv.muE));
    }
    PetscCall(VecAXPY(fd, -1.0, H));
    PetscCall(ModelInner(&M->m.em, fd, fd, &dd));
    PetscCall(ModelInner(&M->m.em, H, H, &nn));
    hgap[r] = PetscSqrtReal(dd / nn);
  }
  PetscCall(VecDestroy(&H));
  PetscCall(VecDestroy(&fd));
  PetscCall(VecDestroy(&t));
  PetscCall(SecondVariationDestroy(&sv));
  PetscCall(SecondVariationDestroy(&sv0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The walls' part of E, mu and the second variation: the model with walls minus the same model
 * without them, on the same field. E_W is a quartic of phi at each cell, so its difference in e is
 * exact and <mu_W, eta> must match it to round-off; the central difference of mu_W (a cubic)
 * against the second variation's wall part falls at order 2. */
static PetscErrorCode WallCase(const Case *cs)
{
  Case      bare = *cs;
  Fixture   M, M0;
  Energies  d, d0;
  Vec       muW;
  PetscReal mueta, gap, eW, hgap[3];

  PetscFunctionBeginUser;
  bare.walls = 0;
  PetscCall(FixtureCreate(cs, 0.5, &M));
  PetscCall(FixtureCreate(&bare, 0.5, &M0));
  PetscCall(VecDuplicate(M.phi, &muW));
  PetscCall(VecWAXPY(muW, -1.0, M0.dv.muE, M.dv.muE));
  PetscCall(ModelInner(&M.m.em, muW, M.eta, &mueta));
  PetscCall(DirectionalDerivative(&M, 1e-3, &d));
  PetscCall(DirectionalDerivative(&M0, 1e-3, &d0));
  gap = PetscAbsReal(d.E - d0.E - mueta) / PetscAbsReal(mueta);
  eW  = PetscAbsReal(M.e.E - M0.e.E - M.e.EW) / PetscAbsReal(M.e.EW);
  Check((PetscBool)(gap < 1e-9 && eW < 1e-12 && M.e.Acontact > 1), "walls %-40s E_W %.6f, A_contact %.3f: |dE_W - <mu_W,eta>| / |<mu_W,eta>| = %.1e (need < 1e-9), E - E_bare against E_W %.1e (need < 1e-12)", cs->name, (double)M.e.EW, (double)M.e.Acontact, (double)gap, (double)eW);
  PetscCall(PartHessianGaps(&M, &M0, hgap));
  PetscReal p1 = PetscLog2Real(hgap[0] / hgap[1]), p2 = PetscLog2Real(hgap[1] / hgap[2]);
  Check((PetscBool)(PetscMin(p1, p2) >= 1.9 && hgap[2] < 1e-4), "walls %-40s d mu_W: |FD - H_W eta| / |H_W eta| = %.2e %.2e %.2e at e = 4e-3, 2e-3, 1e-3, orders %.2f %.2f (need >= 1.9, last < 1e-4)", cs->name, (double)hgap[0], (double)hgap[1], (double)hgap[2], (double)p1, (double)p2);
  PetscCall(VecDestroy(&muW));
  PetscCall(FixtureDestroy(&M));
  PetscCall(FixtureDestroy(&M0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestWalls(void)
{
  PetscFunctionBeginUser;
  for (size_t c = 0; c < sizeof wall_cases / sizeof wall_cases[0]; c++) PetscCall(WallCase(&wall_cases[c]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The Gaussian part of E, mu and the second variation with k_G's field: the model with the field
 * minus the same model with k_G = 0, on the same field phi (E_B's sums are the same bits in both). */
static PetscErrorCode GaussianPart(const Case *cs, PetscReal h, PetscReal *gap)
{
  Case      bare = *cs;
  Fixture   M, M0;
  Energies  d, d0;
  Vec       muG;
  PetscReal mueta;

  PetscFunctionBeginUser;
  bare.field = 0, bare.kG = 0;
  PetscCall(FixtureCreate(cs, h, &M));
  PetscCall(FixtureCreate(&bare, h, &M0));
  PetscCall(VecDuplicate(M.phi, &muG));
  PetscCall(VecWAXPY(muG, -1.0, M0.dv.muE, M.dv.muE));
  PetscCall(ModelInner(&M.m.em, muG, M.eta, &mueta));
  PetscCall(DirectionalDerivative(&M, 1e-3, &d));
  PetscCall(DirectionalDerivative(&M0, 1e-3, &d0));
  *gap = PetscAbsReal(d.E - d0.E - mueta) / PetscAbsReal(mueta);
  PetscCall(VecDestroy(&muG));
  PetscCall(FixtureDestroy(&M));
  PetscCall(FixtureDestroy(&M0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The Gaussian part of the second variation against central differences of its mu (a cubic in e
 * plus the linear part: order 2), at h = 1/2. */
static PetscErrorCode GaussianHessian(const Case *cs, PetscReal hgap[3])
{
  Case    bare = *cs;
  Fixture M, M0;

  PetscFunctionBeginUser;
  bare.field = 0, bare.kG = 0;
  PetscCall(FixtureCreate(cs, 0.5, &M));
  PetscCall(FixtureCreate(&bare, 0.5, &M0));
  PetscCall(PartHessianGaps(&M, &M0, hgap));
  PetscCall(FixtureDestroy(&M));
  PetscCall(FixtureDestroy(&M0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A field of one patch of strength 0 against the constant: E, mu and H eta the same to round-off,
 * through the field's own code (KGFieldTerm with grad k = 0 is -24 k det H), measured against
 * the Gaussian parts alone (the constant's less the k_G = 0 model's), r-z and 3D. E_G sums the
 * rounded products k_i Psi_i over 1e5 cells (3D) where Psi changes sign: round-off of 1e-14. */
static PetscErrorCode FieldConstant(const Case *cs)
{
  Case            cf = *cs, cc, c0;
  Fixture         M[3];
  SecondVariation sv[3];
  Vec             H[3];
  PetscReal       dmu, nmu, dH, nH;

  PetscFunctionBeginUser;
  cf.field = 3, cf.kG = -0.7, cc = cf, cc.field = 0, c0 = cc, c0.kG = 0;
  const Case *which[3] = {&cf, &cc, &c0};
  for (int k = 0; k < 3; k++) {
    PetscCall(FixtureCreate(which[k], 0.5, &M[k]));
    PetscCall(SecondVariationCreate(&M[k].m.em, &sv[k]));
    PetscCall(VecDuplicate(M[k].phi, &H[k]));
    PetscCall(SecondVariationSetBase(&sv[k], M[k].phi));
    PetscCall(SecondVariationApply(&sv[k], M[k].eta, H[k], NULL));
  }
  PetscCall(VecAXPY(M[0].dv.muE, -1.0, M[1].dv.muE)); /* the field's against the constant's */
  PetscCall(VecAXPY(H[0], -1.0, H[1]));
  PetscCall(VecAXPY(M[1].dv.muE, -1.0, M[2].dv.muE)); /* the constant's Gaussian parts */
  PetscCall(VecAXPY(H[1], -1.0, H[2]));
  PetscCall(VecNorm(M[0].dv.muE, NORM_INFINITY, &dmu));
  PetscCall(VecNorm(M[1].dv.muE, NORM_INFINITY, &nmu));
  PetscCall(VecNorm(H[0], NORM_INFINITY, &dH));
  PetscCall(VecNorm(H[1], NORM_INFINITY, &nH));
  PetscReal dE = PetscAbsReal(M[0].e.EG - M[1].e.EG) / PetscAbsReal(M[1].e.EG);
  Check((PetscBool)(dE < 1e-13 && dmu < 1e-13 * nmu && dH < 1e-13 * nH), "k_G field of a constant, %s (one patch of strength 0, k_G = -0.7) against the constant: E_G %.2e, mu_G %.2e, H_G eta %.2e relative (need < 1e-13)", cs->dim == 3 ? "3D" : "r-z", (double)dE, (double)(dmu / nmu), (double)(dH / nH));
  for (int k = 0; k < 3; k++) {
    PetscCall(VecDestroy(&H[k]));
    PetscCall(SecondVariationDestroy(&sv[k]));
    PetscCall(FixtureDestroy(&M[k]));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The same patches from a file (the field's values alone, differenced by the scheme) against the
 * exact derivatives: the Gaussian part of mu differs by the scheme's error, at order 4 in h. */
static PetscErrorCode FieldFromFile(const Case *cs)
{
  PetscReal   gap[2];
  char        path[PETSC_MAX_PATH_LEN];
  int         pid = (int)getpid();
  PetscMPIInt rank;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCallMPI(MPI_Bcast(&pid, 1, MPI_INT, 0, PETSC_COMM_WORLD)); /* one file name on every rank */
  for (int r = 0; r < 2; r++) {
    Case      bare = *cs;
    Fixture   M, Mf, M0;
    PetscReal nn, dd;
    bare.field = 0, bare.kG = 0;
    PetscCall(FixtureCreate(cs, 0.5 / (1 << r), &M));
    PetscCall(PetscSNPrintf(path, sizeof path, "test_model_kG_%d.h5", pid)); /* in the working folder */
    FieldData fd = {M.m.em.kf.k, "kG", NULL};
    PetscCall(FieldWrite(&M.s, &M.m.g, path, 1, &fd));
    PetscCall(SceneOfCase(cs, 0.5 / (1 << r), &Mf.s));
    Mf.s.kG_field.npatch = 0;
    PetscCall(PetscStrncpy(Mf.s.kG_field.file, path, sizeof Mf.s.kG_field.file));
    PetscCall(FixtureCreateFrom(&Mf));
    PetscCall(FixtureCreate(&bare, 0.5 / (1 << r), &M0));
    PetscCall(VecAXPY(Mf.dv.muE, -1.0, M.dv.muE));
    PetscCall(VecAXPY(M.dv.muE, -1.0, M0.dv.muE));
    PetscCall(ModelInner(&M.m.em, Mf.dv.muE, Mf.dv.muE, &dd));
    PetscCall(ModelInner(&M.m.em, M.dv.muE, M.dv.muE, &nn));
    gap[r] = PetscSqrtReal(dd / nn);
    if (!rank) remove(path);
    PetscCall(FixtureDestroy(&M));
    PetscCall(FixtureDestroy(&Mf));
    PetscCall(FixtureDestroy(&M0));
  }
  PetscReal p = PetscLog2Real(gap[0] / gap[1]);
  Check((PetscBool)(p >= 3.5 && gap[1] < 1e-3), "k_G field %-36s from a file: |mu_G(file) - mu_G(exact)| / |mu_G| = %.2e %.2e at h = 1/2, 1/4, order %.2f (need >= 3.5, last < 1e-3)", cs->name, (double)gap[0], (double)gap[1], (double)p);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* k_G's field: the Gaussian part's gradient at order 4 on three grids and its second variation at
 * order 2 in the step, and a constant field against the constant. */
static PetscErrorCode TestKGField(void)
{
  PetscFunctionBeginUser;
  for (size_t c = 0; c < sizeof field_cases / sizeof field_cases[0]; c++) {
    PetscReal gap[3], hgap[3];
    for (int r = 0; r < 3; r++) PetscCall(GaussianPart(&field_cases[c], 0.5 / (1 << r), &gap[r]));
    PetscReal p1 = PetscLog2Real(gap[0] / gap[1]), p2 = PetscLog2Real(gap[1] / gap[2]);
    Check((PetscBool)(PetscMin(p1, p2) >= 3.8 && gap[2] < 1e-4), "k_G field %-36s mu_G: |dE_G - <mu_G,eta>| / |<mu_G,eta>| = %.2e %.2e %.2e at h = 1/2, 1/4, 1/8, orders %.2f %.2f (need >= 3.8, last < 1e-4)", field_cases[c].name, (double)gap[0], (double)gap[1], (double)gap[2], (double)p1, (double)p2);
    PetscCall(GaussianHessian(&field_cases[c], hgap));
    p1 = PetscLog2Real(hgap[0] / hgap[1]), p2 = PetscLog2Real(hgap[1] / hgap[2]);
    Check((PetscBool)(PetscMin(p1, p2) >= 1.9 && hgap[2] < 1e-4), "k_G field %-36s d mu_G: |FD - H_G eta| / |H_G eta| = %.2e %.2e %.2e at e = 4e-3, 2e-3, 1e-3, orders %.2f %.2f (need >= 1.9, last < 1e-4)", field_cases[c].name, (double)hgap[0], (double)hgap[1], (double)hgap[2], (double)p1, (double)p2);
  }
  for (size_t c = 0; c < sizeof field_cases / sizeof field_cases[0]; c++) PetscCall(FieldFromFile(&field_cases[c]));
  for (size_t c = 0; c < sizeof field_cases / sizeof field_cases[0]; c++) PetscCall(FieldConstant(&field_cases[c]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestAnderson(void)
{
  PetscFunctionBeginUser;
  PetscCall(TestAndersonSolve());
  PetscCall(TestAndersonBreakdown());
  PetscCall(TestDenseSolve());
  PetscCall(TestAndersonMap());
  PetscFunctionReturn(PETSC_SUCCESS);
}

int main(int argc, char **argv)
{
  const char *what = argc > 1 ? argv[1] : "";

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(GridLayoutFromOptions(world_layout));
  if (!strcmp(what, "gradient")) PetscCall(TestGradient());
  else if (!strcmp(what, "area_volume")) PetscCall(TestAreaVolume());
  else if (!strcmp(what, "energy_to_go")) PetscCall(TestEnergyToGo());
  else if (!strcmp(what, "anderson")) PetscCall(TestAnderson());
  else if (!strcmp(what, "hessian")) PetscCall(TestHessian());
  else if (!strcmp(what, "walls")) PetscCall(TestWalls());
  else if (!strcmp(what, "kg_field")) PetscCall(TestKGField());
  else SETERRQ(PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG, "usage: test_model gradient | area_volume | energy_to_go | anderson | hessian | walls | kg_field");
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%d passed, %d failed\n", counts.passed, counts.failed));
  PetscCall(PetscFinalize());
  return counts.failed ? 1 : 0;
}
