/* The keys of -step newton, apart from the solver (newton.h) so that the step options carry them:
 * every command reads them once, whatever its method (-string_ends_newton's ends run Newton under
 * a flow's string). */
#pragma once
#include "base/petsc_compat.h"

typedef enum { NEWTON_PC_HELMHOLTZ, NEWTON_PC_LINEARIZED, NEWTON_PC_FACTORED } NewtonPCKind;
extern const char *const NewtonPCNames[];
/* the factored preconditioner's K solves: CG under a multigrid cycle on K, or under (2 - Lap_2) */
typedef enum { NEWTON_CYCLE_K, NEWTON_CYCLE_BULK } NewtonCycleKind;
extern const char *const NewtonCycleNames[];
/* the Jacobian-vector product: a finite difference of F, or the second variation */
typedef enum { NEWTON_JACOBIAN_FD, NEWTON_JACOBIAN_ANALYTIC } NewtonJacobianKind;
extern const char *const NewtonJacobianNames[];
/* how a Newton step delta is added to phi: phi - delta, or in the interface's profile variable
 * u = atanh(phi), u - delta / (1 - phi^2), in which a displacement of the interface is linear */
typedef enum { NEWTON_UPDATE_LINEAR, NEWTON_UPDATE_PROFILE } NewtonUpdateKind;
extern const char *const NewtonUpdateNames[];
/* what decides a step's length: the control norm's rise alone, or first, for a step that descends
 * it, the Lagrangian of a FREE iteration (Armijo) */
typedef enum { NEWTON_MERIT_RESIDUAL, NEWTON_MERIT_ENERGY } NewtonMeritKind;
extern const char *const NewtonMeritNames[];

typedef struct {
  NewtonPCKind       pc;
  NewtonJacobianKind jacobian;
  PetscReal          dt_max;
  PetscReal          deflate; /* the shape-mode coarse grid's spacing (eps); 0: none */
  PetscReal          shift;   /* K's shift in the factored preconditioner */
  NewtonCycleKind    cycle;   /* what preconditions its K solves */
  NewtonUpdateKind   update;
  NewtonMeritKind    merit;
  /* a path's images (newton_method.c): the cap of the interior images' pseudo-time step, and the
   * fraction of the path's first residual at which Newton takes over from the flow */
  PetscReal path_dt_max, path_rtol;
  /* not keys, set by the path method that makes the context (a saddle search): the pseudo-time
   * step follows the control norm down as well as up, by its ratio to this power, never below -dt
   * (a climb's residual rises on its way up, and a step that only grows reaches Newton's far from
   * the saddle) */
  PetscBool ser_both;
  PetscReal ser_power;
} NewtonOptions;
