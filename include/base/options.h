/* The program's keys: one table that drives --help and the check of the options database,
 * and strict parsers that turn a bad value into a one-line error naming its key. */
#pragma once
#include "base/petsc_compat.h"

/* Keys with <N> in their name (shape<N>_type, ...) take N = 0 .. OPTIONS_MAX_N - 1. */
#define OPTIONS_MAX_N 64

/* Print every key with its default and unit (the --help text). */
PetscErrorCode OptionsPrintHelp(FILE *out);
/* Reject unknown or misspelt keys and keys that need a value but have none. Call before reading. */
PetscErrorCode OptionsValidate(MPI_Comm comm);

/* Strict readers: a malformed value is a PETSC_ERR_USER_INPUT error naming the key. */
PetscErrorCode OptGetString(MPI_Comm comm, const char *key, const char *def, char *val, size_t len, PetscBool *set);
PetscErrorCode OptGetReal(MPI_Comm comm, const char *key, PetscReal def, PetscReal *val, PetscBool *set);
PetscErrorCode OptGetInt(MPI_Comm comm, const char *key, PetscInt def, PetscInt *val, PetscBool *set);
PetscErrorCode OptGetBool(MPI_Comm comm, const char *key, PetscBool def, PetscBool *val, PetscBool *set);
/* A list of n reals; *count returns how many were given (error if more than max). */
PetscErrorCode OptGetRealList(MPI_Comm comm, const char *key, PetscInt max, PetscReal *vals, PetscInt *count, PetscBool *set);
/* Choose one of the names in choices (NULL-terminated); *idx is its index. */
PetscErrorCode OptGetChoice(MPI_Comm comm, const char *key, const char *const *choices, PetscInt def, PetscInt *idx, PetscBool *set);
/* The options as given (call before any is read: reading marks them used), minus the run's folder
 * and options files, as the lines of an options file (a run's run.opts). */
PetscErrorCode OptionsRecord(MPI_Comm comm, char *given, size_t len);
