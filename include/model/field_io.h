/* Fields in HDF5: named datasets with the grid they live on as attributes, so -init and -restart
 * can refuse a file written on another grid, plus a table of scalar state attributes (a
 * checkpoint's run state). Files are written to a temporary name and renamed, and a write that
 * fails (a full disk) leaves nothing half-written in place and stops every rank. */
#pragma once
#include "model/scene.h"
#include "base/grid.h"

typedef enum { ATTR_REAL, ATTR_INT, ATTR_BOOL } StateAttrType;

/* One scalar of a run's state, by address: the same table writes and reads it, so the two cannot
 * drift apart. */
typedef struct {
  const char   *name;
  StateAttrType type;
  void         *ptr;
} StateAttr;

#define STATE_MAX_ATTRS 48

typedef struct {
  PetscInt  n;
  StateAttr a[STATE_MAX_ATTRS];
} StateAttrs;

void StateAttrsReal(StateAttrs *t, const char *name, PetscReal *x);
void StateAttrsInt(StateAttrs *t, const char *name, PetscInt *x);
void StateAttrsBool(StateAttrs *t, const char *name, PetscBool *x);
/* One attribute's value as a double (the file's type), and back. */
PetscReal StateAttrGet(const StateAttr *a);
void      StateAttrSet(const StateAttr *a, PetscReal v);

/* One dataset of a field file: the vector, its name, and its state attributes (or NULL). */
typedef struct {
  Vec               v;
  const char       *name;
  const StateAttrs *attrs;
} FieldData;

/* Write n datasets on the grid's communicator to path (through path.tmp). Too little room in the
 * folder is a PETSC_ERR_FILE_WRITE error on every rank before anything is written; a write that
 * fails all the same prints one line naming path and the reason, removes path.tmp and aborts
 * every rank (a rank that failed inside HDF5's collective calls cannot be waited for). path
 * itself is never touched by a failure. */
PetscErrorCode FieldWrite(const Scene *s, Grid *g, const char *path, PetscInt n, const FieldData *f);
/* Read dataset name of a file FieldCheck accepted into v. */
PetscErrorCode FieldRead(Grid *g, const char *path, const char *name, Vec v);
/* Read the state attributes of dataset name into the table's addresses; a missing one is a
 * user-input error naming key. */
PetscErrorCode FieldReadState(Grid *g, const char *key, const char *path, const char *name, StateAttrs *t);
/* An XDMF side file so ParaView opens dataset name of h5name (relative to the .xmf) at time t.
 * Rank 0 writes it; a failure is an error on every rank. */
PetscErrorCode XdmfWrite(Grid *g, const char *xmf, const char *h5name, const char *name, PetscReal t);
/* One XDMF file that ParaView steps through as a time series: dataset names[i] of h5name at time
 * t[i], every one shown as the attribute attr (a string's images, t the image's index). */
PetscErrorCode XdmfWriteSeries(Grid *g, const char *xmf, const char *h5name, PetscInt n, const char *const *names, const char *attr, const PetscReal *t);
/* One attribute of an XDMF grid: dataset of the HDF5 file h5 (relative to the .xmf), shown as
 * name; a vector's dataset holds 3 values per cell. */
typedef struct {
  const char *h5, *dataset, *name;
  PetscBool   vector;
} XdmfAttribute;

/* n grids at times t[i], grid i showing the attributes a[i nattr .. (i + 1) nattr) (named after
 * the first one's dataset); with series, as a temporal collection ParaView steps through. */
PetscErrorCode XdmfWriteCollection(Grid *g, const char *xmf, PetscInt n, PetscInt nattr, const XdmfAttribute *a, const PetscReal *t, PetscBool series);
/* Check, before any grid is built, that path holds dataset name written by vesicle on the
 * scene's geometry and grid; anything else is a one-line user-input error naming key. */
PetscErrorCode FieldCheck(MPI_Comm comm, const Scene *s, const char *key, const char *path, const char *name);
/* errno from rank 0 of comm to every rank, and then, if it is not 0, the same error on all of
 * them: "what: strerror". For the files rank 0 writes alone (logs, summaries, XDMF). */
PetscErrorCode CollectiveErrno(MPI_Comm comm, int err, const char *what);
