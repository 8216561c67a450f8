/* Random perturbations of the initial field (-noise a[,seed]) derived from a hash of the global
 * cell index, not from a sequential generator, so 1 and P ranks perturb the same field. */
#include "model/noise.h"
#include <stdint.h>

/* SplitMix64's output function (Stafford's mix13): a bijection of 64-bit words. */
static uint64_t Mix(uint64_t z)
{
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

PetscReal NoiseUnit(PetscInt64 seed, PetscInt64 cell)
{
  /* SplitMix64's output number cell + 1 of the stream that starts at a hash of the seed: its
   * state after k draws is start + k gamma, so any draw is computed directly, in any order */
  const uint64_t gamma = 0x9e3779b97f4a7c15ULL;
  uint64_t       h     = Mix(Mix((uint64_t)seed) + ((uint64_t)cell + 1) * gamma);
  return (PetscReal)((double)(h >> 11) * 0x1.0p-52 - 1.0); /* 53 bits -> [0, 2) -> [-1, 1) */
}

PetscErrorCode NoiseAdd(const Scene *sc, Grid *g, Vec phi)
{
  PetscScalar *f;

  PetscFunctionBeginUser;
  if (sc->noise == 0) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(VecGetArray(phi, &f));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt64 cell = (g->xs[0] + i) + (PetscInt64)g->N[0] * ((g->xs[1] + j) + (PetscInt64)g->N[1] * (g->xs[2] + k));
        f[i + g->xm[0] * (j + g->xm[1] * k)] += sc->noise * NoiseUnit(sc->noise_seed, cell);
      }
  PetscCall(VecRestoreArray(phi, &f));
  PetscFunctionReturn(PETSC_SUCCESS);
}
