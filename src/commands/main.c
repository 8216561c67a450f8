/* vesicle: the command-line entry. Picks the command, starts PETSc, and reports user-input
 * errors as one line (PETSC_ERR_USER_INPUT) while every other failure keeps PETSc's traceback. */
#include "commands/commands.h"
#include "base/options.h"
#include <HYPRE_utilities.h>
#include <slepcsys.h>
#include <stdlib.h>
#include <string.h>

/* The errors that are the user's to fix: bad input, a run that stops (NaN, a projection that
 * cannot converge), and files that cannot be read or written (a full disk, a missing folder). */
static PetscBool IsUserError(PetscErrorCode n)
{
  return (PetscBool)(n == PETSC_ERR_USER_INPUT || n == PETSC_ERR_NOT_CONVERGED || n == PETSC_ERR_FILE_OPEN || n == PETSC_ERR_FILE_WRITE || n == PETSC_ERR_FILE_READ);
}

static PetscErrorCode ErrorHandler(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
{
  /* one line, no traceback, printed by rank 0 of the communicator the error was raised on: every
   * rank of a collective error knows it, and a rank that failed alone (PETSC_COMM_SELF) says so */
  if (IsUserError(n)) {
    int rank = 0;
    if (comm != MPI_COMM_NULL) MPI_Comm_rank(comm, &rank);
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
    fprintf(stderr, "vesicle: error: expected a command first (energy, relax, string or forces); see vesicle --help\n");
    return 2;
  }
  if (!strcmp(argv[1], "energy")) cmd = DriverEnergy;
  else if (!strcmp(argv[1], "relax")) cmd = DriverRelax;
  else if (!strcmp(argv[1], "string")) cmd = DriverString;
  else if (!strcmp(argv[1], "forces")) cmd = DriverForces;
  else {
    fprintf(stderr, "vesicle: error: unknown command '%s', expected energy, relax, string or forces; see vesicle --help\n", argv[1]);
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
  /* a restart reads the run's own options first; the command line overrides them */
  char **args = malloc((size_t)(argc + 3) * sizeof *args), restart_opts[4096];
  int    nargs = 0;
  if (!args) {
    fprintf(stderr, "vesicle: error: out of memory\n");
    return 1;
  }
  args[nargs++] = argv[0];
  for (int i = 1; i + 1 < argc; i++)
    if (!strcmp(argv[i], "-restart")) {
      snprintf(restart_opts, sizeof restart_opts, "%s/run.opts", argv[i + 1]);
      FILE *fp = fopen(restart_opts, "r");
      if (!fp) {
        fprintf(stderr, "vesicle: error: -restart: '%s' is not a vesicle run folder (no run.opts)\n", argv[i + 1]);
        free(args);
        return 2;
      }
      fclose(fp);
      args[nargs++] = "-options_file";
      args[nargs++] = restart_opts;
    }
  for (int i = 1; i < argc; i++) args[nargs++] = argv[i];
  args[nargs] = NULL;
  /* SLEPc on top of PETSc: relax -index computes eigenpairs (analysis/index.c) */
  PetscCall(SlepcInitialize(&nargs, &args, NULL, NULL));
  PetscCall(HYPRE_Init());
  PetscCall(PetscPushErrorHandler(ErrorHandler, NULL));
  ierr = cmd(PETSC_COMM_WORLD);
  PetscCall(PetscPopErrorHandler());
  HYPRE_Finalize();
  if (SlepcFinalize()) return 1;
  free(args);
  return ierr == PETSC_ERR_USER_INPUT ? 2 : (ierr ? 1 : 0);
}
