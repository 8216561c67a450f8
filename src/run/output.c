/* The output folder. Every check that rank 0 makes alone is broadcast before anyone goes on. */
#include "run/output.h"
#include "base/text_file.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

PetscErrorCode OutputPath(const Output *out, const char *name, char path[PETSC_MAX_PATH_LEN])
{
  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, PETSC_MAX_PATH_LEN, "%s/%s", out->dir, name));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OutputCheckFolder(MPI_Comm comm, const char *dir, PetscBool restart, const char *checkpoint, const char *cmd)
{
  struct stat sb;
  char        ck[PETSC_MAX_PATH_LEN];
  PetscMPIInt rank;
  int         state = 0;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(PetscSNPrintf(ck, sizeof ck, "%s/%s", dir, checkpoint));
  if (!rank) state = restart ? (stat(ck, &sb) ? 2 : 0) : (stat(dir, &sb) ? 0 : 1);
  PetscCallMPI(MPI_Bcast(&state, 1, MPI_INT, 0, comm));
  /* a command without checkpoints (forces) has nothing to continue */
  PetscCheck(state != 1 || checkpoint[0], comm, PETSC_ERR_USER_INPUT, "-out: '%s' exists; expected a new folder", dir);
  PetscCheck(state != 1, comm, PETSC_ERR_USER_INPUT, "-out: '%s' exists; use -restart %s to continue that run, or another folder", dir, dir);
  PetscCheck(state != 2, comm, PETSC_ERR_USER_INPUT, "-restart: '%s' has no %s (not a vesicle %s folder, or no checkpoint yet)", dir, checkpoint, cmd);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* mkdir -p: the run's folder and any missing parents; 0 or errno. */
static int MakeDirs(const char *dir)
{
  char path[PETSC_MAX_PATH_LEN];
  snprintf(path, sizeof path, "%s", dir);
  for (char *p = path + 1; *p; p++)
    if (*p == '/') {
      *p = 0;
      if (mkdir(path, 0777) && errno != EEXIST) return errno;
      *p = '/';
    }
  return mkdir(path, 0777) ? errno : 0;
}

PetscErrorCode OutputOpen(MPI_Comm comm, const char *dir, PetscBool restart, Output *out)
{
  int err = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(out, sizeof *out));
  out->comm = comm;
  PetscCallMPI(MPI_Comm_rank(comm, &out->rank));
  PetscCall(PetscStrncpy(out->dir, dir, sizeof out->dir));
  if (!restart && !out->rank) err = MakeDirs(dir);
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, comm));
  PetscCheck(!err, comm, PETSC_ERR_USER_INPUT, "-out: cannot create '%s': %s", dir, strerror(err));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OutputClose(Output *out)
{
  PetscFunctionBeginUser;
  if (out->log) fclose(out->log);
  out->log = NULL;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OutputWriteText(Output *out, const char *name, const char *text)
{
  char path[PETSC_MAX_PATH_LEN];
  int  err = 0;

  PetscFunctionBeginUser;
  PetscCall(OutputPath(out, name, path));
  if (!out->rank) err = TextFileWrite(path, text);
  PetscCall(CollectiveErrno(out->comm, err, path));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The rows of a log kept on a restart: the header and every row of a step below keep_below. */
static int CutLog(const char *path, PetscInt keep_below)
{
  char  tmp[PETSC_MAX_PATH_LEN + 8], line[8192];
  FILE *in, *out;
  int   err = 0;

  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  errno = 0;
  if (!(in = fopen(path, "r"))) return errno ? errno : EIO;
  if (!(out = fopen(tmp, "w"))) {
    err = errno ? errno : EIO;
    fclose(in);
    return err;
  }
  while (!err && fgets(line, sizeof line, in)) {
    long step = -1;
    if (line[0] >= '0' && line[0] <= '9' && (sscanf(line, "%ld,", &step) != 1 || step >= keep_below)) continue;
    err = TextFileAppend(out, line);
  }
  fclose(in);
  if (fclose(out) && !err) err = errno ? errno : EIO;
  if (!err && rename(tmp, path)) err = errno;
  if (err) (void)remove(tmp);
  return err;
}

PetscErrorCode OutputLogOpen(Output *out, const char *name, const char *header, PetscBool restart, PetscInt keep_below)
{
  char path[PETSC_MAX_PATH_LEN];
  int  err = 0;

  PetscFunctionBeginUser;
  PetscCall(OutputPath(out, name, path));
  PetscCall(PetscStrncpy(out->logpath, path, sizeof out->logpath));
  if (!out->rank) {
    if (restart) err = CutLog(path, keep_below);
    errno = 0;
    if (!err && !(out->log = fopen(path, restart ? "a" : "w"))) err = errno ? errno : EIO;
    if (!err && !restart) err = TextFileAppend(out->log, header);
  }
  PetscCall(CollectiveErrno(out->comm, err, path));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OutputLogRow(Output *out, const char *row)
{
  int err = 0;

  PetscFunctionBeginUser;
  if (!out->rank) err = TextFileAppend(out->log, row);
  PetscCall(CollectiveErrno(out->comm, err, out->logpath));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OutputWriteFields(Output *out, const Scene *s, Grid *g, const char *stem, PetscInt n, const FieldData *f, PetscBool xdmf, PetscReal t)
{
  char h5[PETSC_MAX_PATH_LEN], xmf[PETSC_MAX_PATH_LEN], p5[PETSC_MAX_PATH_LEN], px[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(h5, sizeof h5, "%s.h5", stem));
  PetscCall(PetscSNPrintf(xmf, sizeof xmf, "%s.xmf", stem));
  PetscCall(OutputPath(out, h5, p5));
  PetscCall(OutputPath(out, xmf, px));
  PetscCall(FieldWrite(s, g, p5, n, f));
  if (xdmf) PetscCall(XdmfWrite(g, px, h5, f[0].name, t));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A JSON number, or null for inf and nan (JSON has neither). */
const char *JsonNumber(char *buf, size_t len, PetscReal x)
{
  if (isfinite((double)x)) snprintf(buf, len, "%.17g", (double)x);
  else snprintf(buf, len, "null");
  return buf;
}

const char *JsonCentroid(char *buf, size_t len, const Constraints *c, PetscInt dim, const PetscReal f[3])
{
  char   x[3][32], F[3][32];
  size_t n = 0;

  buf[0] = 0;
  if (!(c->centroid[0] || c->centroid[1] || c->centroid[2])) return buf;
  for (PetscInt d = 0; d < dim; d++) {
    JsonNumber(x[d], 32, c->centroid[d] ? c->c0[d] : (PetscReal)NAN);
    JsonNumber(F[d], 32, c->centroid[d] ? -f[d] * c->V0 : (PetscReal)NAN);
  }
  n += (size_t)snprintf(buf + n, len - n, " \"centroid\": [%s", x[0]);
  for (PetscInt d = 1; d < dim && n < len; d++) n += (size_t)snprintf(buf + n, len - n, ", %s", x[d]);
  if (n < len) n += (size_t)snprintf(buf + n, len - n, "], \"centroid_force\": [%s", F[0]);
  for (PetscInt d = 1; d < dim && n < len; d++) n += (size_t)snprintf(buf + n, len - n, ", %s", F[d]);
  if (n < len) snprintf(buf + n, len - n, "],\n");
  return buf;
}
