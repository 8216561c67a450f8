/* HDF5 fields through PETSc's parallel viewer: dataset /phi in natural (z, y, x) order, so h5py
 * and ParaView read it as an array, with the geometry and grid as attributes that -init checks. */
#include "field_io.h"
#include <petscviewerhdf5.h>
#include <hdf5.h>
#include <stdio.h>

PetscErrorCode FieldWrite(const Scene *s, Grid *g, Vec phi, const char *path)
{
  PetscViewer v;
  char        tmp[PETSC_MAX_PATH_LEN + 8];
  PetscMPIInt rank;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(tmp, sizeof tmp, "%s.tmp", path));
  PetscCall(PetscObjectSetName((PetscObject)phi, "phi"));
  PetscCall(PetscViewerHDF5Open(g->comm, tmp, FILE_MODE_WRITE, &v));
  PetscCall(VecView(phi, v));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/phi", "geometry", PETSC_STRING, GeometryNames[s->geometry]));
  const char *nk[3] = {"cells0", "cells1", "cells2"}, *lk[3] = {"domain0", "domain1", "domain2"};
  for (int d = 0; d < g->dim; d++) {
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/phi", nk[d], PETSC_INT, &g->N[d]));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/phi", lk[d], PETSC_REAL, &g->L[d]));
  }
  PetscCall(PetscViewerDestroy(&v));
  PetscCallMPI(MPI_Comm_rank(g->comm, &rank));
  if (!rank) PetscCheck(!rename(tmp, path), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot rename %s to %s", tmp, path);
  PetscCallMPI(MPI_Barrier(g->comm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* 0: fine, 1: cannot open, 2: not HDF5. Checked on rank 0 so every rank fails alike. */
static int FileState(const char *path)
{
  FILE *fp = fopen(path, "rb");
  if (!fp) return 1;
  fclose(fp);
  H5E_BEGIN_TRY { if (H5Fis_hdf5(path) <= 0) return 2; }
  H5E_END_TRY;
  return 0;
}

PetscErrorCode FieldRead(const Scene *s, Grid *g, const char *key, const char *path, Vec phi)
{
  PetscViewer v;
  PetscMPIInt rank;
  int         state = 0;
  PetscBool   has;
  char       *geom = NULL;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(g->comm, &rank));
  if (!rank) state = FileState(path);
  PetscCallMPI(MPI_Bcast(&state, 1, MPI_INT, 0, g->comm));
  PetscCheck(state != 1, g->comm, PETSC_ERR_USER_INPUT, "%s: cannot read '%s'", key, path);
  PetscCheck(state != 2, g->comm, PETSC_ERR_USER_INPUT, "%s: '%s' is not an HDF5 file", key, path);
  PetscCall(PetscViewerHDF5Open(g->comm, path, FILE_MODE_READ, &v));
  PetscCall(PetscViewerHDF5HasDataset(v, "/phi", &has));
  if (has) PetscCall(PetscViewerHDF5HasAttribute(v, "/phi", "geometry", &has));
  if (!has) PetscCall(PetscViewerDestroy(&v));
  PetscCheck(has, g->comm, PETSC_ERR_USER_INPUT, "%s: '%s' has no field /phi written by vesicle", key, path);
  PetscCall(PetscViewerHDF5ReadAttribute(v, "/phi", "geometry", PETSC_STRING, NULL, &geom));
  PetscBool same = (PetscBool)!strcmp(geom, GeometryNames[s->geometry]);
  char      msg[256] = "";
  if (!same) PetscCall(PetscSNPrintf(msg, sizeof msg, "geometry %s, not %s", geom, GeometryNames[s->geometry]));
  PetscCall(PetscFree(geom));
  const char *nk[3] = {"cells0", "cells1", "cells2"}, *lk[3] = {"domain0", "domain1", "domain2"};
  for (int d = 0; d < g->dim && same; d++) {
    PetscInt  n = 0;
    PetscReal L = 0;
    PetscCall(PetscViewerHDF5ReadAttribute(v, "/phi", nk[d], PETSC_INT, NULL, &n));
    PetscCall(PetscViewerHDF5ReadAttribute(v, "/phi", lk[d], PETSC_REAL, NULL, &L));
    if (n != g->N[d] || PetscAbsReal(L - g->L[d]) > 1e-12 * g->L[d]) {
      same = PETSC_FALSE;
      PetscCall(PetscSNPrintf(msg, sizeof msg, "%" PetscInt_FMT " cells over %g along direction %d, not %" PetscInt_FMT " over %g", n, (double)L, d, g->N[d], (double)g->L[d]));
    }
  }
  if (!same) PetscCall(PetscViewerDestroy(&v));
  PetscCheck(same, g->comm, PETSC_ERR_USER_INPUT, "%s: '%s' was written on another grid (%s)", key, path, msg);
  PetscCall(PetscObjectSetName((PetscObject)phi, "phi"));
  PetscCall(VecLoad(phi, v));
  PetscCall(PetscViewerDestroy(&v));
  PetscFunctionReturn(PETSC_SUCCESS);
}
