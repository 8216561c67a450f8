/* The program's keys: one table (commands/keys.c) gives every key its name, value, default,
 * unit, the commands it applies to and a one-line help. --help, the key reference
 * (input/README.md) and the check of the options database all come from it, and the strict
 * readers below take each key's default from it, so a default is written once. A bad value is a
 * one-line error naming its key. */
#pragma once
#include "base/petsc_compat.h"
#include <stdio.h>

/* Keys with <N> in their name (shape<N>_type, ...) take N = 0 .. OPTIONS_MAX_N - 1. */
#define OPTIONS_MAX_N 64

/* The commands a key applies to. */
enum { CMD_ENERGY = 1, CMD_RELAX = 2, CMD_STRING = 4, CMD_FORCES = 8, CMD_ALL = 15 };

/* A default that holds when another key has a value ("step=newton"; "command=string" for the
 * command; "shape<N>_type=torus" for the key's own N). */
typedef struct {
  const char *when, *def;
} KeyDefault;

#define KEY_MAX_BY 3

typedef struct {
  const char        *name;    /* without the dash; "shape<N>_..." is matched by pattern */
  const char        *arg;     /* what the value looks like; NULL: a flag (no value, or true|false) */
  const char *const *choices; /* the values allowed (the reader returns the index), or NULL */
  const char        *def;     /* the default as the reader parses it; NULL: none (only "set" tells) */
  KeyDefault         by[KEY_MAX_BY]; /* defaults that depend on another key, tried in order */
  const char        *shown;   /* the default as --help says it when it is computed, not a value */
  const char        *unit;
  unsigned           cmds;    /* CMD_* */
  const char        *help;    /* one line */
  const char *const *(*choices_of)(void); /* the choices from a function instead (the step methods) */
} KeyInfo;

/* The table and the command being run (main, once, before any key is read); manual is the key
 * reference's text (input/README.md), for --help KEY. */
void OptionsSetTable(const KeyInfo *keys, size_t n, const char *command, const char *manual);

/* --help: every key on one line, grouped by the commands it applies to. */
PetscErrorCode OptionsPrintHelp(FILE *out, const char *usage);
/* --help KEY: its line and its entry of the key reference. Returns PETSC_ERR_USER_INPUT (with one
 * line on stderr) for an unknown key. */
PetscErrorCode OptionsPrintKey(FILE *out, const char *key);
/* The key reference's generated part: one heading and one line of facts per key, in markdown,
 * which tools/keys.py keeps input/README.md in step with. */
PetscErrorCode OptionsPrintReference(FILE *out);
/* Reject unknown or misspelt keys and keys that need a value but have none. Call before reading. */
PetscErrorCode OptionsValidate(MPI_Comm comm);

/* Strict readers: the value given, else the table's default; *set (may be NULL) says whether it
 * was given. A malformed value is a PETSC_ERR_USER_INPUT error naming the key; a key that is not
 * in the table is the program's error. key is written with its dash ("-dt"). */
PetscErrorCode OptGetString(MPI_Comm comm, const char *key, char *val, size_t len, PetscBool *set);
PetscErrorCode OptGetReal(MPI_Comm comm, const char *key, PetscReal *val, PetscBool *set);
PetscErrorCode OptGetInt(MPI_Comm comm, const char *key, PetscInt *val, PetscBool *set);
PetscErrorCode OptGetBool(MPI_Comm comm, const char *key, PetscBool *val, PetscBool *set);
/* A list of at most max reals; *count returns how many (0 when none is given and none is the default). */
PetscErrorCode OptGetRealList(MPI_Comm comm, const char *key, PetscInt max, PetscReal *vals, PetscInt *count, PetscBool *set);
/* One of the key's choices (the table's); *idx is its index. */
PetscErrorCode OptGetChoice(MPI_Comm comm, const char *key, PetscInt *idx, PetscBool *set);
/* The options as given (call before any is read: reading marks them used), minus the run's folder
 * and options files, as the lines of an options file (a run's run.opts); a key's FILE (the table's
 * arg) made absolute. */
PetscErrorCode OptionsRecord(MPI_Comm comm, char *given, size_t len);
