/* Aitken's extrapolation of the energy history: with E - E_inf ~ exp(-t/tau), three samples W
 * steps apart give q = d1/d2 = exp(-W dt/tau) and E - E_inf = d1 q/(1 - q); it only informs the
 * user. The residual's rate gives the estimate the steady test binds on. */
#include "run/energy_to_go.h"
#include <math.h>

void EnergyHistoryInit(EnergyHistory *h)
{
  h->n = 0, h->stride = 1, h->seen = 0;
}

void EnergyHistoryAdd(EnergyHistory *h, PetscReal E)
{
  if (h->seen++ % h->stride) return;
  if (h->n == ENERGY_HISTORY) {
    for (PetscInt i = 0; i < ENERGY_HISTORY / 2; i++) h->E[i] = h->E[2 * i];
    h->n = ENERGY_HISTORY / 2, h->stride *= 2;
    if ((h->seen - 1) % h->stride) return;
  }
  h->E[h->n++] = E;
}

PetscBool EnergyToGo(const EnergyHistory *h, PetscReal dt, PetscReal *rel, PetscReal *tau)
{
  /* the window is a tenth of the history, so that tau up to ~10x the run's length is seen */
  PetscInt k = h->n / 10, last = h->n - 1;
  *rel = 0, *tau = 0;
  if (k < 2) return PETSC_FALSE;
  PetscReal E = h->E[last], d1 = h->E[last - k] - E, d2 = h->E[last - 2 * k] - h->E[last - k];
  if (PetscAbsReal(d1) <= 1e-14 * PetscAbsReal(E)) return PETSC_TRUE; /* at round-off: nothing to go */
  if (!(d1 > 0 && d2 > d1)) return PETSC_FALSE;
  PetscReal q = d1 / d2;
  *rel = d1 * q / (1 - q) / PetscAbsReal(E);
  *tau = -(PetscReal)(k * h->stride) * dt / PetscLogReal(q);
  return PETSC_TRUE;
}

void ResidualHistoryInit(ResidualHistory *h)
{
  h->n = 0, h->stride = 1, h->seen = 0, h->pending = 0;
}

void ResidualHistoryAdd(ResidualHistory *h, PetscReal residual, PetscReal dE)
{
  h->pending = PetscMax(h->pending, PetscAbsReal(dE));
  if (++h->seen % h->stride) return;
  if (h->n == RESIDUAL_HISTORY) {
    for (PetscInt i = 0; i < RESIDUAL_HISTORY / 2; i++) h->res[i] = h->res[2 * i + 1], h->dEmax[i] = PetscMax(h->dEmax[2 * i], h->dEmax[2 * i + 1]);
    h->n = RESIDUAL_HISTORY / 2, h->stride *= 2;
    if (h->seen % h->stride) return; /* the pending steps join the next, wider sample */
  }
  h->res[h->n] = residual, h->dEmax[h->n++] = h->pending, h->pending = 0;
}

PetscBool ResidualToGo(const ResidualHistory *h, PetscReal E, PetscReal *est)
{
  PetscInt  W = PetscMax(20, h->seen / 10), k = (W + h->stride - 1) / h->stride, last = h->n - 1;
  PetscReal dEmax = 0, q;

  *est = 0;
  if (last - k < 0 || !(h->res[last] > 0) || !(h->res[last - k] > 0)) return PETSC_FALSE;
  q = PetscPowReal(h->res[last] / h->res[last - k], 1.0 / (PetscReal)(k * h->stride));
  if (!(q < 1)) return PETSC_FALSE;
  for (PetscInt i = last - k + 1; i <= last; i++) dEmax = PetscMax(dEmax, h->dEmax[i]);
  *est = dEmax * q / (1 - q) / PetscAbsReal(E);
  return PETSC_TRUE;
}
