/* vesicle: the command-line entry. Picks the command, starts PETSc, and reports user-input
 * errors as one line (PETSC_ERR_USER_INPUT) while every other failure keeps PETSc's traceback. */
#include "commands/commands.h"
#include "commands/keys.h"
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

/* --help [KEY] anywhere, or --help-keys (the key reference's generated part, for tools/keys.py):
 * answered before PETSc starts; returns -1 when the arguments ask for no help. */
static int Help(int argc, char **argv)
{
  char usage[2048];

  OptionsSetTable(VesicleKeys, VesicleKeyCount, NULL, VesicleManual);
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--help-keys")) return OptionsPrintReference(stdout) ? 1 : 0;
    if (!IsHelp(argv[i])) continue;
    if (i + 1 < argc && strcmp(argv[i + 1], "-options_file")) return OptionsPrintKey(stdout, argv[i + 1]) ? 2 : 0;
    CommandsUsage(usage, sizeof usage);
    return OptionsPrintHelp(stdout, usage) ? 1 : 0;
  }
  return -1;
}

/* -restart DIR (and -run DIR) read the run's own options first (its run.opts), then the command
 * line's. One run folder only: two are no one run. */
static int RunFolderOptions(int argc, char **argv, char *path, size_t len)
{
  const char *dir = NULL, *key = NULL;

  path[0] = 0;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "-restart") && strcmp(argv[i], "-run")) continue;
    if (i + 1 >= argc || argv[i + 1][0] == '-') {
      fprintf(stderr, "vesicle: error: %s: missing value, expected DIR (a run folder)\n", argv[i]);
      return 2;
    }
    if (dir) {
      fprintf(stderr, "vesicle: error: %s: given twice ('%s' and '%s'); expected one run folder\n", argv[i], dir, argv[i + 1]);
      return 2;
    }
    dir = argv[i + 1], key = argv[i];
  }
  if (!dir) return 0;
  snprintf(path, len, "%s/run.opts", dir);
  FILE *fp = fopen(path, "r");
  if (!fp) {
    fprintf(stderr, "vesicle: error: %s: '%s' is not a vesicle run folder (no run.opts)\n", key, dir);
    return 2;
  }
  fclose(fp);
  return 0;
}

int main(int argc, char **argv)
{
  const Command *cmd;
  PetscErrorCode ierr;
  int            rc = Help(argc, argv);

  if (rc >= 0) return rc;
  if (argc < 2 || argv[1][0] == '-') {
    fprintf(stderr, "vesicle: error: expected a command first (energy, relax, string or forces); see vesicle --help\n");
    return 2;
  }
  if (!(cmd = CommandFind(argv[1]))) {
    fprintf(stderr, "vesicle: error: unknown command '%s', expected energy, relax, string or forces; see vesicle --help\n", argv[1]);
    return 2;
  }
  OptionsSetTable(VesicleKeys, VesicleKeyCount, cmd->name, VesicleManual);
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
  char restart_opts[4096];
  if ((rc = RunFolderOptions(argc, argv, restart_opts, sizeof restart_opts))) return rc;
  char **args = malloc((size_t)(argc + 3) * sizeof *args);
  int    nargs = 0;
  if (!args) {
    fprintf(stderr, "vesicle: error: out of memory\n");
    return 1;
  }
  args[nargs++] = argv[0];
  if (restart_opts[0]) args[nargs++] = "-options_file", args[nargs++] = restart_opts;
  for (int i = 1; i < argc; i++) args[nargs++] = argv[i];
  args[nargs] = NULL;
  /* SLEPc on top of PETSc: -index computes eigenpairs (analysis/index.c) */
  PetscCall(SlepcInitialize(&nargs, &args, NULL, NULL));
  PetscCall(HYPRE_Init());
  PetscCall(PetscPushErrorHandler(ErrorHandler, NULL));
  ierr = cmd->run(PETSC_COMM_WORLD);
  PetscCall(PetscPopErrorHandler());
  HYPRE_Finalize();
  if (SlepcFinalize()) return 1;
  free(args);
  return ierr == PETSC_ERR_USER_INPUT ? 2 : (ierr ? 1 : 0);
}
