/* HDF5 fields through PETSc's parallel viewer: dataset /phi in natural (z, y, x) order, so h5py
 * and ParaView read it as an array, with the geometry and grid as attributes that -init checks. */
#include "model/field_io.h"
#include "base/text_file.h"
#include <petscviewerhdf5.h>
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <errno.h>
#include <string.h>
#include <sys/statvfs.h>

void StateAttrsReal(StateAttrs *t, const char *name, PetscReal *x)
{
  if (t->n < STATE_MAX_ATTRS) t->a[t->n++] = (StateAttr){name, ATTR_REAL, x};
}

void StateAttrsInt(StateAttrs *t, const char *name, PetscInt *x)
{
  if (t->n < STATE_MAX_ATTRS) t->a[t->n++] = (StateAttr){name, ATTR_INT, x};
}

void StateAttrsBool(StateAttrs *t, const char *name, PetscBool *x)
{
  if (t->n < STATE_MAX_ATTRS) t->a[t->n++] = (StateAttr){name, ATTR_BOOL, x};
}

/* Attributes are stored as doubles: h5py reads them as numbers, and PetscInt values of a run
 * (steps, counts) are exact in a double. */
PetscReal StateAttrGet(const StateAttr *a)
{
  switch (a->type) {
  case ATTR_INT:
    return (PetscReal) * (PetscInt *)a->ptr;
  case ATTR_BOOL:
    return *(PetscBool *)a->ptr ? 1 : 0;
  default:
    return *(PetscReal *)a->ptr;
  }
}

void StateAttrSet(const StateAttr *a, PetscReal v)
{
  switch (a->type) {
  case ATTR_INT:
    *(PetscInt *)a->ptr = (PetscInt)v;
    break;
  case ATTR_BOOL:
    *(PetscBool *)a->ptr = (PetscBool)(v != 0);
    break;
  default:
    *(PetscReal *)a->ptr = v;
  }
}

