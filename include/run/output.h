/* A run's output folder, shared by every driver: the folder itself (refused if it exists, kept on
 * a restart), the options file, a CSV log cut back on restart, text files written whole or not at
 * all, and field files with XDMF side files. Rank 0 writes the text; every failure is an error
 * on every rank of the communicator, so no rank waits for one that stopped. */
#pragma once
#include "model/field_io.h"
#include "model/constraints.h"

typedef struct {
  MPI_Comm    comm;
  PetscMPIInt rank;
  char        dir[PETSC_MAX_PATH_LEN];
  FILE       *log; /* rank 0 */
  char        logpath[PETSC_MAX_PATH_LEN];
} Output;

/* Before any work: a new run's folder (key -out) must not exist, a restarted one (key -restart)
 * must hold the file checkpoint (empty: a command without checkpoints, which cannot continue a
 * run); cmd names the command in the messages. */
PetscErrorCode OutputCheckFolder(MPI_Comm comm, const char *dir, PetscBool restart, const char *checkpoint, const char *cmd);
/* Make a new run's folder and missing parents, or take a restarted run's. */
PetscErrorCode OutputOpen(MPI_Comm comm, const char *dir, PetscBool restart, Output *out);
PetscErrorCode OutputClose(Output *out);
PetscErrorCode OutputPath(const Output *out, const char *name, char path[PETSC_MAX_PATH_LEN]);
/* Rank 0 writes DIR/name whole or not at all. */
PetscErrorCode OutputWriteText(Output *out, const char *name, const char *text);
/* DIR/name: new with its header, or on a restart cut back to the rows whose first column (the
 * step) is below keep_below, then appended to. */
PetscErrorCode OutputLogOpen(Output *out, const char *name, const char *header, PetscBool restart, PetscInt keep_below);
/* One row, flushed: a full disk shows here and stops every rank. */
PetscErrorCode OutputLogRow(Output *out, const char *row);
/* DIR/stem.h5 with the n datasets and, with xdmf, DIR/stem.xmf showing the first at time t. */
PetscErrorCode OutputWriteFields(Output *out, const Scene *s, Grid *g, const char *stem, PetscInt n, const FieldData *f, PetscBool xdmf, PetscReal t);
/* x as a JSON number in buf, or null for inf and nan (JSON has neither); returns buf. */
const char *JsonNumber(char *buf, size_t len, PetscReal x);
/* A held centroid's summary members, ' "centroid": [...], "centroid_force": [...],' and a
 * newline, one entry per grid direction (null where not held), or "" when none is held; returns
 * buf. The force is -f_d V0, in 8 pi k / eps, with f the multipliers (c's, or the least-squares
 * ones of a force field): moving the vesicle by a changes the Lagrangian's f_d G_d by f_d V0 a. */
const char *JsonCentroid(char *buf, size_t len, const Constraints *c, PetscInt dim, const PetscReal f[3]);
