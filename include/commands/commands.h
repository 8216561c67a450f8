/* The program's commands: each reads its keys from the options database (base/options.h) and
 * runs on the world communicator. The table names them for the entry point and for --help. */
#pragma once
#include "base/petsc_compat.h"

typedef struct {
  const char *name;
  PetscErrorCode (*run)(MPI_Comm comm);
  const char *about; /* one line of --help */
} Command;

extern const Command VesicleCommands[];

PetscErrorCode CommandEnergy(MPI_Comm comm);
PetscErrorCode CommandRelax(MPI_Comm comm);
PetscErrorCode CommandString(MPI_Comm comm);
PetscErrorCode CommandForces(MPI_Comm comm);

/* The command of that name, or NULL. */
const Command *CommandFind(const char *name);
/* The usage and command lines of --help. */
void CommandsUsage(char *buf, size_t len);