static PetscErrorCode WriteDataset(const Scene *s, Grid *g, PetscViewer v, const FieldData *f)
{
  const char *nk[3] = {"cells0", "cells1", "cells2"}, *lk[3] = {"domain0", "domain1", "domain2"};
  char        ds[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(ds, sizeof ds, "/%s", f->name));
  PetscCall(PetscObjectSetName((PetscObject)f->v, f->name));
  PetscCall(VecView(f->v, v));
  PetscCall(PetscViewerHDF5WriteAttribute(v, ds, "geometry", PETSC_STRING, GeometryNames[s->geometry]));
  for (int d = 0; d < g->dim; d++) {
    PetscCall(PetscViewerHDF5WriteAttribute(v, ds, nk[d], PETSC_INT, &g->N[d]));
    PetscCall(PetscViewerHDF5WriteAttribute(v, ds, lk[d], PETSC_REAL, &g->L[d]));
  }
  for (PetscInt a = 0; f->attrs && a < f->attrs->n; a++) {
    PetscReal x = StateAttrGet(&f->attrs->a[a]);
    PetscCall(PetscViewerHDF5WriteAttribute(v, ds, f->attrs->a[a].name, PETSC_REAL, &x));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The innermost message of HDF5's error stack (the system call's, when there is one). */
static herr_t DeepestError(unsigned n, const H5E_error2_t *e, void *buf)
{
  if (n == 0 && e->desc) snprintf((char *)buf, 256, "%s", e->desc);
  return 0;
}

/* Bytes free in the folder of path, or -1 if unknown. */
static double FreeBytes(const char *path)
{
  char           dir[PETSC_MAX_PATH_LEN];
  struct statvfs fs;
  char          *slash;

  snprintf(dir, sizeof dir, "%s", path);
  slash = strrchr(dir, '/');
  if (slash) *slash = 0;
  else snprintf(dir, sizeof dir, ".");
  return statvfs(dir, &fs) ? -1 : (double)fs.f_bavail * (double)fs.f_frsize;
}

/* Why a write failed, as well as can be told: errno is not kept by HDF5 and MPI-IO, so a full
 * disk is recognised by the free space left, and anything else is HDF5's innermost message. */
static void FailureReason(const char *path, const char *hdf5msg, char *why, size_t len)
{
  double room = FreeBytes(path);
  if (room >= 0 && room < 65536) snprintf(why, len, "%s", strerror(ENOSPC));
  else snprintf(why, len, "%s", hdf5msg[0] ? hdf5msg : "HDF5 error");
}

/* A full disk is found before HDF5 is asked to write: a write that fails inside HDF5 leaves its
 * file open in HDF5's tables (closing it at MPI_Finalize can crash) and the other ranks inside a
 * collective call, so only an abort gets out of it. The estimate is the data plus an allowance
 * for HDF5's metadata and attributes (measured: 2 to 5 kB per dataset) and the file's own. */
static PetscErrorCode CheckRoom(Grid *g, const char *path, PetscInt n, const FieldData *f)
{
  PetscMPIInt rank;
  double      need = 8192, room = 0;
  int         full = 0;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < n; i++) {
    PetscInt size;
    PetscCall(VecGetSize(f[i].v, &size)); /* a vector field holds several values per cell */
    need += (double)size * sizeof(PetscScalar) + 8192;
  }
  PetscCallMPI(MPI_Comm_rank(g->comm, &rank));
  if (!rank) room = FreeBytes(path), full = room >= 0 && room < need;
  PetscCallMPI(MPI_Bcast(&full, 1, MPI_INT, 0, g->comm));
  PetscCallMPI(MPI_Bcast(&room, 1, MPI_DOUBLE, 0, g->comm));
  PetscCheck(!full, g->comm, PETSC_ERR_FILE_WRITE, "cannot write %s: %s (it needs about %.0f kB, %.0f kB are free)", path, strerror(ENOSPC), need / 1024, room / 1024);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode WriteAll(const Scene *s, Grid *g, const char *tmp, PetscInt n, const FieldData *f, char *hdf5msg)
{
  PetscViewer    v    = NULL;
  PetscErrorCode ierr = PetscViewerHDF5Open(g->comm, tmp, FILE_MODE_WRITE, &v);

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < n && !ierr; i++) ierr = WriteDataset(s, g, v, &f[i]);
  /* closing is collective, and after a failure it may not complete: the process aborts instead */
  if (!ierr) ierr = PetscViewerDestroy(&v);
  if (ierr) H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, DeepestError, hdf5msg);
  PetscCall(ierr);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The one line of a failed write, then out by an abort: the other ranks may be waiting inside
 * a collective HDF5 call this rank has left, and even a lone rank's HDF5 holds the failed file
 * open (its shutdown at MPI_Finalize can crash on it). */
static PetscErrorCode WriteFailed(Grid *g, const char *path, const char *tmp, const char *hdf5msg)
{
  char why[256];

  PetscFunctionBeginUser;
  (void)remove(tmp);
  FailureReason(path, hdf5msg, why, sizeof why);
  fprintf(stderr, "vesicle: error: cannot write %s: %s\n", path, why);
  fflush(stderr);
  MPI_Abort(g->comm, 1);
  SETERRQ(g->comm, PETSC_ERR_FILE_WRITE, "cannot write %s: %s", path, why); /* not reached */
}

PetscErrorCode FieldWrite(const Scene *s, Grid *g, const char *path, PetscInt n, const FieldData *f)
{
  char           tmp[PETSC_MAX_PATH_LEN + 8], hdf5msg[256] = "";
  PetscMPIInt    rank;
  PetscErrorCode ierr;
  H5E_auto2_t    efunc;
  void          *edata;
  int            err = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(tmp, sizeof tmp, "%s.tmp", path));
  PetscCall(CheckRoom(g, path, n, f));
  /* the failure is reported here, in one line: neither PETSc's traceback nor HDF5's stack */
  H5Eget_auto2(H5E_DEFAULT, &efunc, &edata);
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  ierr = WriteAll(s, g, tmp, n, f, hdf5msg);
  PetscCall(PetscPopErrorHandler());
  H5Eset_auto2(H5E_DEFAULT, efunc, edata);
  if (ierr) PetscCall(WriteFailed(g, path, tmp, hdf5msg));
  PetscCallMPI(MPI_Comm_rank(g->comm, &rank));
  if (!rank && rename(tmp, path)) err = errno;
  PetscCall(CollectiveErrno(g->comm, err, path));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CollectiveErrno(MPI_Comm comm, int err, const char *what)
{
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, comm));
  PetscCheck(!err, comm, PETSC_ERR_FILE_WRITE, "cannot write %s: %s", what, strerror(err));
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
static void CheckFile(const Scene *s, const char *key, const char *path, const char *name, char *msg, size_t len)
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
    hid_t d = f >= 0 ? H5Dopen2(f, name, H5P_DEFAULT) : -1;
    char  geom[64] = "";
    if (f < 0) snprintf(msg, len, "%s: '%s' is not an HDF5 file", key, path);
    else if (d < 0 || !ReadStringAttr(d, "geometry", geom, sizeof geom)) snprintf(msg, len, "%s: '%s' has no field /%s written by vesicle", key, path, name);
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

