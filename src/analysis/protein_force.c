/* The protein-force curve of a path's fission branch: the images from the saddle to the fused end,
 * in path order, with the energy still needed to reach the saddle and its derivative along the
 * branch, in the paper's units (k = kappa_kT k_BT, a length eps_nm nm). */
#include "analysis/protein_force.h"
#include "base/options.h"
#include <math.h>

PetscErrorCode ProteinUnitsFromOptions(MPI_Comm comm, ProteinUnits *u)
{
  PetscFunctionBeginUser;
  PetscCall(OptGetReal(comm, "-kappa_kT", &u->kappa_kT, NULL));
  PetscCheck(u->kappa_kT > 0, comm, PETSC_ERR_USER_INPUT, "-kappa_kT: expected the bending rigidity k in k_BT (> 0), got %g", (double)u->kappa_kT);
  PetscCall(OptGetReal(comm, "-eps_nm", &u->eps_nm, NULL));
  PetscCheck(u->eps_nm > 0, comm, PETSC_ERR_USER_INPUT, "-eps_nm: expected the interface width eps in nm (> 0), got %g", (double)u->eps_nm);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ProteinForceCurve(PetscInt n, const PetscReal E[], const PetscReal rn[], PetscInt saddle, ProteinUnits u, ProteinCurve *pc)
{
  PetscInt  step, m;
  PetscReal kT = 8 * PETSC_PI * u.kappa_kT; /* k_BT per 8 pi k */

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(pc, sizeof *pc));
  pc->r0_nm = pc->rmax_nm = pc->delta_r_nm = pc->fp_mean_pN = (PetscReal)NAN;
  if (saddle < 0 || saddle >= n || !isfinite(rn[saddle])) PetscFunctionReturn(PETSC_SUCCESS);
  if (isfinite(rn[n - 1])) step = 1, m = n - saddle;
  else if (isfinite(rn[0])) step = -1, m = saddle + 1;
  else PetscFunctionReturn(PETSC_SUCCESS);
  if (m < 2) PetscFunctionReturn(PETSC_SUCCESS);
  pc->n = m;
  PetscCall(PetscMalloc5(m, &pc->image, m, &pc->r_nm, m, &pc->dE_kT, m, &pc->slope_pN, m, &pc->fp_pN));
  for (PetscInt k = 0; k < m; k++) {
    PetscInt i = saddle + step * k;
    pc->image[k] = i;
    pc->r_nm[k]  = rn[i] * u.eps_nm;
    pc->dE_kT[k] = (E[saddle] - E[i]) * kT;
  }
  for (PetscInt k = 0; k < m; k++) {
    PetscInt a = k > 0 ? k - 1 : k, b = k + 1 < m ? k + 1 : k;
    pc->slope_pN[k] = (pc->dE_kT[b] - pc->dE_kT[a]) / (pc->r_nm[b] - pc->r_nm[a]) * PROTEIN_KT_PN_NM;
    pc->fp_pN[k]    = k ? pc->dE_kT[k] / (pc->r_nm[k] - pc->r_nm[0]) * PROTEIN_KT_PN_NM : (PetscReal)NAN;
  }
  pc->r0_nm      = pc->r_nm[0];
  pc->rmax_nm    = pc->r_nm[m - 1];
  pc->delta_r_nm = pc->rmax_nm - pc->r0_nm;
  pc->fp_mean_pN = pc->dE_kT[m - 1] / pc->delta_r_nm * PROTEIN_KT_PN_NM;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ProteinCurveDestroy(ProteinCurve *pc)
{
  PetscFunctionBeginUser;
  if (pc->n) PetscCall(PetscFree5(pc->image, pc->r_nm, pc->dE_kT, pc->slope_pN, pc->fp_pN));
  pc->n = 0;
  PetscFunctionReturn(PETSC_SUCCESS);
}
