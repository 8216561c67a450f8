/* vesicle: the command-line entry. Picks the command, starts PETSc, and reports user-input
 * errors as one line (PETSC_ERR_USER_INPUT) while every other failure keeps PETSc's traceback. */
#include "drivers.h"
#include "options.h"
#include <string.h>

static PetscErrorCode ErrorHandler(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
{
  if (n == PETSC_ERR_USER_INPUT) {
    int rank = 0;
    MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
    if (p == PETSC_ERROR_INITIAL && !rank) fprintf(stderr, "vesicle: error: %s\n", mess);
    return n;
  }
  return PetscTraceBackErrorHandler(comm, line, fun, file, n, p, mess, ctx);
}

static int IsHelp(const char *a)
{
  return !strcmp(a, "--help") || !strcmp(a, "-help") || !strcmp(a, "-h") || !strcmp(a, "help");
}

int main(int argc, char **argv)
{
  PetscErrorCode (*cmd)(MPI_Comm) = NULL;
  PetscErrorCode ierr;

  for (int i = 1; i < argc; i++)
    if (IsHelp(argv[i])) {
      OptionsPrintHelp(stdout);
      return 0;
    }
  if (argc < 2 || argv[1][0] == '-') {
    fprintf(stderr, "vesicle: error: expected a command first (energy); see vesicle --help\n");
    return 2;
  }
  if (!strcmp(argv[1], "energy")) cmd = DriverEnergy;
  else {
    fprintf(stderr, "vesicle: error: unknown command '%s', expected energy; see vesicle --help\n", argv[1]);
    return 2;
  }
  /* PETSc would abort with a traceback on an unreadable options file: say it in one line */
  for (int i = 2; i < argc; i++)
    if (!strcmp(argv[i], "-options_file") || !strcmp(argv[i], "-options_file_yaml")) {
      FILE *fp = i + 1 < argc ? fopen(argv[i + 1], "r") : NULL;
      if (!fp) {
        if (i + 1 < argc) fprintf(stderr, "vesicle: error: %s: cannot read '%s'\n", argv[i], argv[i + 1]);
        else fprintf(stderr, "vesicle: error: %s: missing value, expected FILE\n", argv[i]);
        return 2;
      }
      fclose(fp);
    }
  argv[1] = argv[0]; /* PETSc sees the options only */
  argc--, argv++;
  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(PetscPushErrorHandler(ErrorHandler, NULL));
  ierr = cmd(PETSC_COMM_WORLD);
  PetscCall(PetscPopErrorHandler());
  if (PetscFinalize()) return 1;
  return ierr == PETSC_ERR_USER_INPUT ? 2 : (ierr ? 1 : 0);
}
