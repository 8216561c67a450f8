/* An image owns its field and history; everything else it needs is in the step context. */
#include "step/image.h"

PetscErrorCode ImageCreate(Vec tmpl, PetscInt anderson, Image *im)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(im, sizeof *im));
  PetscCall(VecDuplicate(tmpl, &im->phi));
  PetscCall(AndersonCreate(tmpl, anderson, &im->acc));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ImageDestroy(Image *im)
{
  PetscFunctionBeginUser;
  PetscCall(AndersonDestroy(&im->acc));
  PetscCall(VecDestroy(&im->phi));
  PetscFunctionReturn(PETSC_SUCCESS);
}