PetscErrorCode FieldCheck(MPI_Comm comm, const Scene *s, const char *key, const char *path, const char *name)
{
  PetscMPIInt rank;
  char        msg[PETSC_MAX_PATH_LEN + 256] = "";

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (!rank) CheckFile(s, key, path, name, msg, sizeof msg);
  PetscCallMPI(MPI_Bcast(msg, sizeof msg, MPI_CHAR, 0, comm));
  PetscCheck(!msg[0], comm, PETSC_ERR_USER_INPUT, "%s", msg);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FieldRead(Grid *g, const char *path, const char *name, Vec v)
{
  PetscViewer viewer;

  PetscFunctionBeginUser;
  PetscCall(PetscViewerHDF5Open(g->comm, path, FILE_MODE_READ, &viewer));
  PetscCall(PetscObjectSetName((PetscObject)v, name));
  PetscCall(VecLoad(v, viewer));
  PetscCall(PetscViewerDestroy(&viewer));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FieldReadState(Grid *g, const char *key, const char *path, const char *name, StateAttrs *t)
{
  PetscViewer v;
  char        ds[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(ds, sizeof ds, "/%s", name));
  PetscCall(PetscViewerHDF5Open(g->comm, path, FILE_MODE_READ, &v));
  for (PetscInt a = 0; a < t->n; a++) {
    PetscBool has;
    PetscReal x;
    PetscCall(PetscViewerHDF5HasAttribute(v, ds, t->a[a].name, &has));
    PetscCheck(has, g->comm, PETSC_ERR_USER_INPUT, "%s: '%s' lacks the state attribute '%s' of %s", key, path, t->a[a].name, ds);
    PetscCall(PetscViewerHDF5ReadAttribute(v, ds, t->a[a].name, PETSC_REAL, NULL, &x));
    StateAttrSet(&t->a[a], x);
  }
  PetscCall(PetscViewerDestroy(&v));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The mesh of every field of g in XDMF's order (slowest direction first). */
static void XdmfMesh(Grid *g, char dims[64], char org[128], char sp[128])
{
  /* XDMF lists the slowest direction first (origin and spacing too, in both ParaView readers); the
   * cell centres are the nodes of a co-rectilinear mesh. An r-z field is a 3D mesh one point thick
   * at z = 0, so ParaView opens it face-on with r along x and z along y (a 2DCoRectMesh lands in
   * its y-z plane, edge-on). The data item declares the 2D dataset (Nz, Nr) as (1, Nz, Nr), which
   * both the "Xdmf Reader" and the "Xdmf3 Reader" of ParaView 5.11 take as is (a Function or
   * HyperSlab wrapper loses the array in the Xdmf3 reader); the HDF5 file keeps its 2D shape. */
  if (g->dim == 2) {
    snprintf(dims, 64, "1 %d %d", (int)g->N[1], (int)g->N[0]);
    snprintf(org, 128, "0 %.17g %.17g", 0.5 * g->h[1], 0.5 * g->h[0]);
    snprintf(sp, 128, "%.17g %.17g %.17g", g->h[0], g->h[1], g->h[0]);
  } else {
    snprintf(dims, 64, "%d %d %d", (int)g->N[2], (int)g->N[1], (int)g->N[0]);
    snprintf(org, 128, "%.17g %.17g %.17g", 0.5 * g->h[2], 0.5 * g->h[1], 0.5 * g->h[0]);
    snprintf(sp, 128, "%.17g %.17g %.17g", g->h[2], g->h[1], g->h[0]);
  }
}

/* One uniform grid at time t with the attributes a[0..nattr) (a vector's dataset holds 3 values
 * per cell, last: ParaView's glyphs need three components, also in r-z). */
static int XdmfGrid(Grid *g, char *text, size_t len, PetscInt nattr, const XdmfAttribute *a, PetscReal t, const char *indent)
{
  char dims[64], org[128], sp[128];
  int  k;

  XdmfMesh(g, dims, org, sp);
  k = snprintf(text, len,
               "%s<Grid Name=\"%s\" GridType=\"Uniform\">\n%s <Time Value=\"%.17g\"/>\n"
               "%s <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"%s\"/>\n"
               "%s <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n%s  <DataItem Dimensions=\"3\" Format=\"XML\">%s</DataItem>\n%s  <DataItem Dimensions=\"3\" Format=\"XML\">%s</DataItem>\n%s </Geometry>\n",
               indent, a[0].dataset, indent, (double)t, indent, dims, indent, indent, org, indent, sp, indent);
  for (PetscInt i = 0; i < nattr && (size_t)k < len; i++)
    k += snprintf(text + k, len - k,
                  "%s <Attribute Name=\"%s\" AttributeType=\"%s\" Center=\"Node\">\n%s  <DataItem Dimensions=\"%s%s\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s:/%s</DataItem>\n%s </Attribute>\n",
                  indent, a[i].name, a[i].vector ? "Vector" : "Scalar", indent, dims, a[i].vector ? " 3" : "", a[i].h5, a[i].dataset, indent);
  if ((size_t)k < len) k += snprintf(text + k, len - k, "%s</Grid>\n", indent);
  return k;
}

PetscErrorCode XdmfWrite(Grid *g, const char *xmf, const char *h5name, const char *name, PetscReal t)
{
  XdmfAttribute a = {h5name, name, name, PETSC_FALSE};

  PetscFunctionBeginUser;
  PetscCall(XdmfWriteCollection(g, xmf, 1, 1, &a, &t, PETSC_FALSE));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode XdmfWriteSeries(Grid *g, const char *xmf, const char *h5name, PetscInt n, const char *const *names, const char *attr, const PetscReal *t)
{
  XdmfAttribute *a;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(n, &a));
  for (PetscInt i = 0; i < n; i++) a[i] = (XdmfAttribute){h5name, names[i], attr, PETSC_FALSE};
  PetscCall(XdmfWriteCollection(g, xmf, n, 1, a, t, PETSC_TRUE));
  PetscCall(PetscFree(a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode XdmfWriteCollection(Grid *g, const char *xmf, PetscInt n, PetscInt nattr, const XdmfAttribute *a, const PetscReal *t, PetscBool series)
{
  PetscMPIInt rank;
  size_t      len = 1024 + (1024 + 512 * (size_t)nattr) * (size_t)n;
  char       *text;
  int         err = 0, k;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(g->comm, &rank));
  PetscCall(PetscMalloc1(len, &text));
  k = snprintf(text, len, "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n");
  if (series) k += snprintf(text + k, len - k, "  <Grid Name=\"%s\" GridType=\"Collection\" CollectionType=\"Temporal\">\n", a[0].name);
  for (PetscInt i = 0; i < n; i++) k += XdmfGrid(g, text + k, len - k, nattr, a + i * nattr, t[i], series ? "   " : "  ");
  if (series) k += snprintf(text + k, len - k, "  </Grid>\n");
  k += snprintf(text + k, len - k, " </Domain>\n</Xdmf>\n");
  PetscCheck((size_t)k < len, g->comm, PETSC_ERR_PLIB, "%s: XDMF buffer too small", xmf);
  if (!rank) err = TextFileWrite(xmf, text);
  PetscCall(PetscFree(text));
  PetscCall(CollectiveErrno(g->comm, err, xmf));
  PetscFunctionReturn(PETSC_SUCCESS);
}
