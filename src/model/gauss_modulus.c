/* k_G / k as a field: the constant -kG plus smooth patches (balls, slabs, cylinders), or a file's
 * values, and their first and second derivatives on the grid, which the Gaussian energy's
 * variations read. A scene with a constant k_G makes nothing here. */
#include "model/gauss_modulus.h"
#include "model/field_io.h"

const char *const PatchTypeNames[] = {"ball", "slab", "cylinder", NULL};

#define USER_CHECK(cond, ...) PetscCheck(cond, comm, PETSC_ERR_USER_INPUT, __VA_ARGS__)

/* The edge 1/2 (tanh((t + R)/w) - tanh((t - R)/w)) and its first two derivatives in t: even in t,
 * so smooth through the centre, the mid-plane and the axis. */
static void Profile(const KGPatch *p, PetscReal t, PetscReal *P, PetscReal *P1, PetscReal *P2)
{
  PetscReal w = p->width, a = (t + p->radius) / w, b = (t - p->radius) / w;
  PetscReal ta = PetscTanhReal(a), tb = PetscTanhReal(b), sa = 1 - ta * ta, sb = 1 - tb * tb;
  *P  = 0.5 * (ta - tb);
  *P1 = 0.5 * (sa - sb) / w;
  *P2 = (sb * tb - sa * ta) / (w * w);
}

/* One patch's contribution at x (grid coordinates) in the 3D frame: r-z's (r, z) is (r, 0, z). */
static void PatchAt(const KGPatch *p, PetscBool axi, const PetscReal x[3], PetscReal *k, PetscReal gk[3], PetscReal K[6])
{
  PetscReal X[3], C[3], d[3], P, P1, P2, rho = 0;
  PetscInt  a = axi ? 2 : p->axis;
  const int row[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}}; /* (i, j) -> the 6-vector's entry */

  if (axi) X[0] = x[0], X[1] = 0, X[2] = x[1], C[0] = C[1] = 0, C[2] = p->center[1];
  else
    for (int i = 0; i < 3; i++) X[i] = x[i], C[i] = p->center[i];
  if (p->type == PATCH_SLAB) {
    Profile(p, X[a] - C[a], &P, &P1, &P2);
    *k += p->dkG * P, gk[a] += p->dkG * P1, K[a] += p->dkG * P2;
    return;
  }
  for (int i = 0; i < 3; i++) d[i] = p->type == PATCH_CYLINDER && i == a ? 0 : X[i] - C[i], rho += d[i] * d[i];
  rho = PetscSqrtReal(rho);
  Profile(p, rho, &P, &P1, &P2);
  /* grad grad P(rho) = P'' n n^T + (P' / rho)(I_perp - n n^T); at rho = 0 both are P''(0) */
  PetscReal q = rho > 1e-12 ? P1 / rho : P2, n[3];
  for (int i = 0; i < 3; i++) n[i] = rho > 1e-12 ? d[i] / rho : 0;
  *k += p->dkG * P;
  for (int i = 0; i < 3; i++) {
    gk[i] += p->dkG * P1 * n[i];
    for (int j = i; j < 3; j++) {
      PetscReal perp = i == j && !(p->type == PATCH_CYLINDER && i == a) ? 1 : 0;
      K[row[i][j]] += p->dkG * ((P2 - q) * n[i] * n[j] + q * perp);
    }
  }
}

void GaussModulusAt(const Scene *s, const PetscReal x[3], PetscReal *k, PetscReal gk[3], PetscReal K[6])
{
  *k = s->kG;
  for (int i = 0; i < 3; i++) gk[i] = 0, K[i] = K[3 + i] = 0;
  for (PetscInt i = 0; i < s->kG_field.npatch; i++) PatchAt(&s->kG_field.patch[i], (PetscBool)(s->geometry == GEOM_AXISYMMETRIC), x, k, gk, K);
}

#define PATCH_EDGE_CELLS 3.0 /* cells across a patch's edge below which a path is under-resolved */

