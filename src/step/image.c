/* An image owns its field, its history and its method's state; everything else it needs is in
 * the step context. */
#include "step/image.h"

PetscErrorCode ImageCreate(Vec tmpl, PetscInt anderson, Image *im)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(im, sizeof *im));
  PetscCall(VecDuplicate(tmpl, &im->phi));
  PetscCall(AndersonCreate(tmpl, anderson, &im->acc));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ImageResetState(Image *im)
{
  PetscFunctionBeginUser;
  if (im->state && im->state_free) PetscCall(im->state_free(&im->state));
  im->state = NULL, im->state_free = NULL;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ImageDestroy(Image *im)
{
  PetscFunctionBeginUser;
  PetscCall(ImageResetState(im));
  PetscCall(AndersonDestroy(&im->acc));
  PetscCall(VecDestroy(&im->phi));
  PetscFunctionReturn(PETSC_SUCCESS);
}
