/* `vesicle energy`: build the scene's field and report E_B, E_G, E, A, V and v, as a table or as
 * one JSON object on stdout. -repeat N times N evaluations and keeps the fastest (benchmarks). */
#include "commands/commands.h"
#include "base/options.h"
#include "model/scene.h"
#include "model/model.h"
#include "model/shapes.h"
#include "run/output.h"
#include "model/field_io.h"
#include <stdio.h>
#include <unistd.h>

/* A -save path must be writable before any work starts: nothing is half-written. */
static PetscErrorCode CheckWritable(MPI_Comm comm, const char *path)
{
  PetscMPIInt rank;
  int         ok = 1;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (!rank) {
    char  tmp[PETSC_MAX_PATH_LEN + 8];
    FILE *fp;
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    fp = fopen(tmp, "wb");
    ok = fp != NULL;
    if (fp) fclose(fp), remove(tmp);
  }
  PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, comm));
  PetscCheck(ok, comm, PETSC_ERR_USER_INPUT, "-save: cannot write '%s'", path);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Formatted with the C library, not PetscPrintf, whose %g appends a '.' ("-1."): not JSON. */
static PetscErrorCode Report(MPI_Comm comm, const Scene *s, const Energies *e, PetscBool json, double wall, PetscInt ncells)
{
  PetscMPIInt size, rank;
  const char *ax[2][3] = {{"r", "z", ""}, {"x", "y", "z"}};
  char        out[2048], walls[512] = "", kg[64];
  const char *field = GaussModulusKind(&s->kG_field);

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (s->walls.on && json) snprintf(walls, sizeof walls, "\"E_W\": %.17g, \"A_contact\": %.17g, \"adhesion\": %.17g, ", (double)e->EW, (double)e->Acontact, (double)s->walls.W);
  else if (s->walls.on) snprintf(walls, sizeof walls, "  E_W  %.10g  (8 pi k, walls: in E)\n  A_c  %.10g  (eps^2, in the adhesive band)\n", (double)e->EW, (double)e->Acontact);
  if (json) snprintf(kg, sizeof kg, "\"kG_field\": \"%s\", ", field);
  else if (s->kG_field.on) snprintf(kg, sizeof kg, "k_G/k a field of %s", field);
  else snprintf(kg, sizeof kg, "k_G/k = %g", (double)s->kG);
  if (json) {
    char cells[128] = "", dom[128] = "", sym[64] = "", b[64], kgc[32];
    for (int d = 0; d < s->dim; d++) {
      snprintf(b, sizeof b, "%s%d", d ? ", " : "", (int)s->cells[d]);
      PetscCall(PetscStrlcat(cells, b, sizeof cells));
      snprintf(b, sizeof b, "%s%.17g", d ? ", " : "", (double)s->domain[d]);
      PetscCall(PetscStrlcat(dom, b, sizeof dom));
      if (s->symmetry[d]) {
        snprintf(b, sizeof b, "%s\"%s\"", sym[0] ? ", " : "", ax[s->geometry][d]);
        PetscCall(PetscStrlcat(sym, b, sizeof sym));
      }
    }
    snprintf(out, sizeof out,
             "{\"command\": \"energy\", \"geometry\": \"%s\", \"fd\": \"%s\", \"quadrature\": \"%s\", \"kG\": %s, %s\"m\": %.17g, "
             "\"cells\": [%s], \"domain\": [%s], \"symmetry\": [%s], \"ranks\": %d, "
             "\"E_B\": %.17g, \"E_G\": %.17g, \"E\": %.17g, \"A\": %.17g, \"V\": %.17g, \"v\": %.17g, %s\"wall_s\": %.6g, \"cells_per_s\": %.6g}\n",
             GeometryNames[s->geometry], FDSchemeNames[s->fd], QuadratureNames[s->quadrature], JsonNumber(kgc, sizeof kgc, GaussModulusConstant(&s->kG_field, s->kG)), kg, (double)s->m, cells, dom, sym, size, (double)e->EB, (double)e->EG, (double)e->E, (double)e->A, (double)e->V, (double)e->v, walls, wall,
             ncells / wall);
  } else {
    snprintf(out, sizeof out,
             "vesicle energy: %s (%s), %d cells, %d rank%s, fd %s, quadrature %s\n"
             "  E_B  %.10g  (8 pi k)\n  E_G  %.10g  (8 pi k, %s)\n%s  E    %.10g  (8 pi k)\n"
             "  A    %.10g  (eps^2)\n  V    %.10g  (eps^3)\n  v    %.10g  (reduced volume)\n"
             "  time %.3g s per evaluation (%.3g cells/s)\n",
             GeometryNames[s->geometry], s->dim == 2 ? "r, z" : "x, y, z", (int)ncells, size, size > 1 ? "s" : "", FDSchemeNames[s->fd], QuadratureNames[s->quadrature], (double)e->EB, (double)e->EG + 0.0, kg, walls, (double)e->E,
             (double)e->A, (double)e->V, (double)e->v, wall, ncells / wall);
  }
  if (!rank) {
    fputs(out, stdout);
    fflush(stdout);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

typedef struct {
  Scene       s;
  Model        m; /* grid, differences, energy model */
  Vec         phi;
} EnergyRun;

/* Options to energies; every key is checked before any grid is built. */
static PetscErrorCode Evaluate(MPI_Comm comm, EnergyRun *r)
{
  Energies  e;
  PetscBool json, save;
  PetscInt  repeat;
  char      savepath[PETSC_MAX_PATH_LEN];
  double    best = 1e300;

  PetscFunctionBeginUser;
  PetscCall(OptionsValidate(comm));
  PetscCall(SceneFromOptions(comm, &r->s));
  PetscCall(OptGetBool(comm, "-json", &json, NULL));
  PetscCall(OptGetInt(comm, "-repeat", &repeat, NULL));
  PetscCheck(repeat >= 1, comm, PETSC_ERR_USER_INPUT, "-repeat: expected a positive integer, got %" PetscInt_FMT, repeat);
  PetscCall(OptGetString(comm, "-save", savepath, sizeof savepath, &save));
  PetscCheck(!save || savepath[0], comm, PETSC_ERR_USER_INPUT, "-save: missing value, expected FILE.h5");
  if (save) PetscCall(CheckWritable(comm, savepath));
  PetscCall(GridCheckLayout(comm, r->s.dim, r->s.cells, r->s.layout));
  if (r->s.init[0]) PetscCall(FieldCheck(comm, &r->s, "-init", r->s.init, "phi"));
  else PetscCall(ShapesCheckInside(comm, &r->s));
  PetscCall(ModelCreate(comm, &r->s, &r->m));
  PetscCall(DMCreateGlobalVector(r->m.g.da, &r->phi));
  if (r->s.init[0]) PetscCall(FieldRead(&r->m.g, r->s.init, "phi", r->phi));
  else PetscCall(ShapesFillField(&r->s, &r->m.g, r->phi));
  for (PetscInt k = 0; k < repeat; k++) {
    PetscCallMPI(MPI_Barrier(comm));
    double t0 = MPI_Wtime();
    PetscCall(EnergyEvaluate(&r->m.em, r->phi, &e));
    double t = MPI_Wtime() - t0;
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &t, 1, MPI_DOUBLE, MPI_MAX, comm));
    best = PetscMin(best, t);
  }
  PetscCall(Report(comm, &r->s, &e, json, best, r->m.g.N[0] * r->m.g.N[1] * r->m.g.N[2]));
  if (save) {
    FieldData f[2] = {{r->phi, "phi", NULL}, {r->m.em.kf.k, "kG", NULL}}; /* k_G's field, for -kG_file */
    PetscCall(FieldWrite(&r->s, &r->m.g, savepath, r->m.em.kf.k ? 2 : 1, f));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CommandEnergy(MPI_Comm comm)
{
  EnergyRun r;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&r, sizeof r));
  PetscErrorCode ierr = Evaluate(comm, &r);
  /* every destroy accepts what was never made, so an error part-way frees all the same */
  PetscCall(VecDestroy(&r.phi));
  PetscCall(ModelDestroy(&r.m));
  PetscFunctionReturn(ierr);
}
