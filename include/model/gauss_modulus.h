/* k_G / k as a field (fusion proteins that change the Gaussian modulus where membranes meet):
 * its values and derivatives on a grid, and the pointwise terms it adds to the Gaussian energy's
 * first and second variations (derived and checked in tools/report/2026-12-24-kG-field.md). */
#pragma once
#include "model/scene.h"
#include "base/grid.h"
#include "model/differences.h"

/* Read -kG_patch<N>_* and -kG_file into s->kG_field and check them against the scene (after its
 * grid and symmetry): a patch must be even across every mirror face, as the field's images are. */
PetscErrorCode GaussModulusFromOptions(MPI_Comm comm, Scene *s);
/* The same check of s's patches on another box (a ladder's stage: where, " in ...", says which). */
PetscErrorCode GaussModulusCheckBox(MPI_Comm comm, const Scene *s, const char *where);
/* What k_G / k is, for the outputs: "none" (the constant -kG), "patches" or "file". */
static inline const char *GaussModulusKind(const GaussModulus *f)
{
  return f->file[0] ? "file" : f->npatch ? "patches" : "none";
}
/* The constant k_G / k the summaries print: the base the patches add to; NaN (JSON null) under a
 * file, whose field replaces it. */
static inline PetscReal GaussModulusConstant(const GaussModulus *f, PetscReal kG)
{
  return f->file[0] ? (PetscReal)NAN : kG;
}
/* The patches' k_G / k at the point x of the grid (r-z: (r, z)) with its gradient and Hessian in
 * the 3D frame KGFrame uses. */
void GaussModulusAt(const Scene *s, const PetscReal x[3], PetscReal *k, PetscReal gk[3], PetscReal K[6]);

/* The field on a grid, laid out as the energy model's derivatives of phi; k = NULL: a constant. */
typedef struct {
  Vec k, d1[3], d2[3], mixed[3];
} KGField;

/* From the patches (exact derivatives) or the file (the scheme's derivatives, even at every
 * face); nothing when the scene's k_G is a constant. */
PetscErrorCode KGFieldCreate(const Scene *s, Grid *g, Diff *D, KGField *kf);
PetscErrorCode KGFieldDestroy(KGField *kf);

/* A symmetric 3 x 3 matrix is (xx, yy, zz, xy, xz, yz). In r-z the frame is (r, theta, z) at
 * theta = 0: g = (u_r, 0, u_z), H = (u_rr, u_r / r, u_zz, 0, u_rz, 0), so one formula serves both. */
static inline void KGFrame(PetscBool axi, PetscReal r, PetscInt n, const PetscScalar *const d1[3], const PetscScalar *const d2[3], const PetscScalar *const mx[3], PetscReal g[3], PetscReal H[6])
{
  if (axi) {
    g[0] = d1[0][n], g[1] = 0, g[2] = d1[1][n];
    H[0] = d2[0][n], H[1] = d1[0][n] / r, H[2] = d2[1][n], H[3] = 0, H[4] = mx[0][n], H[5] = 0;
  } else {
    for (int d = 0; d < 3; d++) g[d] = d1[d][n], H[d] = d2[d][n], H[3 + d] = mx[d][n];
  }
}

/* The polarized adjugate: adj(A + B) = adj(A) + 2 Adj2(A, B) + adj(B), Adj2(A, A) = adj(A). */
static inline void Adj2(const PetscReal a[6], const PetscReal b[6], PetscReal o[6])
{
  o[0] = 0.5 * (a[1] * b[2] + a[2] * b[1]) - a[5] * b[5];
  o[1] = 0.5 * (a[0] * b[2] + a[2] * b[0]) - a[4] * b[4];
  o[2] = 0.5 * (a[0] * b[1] + a[1] * b[0]) - a[3] * b[3];
  o[3] = 0.5 * (a[4] * b[5] + a[5] * b[4]) - 0.5 * (a[3] * b[2] + a[2] * b[3]);
  o[4] = 0.5 * (a[3] * b[5] + a[5] * b[3]) - 0.5 * (a[4] * b[1] + a[1] * b[4]);
  o[5] = 0.5 * (a[3] * b[4] + a[4] * b[3]) - 0.5 * (a[5] * b[0] + a[0] * b[5]);
}

/* u^T M v */
static inline PetscReal SymForm(const PetscReal m[6], const PetscReal u[3], const PetscReal v[3])
{
  return m[0] * u[0] * v[0] + m[1] * u[1] * v[1] + m[2] * u[2] * v[2] + m[3] * (u[0] * v[1] + u[1] * v[0]) + m[4] * (u[0] * v[2] + u[2] * v[0]) + m[5] * (u[1] * v[2] + u[2] * v[1]);
}

/* dE_G/dphi / MODEL_GAUSS_C with a field k: -24 k det H - 12 grad k . adj(H) g + 4 g . Adj2(H, K) g.
 * The derivative of k Psi_G needs no third derivative of phi (d_l dPsi/dH_kl = -dPsi/dg_k). */
static inline PetscReal KGFieldTerm(const PetscReal g[3], const PetscReal H[6], PetscReal k, const PetscReal gk[3], const PetscReal K[6])
{
  PetscReal A[6], B[6];
  Adj2(H, H, A);
  Adj2(H, K, B);
  PetscReal det = H[0] * A[0] + H[3] * A[3] + H[4] * A[4];
  return -24 * k * det - 12 * SymForm(A, gk, g) + 4 * SymForm(B, g, g);
}

/* Its linearization along a direction with derivatives (dg, dH): Newton's and the index's. */
static inline PetscReal KGFieldTermVariation(const PetscReal g[3], const PetscReal H[6], PetscReal k, const PetscReal gk[3], const PetscReal K[6], const PetscReal dg[3], const PetscReal dH[6])
{
  PetscReal A[6], AdH[6], B[6], BdH[6];
  Adj2(H, H, A);
  Adj2(H, dH, AdH);
  Adj2(H, K, B);
  Adj2(dH, K, BdH);
  PetscReal ddet = A[0] * dH[0] + A[1] * dH[1] + A[2] * dH[2] + 2 * (A[3] * dH[3] + A[4] * dH[4] + A[5] * dH[5]);
  return -24 * k * ddet - 12 * (2 * SymForm(AdH, gk, g) + SymForm(A, gk, dg)) + 4 * (2 * SymForm(B, dg, g) + SymForm(BdH, g, g));
}
