/* A field carried to another grid, scaled about the origin (the axis and the symmetry planes
 * stay put): a state solved at one vesicle size as the first guess at a larger one (the saddle's
 * continuation in R*). */
#pragma once
#include "base/grid.h"

/* dst on grid to from src on grid from, the shape stretched s-fold: with profile, phi_to(x) =
 * tanh(s d(x / s) / sqrt 2), d = sqrt 2 atanh(phi_from) the signed distance (eps) its tanh profile
 * encodes, interpolated (bilinear, trilinear in 3D; constant beyond the last cell centres, the
 * walls being mirrors), so the interface keeps its width eps while the shape grows; without, the
 * values themselves are interpolated (a direction, such as an unstable mode). Collective; the
 * source is gathered whole on every rank. */
PetscErrorCode FieldMapScaled(Grid *from, Vec src, PetscReal s, Grid *to, PetscBool profile, Vec dst);