static PetscErrorCode ReadPatch(MPI_Comm comm, const Scene *s, PetscInt i, PatchType type, KGPatch *p)
{
  char      key[64];
  PetscInt  idx;
  PetscBool set, axi = (PetscBool)(s->geometry == GEOM_AXISYMMETRIC);
  PetscReal hmax = 0;

  PetscFunctionBeginUser;
  for (int d = 0; d < s->dim; d++) hmax = PetscMax(hmax, s->domain[d] / s->cells[d]);
  p->type = type, p->key = i;
  snprintf(key, sizeof key, "-kG_patch%" PetscInt_FMT "_center", i);
  PetscCall(SceneReadCenter(comm, s, key, "patches", p->center));
  snprintf(key, sizeof key, "-kG_patch%" PetscInt_FMT "_radius", i);
  PetscCall(OptGetReal(comm, key, &p->radius, NULL));
  USER_CHECK(p->radius > 0 && p->radius < PETSC_MAX_REAL, "%s: expected a positive radius, got %g", key, (double)p->radius);
  snprintf(key, sizeof key, "-kG_patch%" PetscInt_FMT "_width", i);
  PetscCall(OptGetReal(comm, key, &p->width, NULL));
  USER_CHECK(p->width >= 0.5 * hmax && p->width < PETSC_MAX_REAL, "%s: expected an edge at least half the grid spacing %g, got %g", key, (double)hmax, (double)p->width);
  snprintf(key, sizeof key, "-kG_patch%" PetscInt_FMT "_dkG", i);
  PetscCall(OptGetReal(comm, key, &p->dkG, &set));
  USER_CHECK(set, "%s: missing, expected the change of k_G / k inside the patch", key);
  USER_CHECK(PetscAbsReal(p->dkG) < PETSC_MAX_REAL, "%s: expected a finite change, got %g", key, (double)p->dkG);
  snprintf(key, sizeof key, "-kG_patch%" PetscInt_FMT "_axis", i);
  PetscCall(OptGetChoice(comm, key, &idx, &set));
  USER_CHECK(!set || type != PATCH_BALL, "%s: a ball has no axis", key);
  USER_CHECK(!axi || idx == 2, "%s: axisymmetric patches have the z axis, got '%s'", key, AxisNames[idx]);
  p->axis = axi ? 1 : idx;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The mirror faces (all but the axis) reflect the field: a patch cut by one off its centre would
 * have a kink there that no derivative sees. The largest |dk/dn| over the face's points, times the
 * width over |dkG|, must be round-off: 1e-6 is 7.25 widths of the edge's tail (2 exp(-2 d / w)). */
static PetscErrorCode CheckEven(MPI_Comm comm, const Scene *s, const KGPatch *p, const char *where)
{
  const char *axes = s->dim == 2 ? "rz" : "xyz";
  Scene       one  = *s;

  PetscFunctionBeginUser;
  if (p->dkG == 0) PetscFunctionReturn(PETSC_SUCCESS);
  one.kG_field.npatch = 1, one.kG_field.patch[0] = *p;
  for (int d = 0; d < s->dim; d++)
    for (int hi = 0; hi < 2; hi++) {
      if (s->dim == 2 && d == 0 && !hi) continue; /* the axis: every patch is even in r */
      int       e = (d + 1) % s->dim, f = (d + 2) % s->dim;
      PetscInt  ne = s->cells[e], nf = s->dim == 3 ? s->cells[f] : 1;
      PetscReal worst = 0;
      for (PetscInt a = 0; a < ne; a++)
        for (PetscInt b = 0; b < nf; b++) {
          PetscReal x[3] = {0, 0, 0}, k, gk[3], K[6];
          x[d] = hi ? s->domain[d] : 0, x[e] = (a + 0.5) * s->domain[e] / ne;
          if (s->dim == 3) x[f] = (b + 0.5) * s->domain[f] / nf;
          GaussModulusAt(&one, x, &k, gk, K);
          worst = PetscMax(worst, PetscAbsReal(gk[s->dim == 2 ? 2 * d : d]));
        }
      worst *= p->width / PetscAbsReal(p->dkG);
      USER_CHECK(worst <= 1e-6, "-kG_patch%" PetscInt_FMT "_center: the patch meets the mirror face %c%d off its centre%s (|dk/dn| w / |dkG| = %.1e): centre it on the face or keep it 8 widths off", p->key, axes[d], hi, where, (double)worst);
    }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* On fewer cells across an edge the scheme's mu and the gradient of its E differ by a few % of the
 * Gaussian energy's change as a neck crosses the edge: a path's profile there is lost (measured,
 * tools/report/2026-12-24-kG-field.md, sections 6 and 7). Warned once the keys are all good. */
static PetscErrorCode WarnNarrowEdges(MPI_Comm comm, const Scene *s)
{
  PetscReal hmax = 0;

  PetscFunctionBeginUser;
  for (int d = 0; d < s->dim; d++) hmax = PetscMax(hmax, s->domain[d] / s->cells[d]);
  for (PetscInt i = 0; i < s->kG_field.npatch; i++) {
    const KGPatch *p = &s->kG_field.patch[i];
    if (p->dkG != 0 && p->width < (PATCH_EDGE_CELLS - 1e-9) * hmax) {
      char msg[320]; /* snprintf: PETSc's printf writes %g of 3 as "3." */
      snprintf(msg, sizeof msg, "warning: -kG_patch%d_width: an edge of %g eps is %.2g cells; a path's energies across it need %g or more (finer -cells, or a wider edge)\n", (int)p->key, (double)p->width, (double)(p->width / hmax), PATCH_EDGE_CELLS);
      PetscCall(PetscFPrintf(comm, stderr, "%s", msg));
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode GaussModulusFromOptions(MPI_Comm comm, Scene *s)
{
  GaussModulus *f = &s->kG_field;
  char          key[64];
  PetscBool     set, kGset;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(f, sizeof *f));
  for (PetscInt i = 0; i < VESICLE_MAX_SHAPES; i++) {
    PetscInt idx;
    snprintf(key, sizeof key, "-kG_patch%" PetscInt_FMT "_type", i);
    PetscCall(OptGetChoice(comm, key, &idx, &set));
    if (!set) continue;
    PetscCall(ReadPatch(comm, s, i, (PatchType)idx, &f->patch[f->npatch]));
    PetscCall(CheckEven(comm, s, &f->patch[f->npatch], ""));
    f->npatch++;
  }
  PetscCall(OptGetString(comm, "-kG_file", f->file, sizeof f->file, &set));
  if (set) {
    USER_CHECK(f->file[0], "-kG_file: missing value, expected FILE.h5");
    USER_CHECK(!f->npatch, "-kG_file: the field comes either from a file or from patches, not both");
    PetscCall(PetscOptionsHasName(NULL, NULL, "-kG", &kGset));
    USER_CHECK(!kGset, "-kG: the file -kG_file gives k_G / k everywhere; expected one of the two");
    PetscCall(FieldCheck(comm, s, "-kG_file", f->file, "kG"));
  }
  f->on = (PetscBool)(f->npatch > 0 || f->file[0]);
  PetscCall(WarnNarrowEdges(comm, s));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode GaussModulusCheckBox(MPI_Comm comm, const Scene *s, const char *where)
{
  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < s->kG_field.npatch; i++) PetscCall(CheckEven(comm, s, &s->kG_field.patch[i], where));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscInt MixedCount(const Grid *g)
{
  return g->dim == 3 ? 3 : 1;
}

static PetscErrorCode FromPatches(const Scene *s, Grid *g, KGField *kf)
{
  PetscScalar *k, *d1[3], *d2[3], *mx[3];

  PetscFunctionBeginUser;
  PetscCall(VecGetArray(kf->k, &k));
  for (PetscInt d = 0; d < g->dim; d++) PetscCall(VecGetArray(kf->d1[d], &d1[d]));
  for (PetscInt d = 0; d < g->dim; d++) PetscCall(VecGetArray(kf->d2[d], &d2[d]));
  for (PetscInt d = 0; d < MixedCount(g); d++) PetscCall(VecGetArray(kf->mixed[d], &mx[d]));
  for (PetscInt c = 0; c < g->xm[2]; c++)
    for (PetscInt b = 0; b < g->xm[1]; b++)
      for (PetscInt a = 0; a < g->xm[0]; a++) {
        PetscInt  n    = a + g->xm[0] * (b + g->xm[1] * c);
        PetscReal x[3] = {g->x[0][a], g->x[1][b], g->dim == 3 ? g->x[2][c] : 0}, gk[3], K[6];
        GaussModulusAt(s, x, &k[n], gk, K);
        if (g->axisymmetric) d1[0][n] = gk[0], d1[1][n] = gk[2], d2[0][n] = K[0], d2[1][n] = K[2], mx[0][n] = K[4];
        else
          for (int d = 0; d < 3; d++) d1[d][n] = gk[d], d2[d][n] = K[d], mx[d][n] = K[3 + d];
      }
  PetscCall(VecRestoreArray(kf->k, &k));
  for (PetscInt d = 0; d < g->dim; d++) PetscCall(VecRestoreArray(kf->d1[d], &d1[d]));
  for (PetscInt d = 0; d < g->dim; d++) PetscCall(VecRestoreArray(kf->d2[d], &d2[d]));
  for (PetscInt d = 0; d < MixedCount(g); d++) PetscCall(VecRestoreArray(kf->mixed[d], &mx[d]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A file's field, differenced as phi is (even at every face): the mixed derivatives are D1 of D1. */
static PetscErrorCode FromFile(const Scene *s, Grid *g, Diff *D, KGField *kf)
{
  PetscFunctionBeginUser;
  PetscCall(FieldRead(g, s->kG_field.file, "kG", kf->k));
  PetscCall(DiffAllDerivatives(D, g->dim, kf->k, kf->d1, kf->d2, kf->mixed));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode KGFieldCreate(const Scene *s, Grid *g, Diff *D, KGField *kf)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(kf, sizeof *kf));
  if (!s->kG_field.on) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(DMCreateGlobalVector(g->da, &kf->k));
  for (PetscInt d = 0; d < g->dim; d++) {
    PetscCall(VecDuplicate(kf->k, &kf->d1[d]));
    PetscCall(VecDuplicate(kf->k, &kf->d2[d]));
  }
  for (PetscInt d = 0; d < MixedCount(g); d++) PetscCall(VecDuplicate(kf->k, &kf->mixed[d]));
  if (s->kG_field.file[0]) PetscCall(FromFile(s, g, D, kf));
  else PetscCall(FromPatches(s, g, kf));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode KGFieldDestroy(KGField *kf)
{
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&kf->k));
  for (int d = 0; d < 3; d++) {
    PetscCall(VecDestroy(&kf->d1[d]));
    PetscCall(VecDestroy(&kf->d2[d]));
    PetscCall(VecDestroy(&kf->mixed[d]));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}
