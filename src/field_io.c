/* HDF5 fields through PETSc's parallel viewer: dataset /phi in natural (z, y, x) order, so h5py
 * and ParaView read it as an array, with the geometry and grid as attributes that -init checks. */
#include "field_io.h"
#include <petscviewerhdf5.h>
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

PetscErrorCode FieldWrite(const Scene *s, Grid *g, Vec phi, const char *path)
{
  PetscFunctionBeginUser;
  PetscCall(FieldWriteWithState(s, g, phi, path, 0, NULL));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FieldWriteWithState(const Scene *s, Grid *g, Vec phi, const char *path, PetscInt nattr, const FieldAttr *attr)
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
  for (PetscInt a = 0; a < nattr; a++) PetscCall(PetscViewerHDF5WriteAttribute(v, "/phi", attr[a].name, PETSC_REAL, &attr[a].value));
  PetscCall(PetscViewerDestroy(&v));
  PetscCallMPI(MPI_Comm_rank(g->comm, &rank));
  if (!rank) PetscCheck(!rename(tmp, path), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot rename %s to %s", tmp, path);
  PetscCallMPI(MPI_Barrier(g->comm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Reads the string attribute name of /phi into buf; PETSc writes fixed-length strings. */
static int ReadStringAttr(hid_t ds, const char *name, char *buf, size_t len)
{
  int   ok = 0;
  hid_t at = H5Aopen(ds, name, H5P_DEFAULT);
  if (at < 0) return 0;
  hid_t ft = H5Aget_type(at);
  if (H5Tget_class(ft) == H5T_STRING && !H5Tis_variable_str(ft) && H5Tget_size(ft) < len) {
    buf[H5Tget_size(ft)] = 0;
    ok = H5Aread(at, ft, buf) >= 0;
  }
  H5Tclose(ft);
  H5Aclose(at);
  return ok;
}

static int ReadNumberAttr(hid_t ds, const char *name, double *v)
{
  hid_t at = H5Aopen(ds, name, H5P_DEFAULT);
  if (at < 0) return 0;
  int ok = H5Aread(at, H5T_NATIVE_DOUBLE, v) >= 0;
  H5Aclose(at);
  return ok;
}

/* The whole check on one rank, before any grid exists: an empty msg means the file fits. */
static void CheckFile(const Scene *s, const char *key, const char *path, char *msg, size_t len)
{
  FILE *fp = fopen(path, "rb");
  msg[0]   = 0;
  if (!fp) {
    snprintf(msg, len, "%s: cannot read '%s'", key, path);
    return;
  }
  fclose(fp);
  H5E_BEGIN_TRY
  {
    hid_t f = H5Fis_hdf5(path) > 0 ? H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT) : -1;
    hid_t d = f >= 0 ? H5Dopen2(f, "/phi", H5P_DEFAULT) : -1;
    char  geom[64] = "";
    if (f < 0) snprintf(msg, len, "%s: '%s' is not an HDF5 file", key, path);
    else if (d < 0 || !ReadStringAttr(d, "geometry", geom, sizeof geom)) snprintf(msg, len, "%s: '%s' has no field /phi written by vesicle", key, path);
    else if (strcmp(geom, GeometryNames[s->geometry])) snprintf(msg, len, "%s: '%s' was written on another grid (geometry %s, not %s)", key, path, geom, GeometryNames[s->geometry]);
    else
      for (int dir = 0; dir < s->dim && !msg[0]; dir++) {
        char   nk[32], lk[32];
        double n = -1, L = -1;
        snprintf(nk, sizeof nk, "cells%d", dir);
        snprintf(lk, sizeof lk, "domain%d", dir);
        if (!ReadNumberAttr(d, nk, &n) || !ReadNumberAttr(d, lk, &L)) snprintf(msg, len, "%s: '%s' has no grid attributes", key, path);
        else if (n != (double)s->cells[dir] || fabs(L - s->domain[dir]) > 1e-12 * s->domain[dir])
          snprintf(msg, len, "%s: '%s' was written on another grid (%g cells over %g along direction %d, not %d over %g)", key, path, n, L, dir, (int)s->cells[dir], (double)s->domain[dir]);
      }
    if (d >= 0) H5Dclose(d);
    if (f >= 0) H5Fclose(f);
  }
  H5E_END_TRY;
}

PetscErrorCode FieldCheck(MPI_Comm comm, const Scene *s, const char *key, const char *path)
{
  PetscMPIInt rank;
  char        msg[PETSC_MAX_PATH_LEN + 256] = "";

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (!rank) CheckFile(s, key, path, msg, sizeof msg);
  PetscCallMPI(MPI_Bcast(msg, sizeof msg, MPI_CHAR, 0, comm));
  PetscCheck(!msg[0], comm, PETSC_ERR_USER_INPUT, "%s", msg);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FieldRead(Grid *g, const char *path, Vec phi)
{
  PetscViewer v;

  PetscFunctionBeginUser;
  PetscCall(PetscViewerHDF5Open(g->comm, path, FILE_MODE_READ, &v));
  PetscCall(PetscObjectSetName((PetscObject)phi, "phi"));
  PetscCall(VecLoad(phi, v));
  PetscCall(PetscViewerDestroy(&v));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FieldReadState(Grid *g, const char *path, PetscInt nattr, FieldAttr *attr)
{
  PetscViewer v;

  PetscFunctionBeginUser;
  PetscCall(PetscViewerHDF5Open(g->comm, path, FILE_MODE_READ, &v));
  for (PetscInt a = 0; a < nattr; a++) {
    PetscBool has;
    PetscCall(PetscViewerHDF5HasAttribute(v, "/phi", attr[a].name, &has));
    PetscCheck(has, g->comm, PETSC_ERR_USER_INPUT, "-restart: checkpoint '%s' lacks '%s'", path, attr[a].name);
    PetscCall(PetscViewerHDF5ReadAttribute(v, "/phi", attr[a].name, PETSC_REAL, NULL, &attr[a].value));
  }
  PetscCall(PetscViewerDestroy(&v));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode XdmfWrite(Grid *g, const char *xmf, const char *h5name, PetscReal t)
{
  PetscMPIInt rank;
  FILE       *fp;
  char        dims[64], org[128], sp[128], tmp[PETSC_MAX_PATH_LEN + 8];

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(g->comm, &rank));
  if (rank) PetscFunctionReturn(PETSC_SUCCESS);
  /* XDMF lists the slowest direction first; the cell centres are the nodes of a co-rectilinear mesh */
  if (g->dim == 2) {
    snprintf(dims, sizeof dims, "%d %d", (int)g->N[1], (int)g->N[0]);
    snprintf(org, sizeof org, "%.17g %.17g", 0.5 * g->h[1], 0.5 * g->h[0]);
    snprintf(sp, sizeof sp, "%.17g %.17g", g->h[1], g->h[0]);
  } else {
    snprintf(dims, sizeof dims, "%d %d %d", (int)g->N[2], (int)g->N[1], (int)g->N[0]);
    snprintf(org, sizeof org, "%.17g %.17g %.17g", 0.5 * g->h[2], 0.5 * g->h[1], 0.5 * g->h[0]);
    snprintf(sp, sizeof sp, "%.17g %.17g %.17g", g->h[2], g->h[1], g->h[0]);
  }
  snprintf(tmp, sizeof tmp, "%s.tmp", xmf);
  fp = fopen(tmp, "w");
  PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write %s", tmp);
  fprintf(fp,
          "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n  <Grid Name=\"phi\" GridType=\"Uniform\">\n   <Time Value=\"%.17g\"/>\n"
          "   <Topology TopologyType=\"%dDCoRectMesh\" Dimensions=\"%s\"/>\n"
          "   <Geometry GeometryType=\"%s\">\n    <DataItem Dimensions=\"%d\" Format=\"XML\">%s</DataItem>\n    <DataItem Dimensions=\"%d\" Format=\"XML\">%s</DataItem>\n   </Geometry>\n"
          "   <Attribute Name=\"phi\" AttributeType=\"Scalar\" Center=\"Node\">\n    <DataItem Dimensions=\"%s\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s:/phi</DataItem>\n   </Attribute>\n"
          "  </Grid>\n </Domain>\n</Xdmf>\n",
          (double)t, (int)g->dim, dims, g->dim == 2 ? "ORIGIN_DXDY" : "ORIGIN_DXDYDZ", (int)g->dim, org, (int)g->dim, sp, dims, h5name);
  fclose(fp);
  PetscCheck(!rename(tmp, xmf), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot rename %s", tmp);
  PetscFunctionReturn(PETSC_SUCCESS);
}
