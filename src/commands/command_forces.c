/* `vesicle forces`: the force field that holds a field in equilibrium (f = -(dEbar/dphi) grad phi,
 * with the multipliers that make dEbar/dphi smallest), its normal component and the neck, written
 * as forces.h5 with an XDMF side file ParaView shows (f as vectors for glyphs) and summary.json. */
#include "commands/commands.h"
#include "base/options.h"
#include "model/scene.h"
#include "model/shapes.h"
#include "model/model.h"
#include "run/output.h"
#include "analysis/path_analysis.h"
#include <math.h>
#include <stdio.h>

typedef struct {
  Scene             s;
  StepOptions       so;
  ConstraintOptions co;
  ProteinUnits      u;
  Model              m; /* grid, differences, energy model */
  StepContext       ctx;
  Image             im;
  ForceField        ff;
  Neck              neck;
  Output            out;
  char              dir[PETSC_MAX_PATH_LEN], given[16384];
} Forces;

static PetscErrorCode ReadInput(MPI_Comm comm, Forces *fo)
{
  PetscBool set;

  PetscFunctionBeginUser;
  PetscCall(OptionsRecord(comm, fo->given, sizeof fo->given));
  PetscCall(OptionsValidate(comm));
  PetscCall(SceneFromOptions(comm, &fo->s));
  PetscCall(StepOptionsFromOptions(comm, &fo->so));
  PetscCall(ConstraintOptionsFromOptions(comm, &fo->co));
  PetscCall(ProteinUnitsFromOptions(comm, &fo->u));
  PetscCall(OptGetString(comm, "-out", fo->dir, sizeof fo->dir, &set));
  PetscCheck(set && fo->dir[0], comm, PETSC_ERR_USER_INPUT, "-out: expected the output folder (forces writes forces.h5, forces.xmf and summary.json there)");
  PetscCall(GridCheckLayout(comm, fo->s.dim, fo->s.cells, fo->s.layout));
  if (fo->s.init[0]) PetscCall(FieldCheck(comm, &fo->s, "-init", fo->s.init, "phi"));
  else PetscCall(ShapesCheckInside(comm, &fo->s));
  PetscCall(OutputCheckFolder(comm, fo->dir, PETSC_FALSE, "", "forces"));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode SetUp(MPI_Comm comm, Forces *fo)
{
  PetscFunctionBeginUser;
  PetscCall(ReadInput(comm, fo));
  PetscCall(ModelCreate(comm, &fo->s, &fo->m));
  PetscCall(StepContextCreate(&fo->m.em, &fo->so, "forces", &fo->ctx));
  PetscCall(ImageCreate(fo->ctx.R, 0, &fo->im));
  fo->im.con.area = fo->co.area, fo->im.con.volume = fo->co.volume;
  if (fo->s.init[0]) PetscCall(FieldRead(&fo->m.g, fo->s.init, "phi", fo->im.phi));
  else PetscCall(ShapesFillField(&fo->s, &fo->m.g, fo->im.phi));
  /* a held centroid at the state's own: its multipliers are what holds it there */
  PetscCall(StepEvaluate(&fo->ctx, &fo->im));
  fo->im.con.V0 = fo->im.e.V;
  PetscCall(ConstraintsSetCentroid(comm, &fo->im.con, &fo->co, &fo->s, &fo->im.e));
  PetscCall(ForceFieldCreate(&fo->m.g, &fo->s, &fo->ff));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode WriteSummary(Forces *fo, double wall)
{
  const Energies *e = &fo->im.e;
  const Neck     *nk = &fo->neck;
  PetscReal       none = (PetscReal)NAN;
  char            text[8192], b[12][32], walls[512] = "", hold[256];

  PetscFunctionBeginUser;
  if (fo->ff.fw)
    snprintf(walls, sizeof walls, " \"E_W\": %.17g, \"A_contact\": %.17g, \"wall_force\": [%.17g, %.17g, %.17g],\n", (double)e->EW, (double)e->Acontact, (double)fo->ff.Fw[0], (double)fo->ff.Fw[1], (double)fo->ff.Fw[2]);
  snprintf(text, sizeof text,
           "{\"command\": \"forces\", \"init\": \"%s\", \"E\": %.17g, \"E_B\": %.17g, \"E_G\": %.17g, \"A\": %.17g, \"V\": %.17g, \"v\": %.17g,\n"
           " \"gamma\": %s, \"dp\": %s, \"residual\": %.17g, \"force_max\": %.17g, \"force_l2\": %.17g,\n"
           "%s%s \"neck\": %s, \"neck_r\": %s, \"neck_z\": %s, \"neck_Z\": %s, \"E_G_neck\": %s, \"E_G_neck_sharp\": %s, \"neck_r_nm\": %s, \"eps_nm\": %.17g, \"wall_s\": %.3f}\n",
           fo->s.init, (double)e->E, (double)e->EB, (double)e->EG, (double)e->A, (double)e->V, (double)e->v, JsonNumber(b[0], 32, fo->co.area ? fo->ff.gamma : none), JsonNumber(b[1], 32, fo->co.volume ? fo->ff.dp : none), (double)fo->ff.resnorm, (double)fo->ff.fmax,
           (double)fo->ff.fnorm, walls, JsonCentroid(hold, sizeof hold, &fo->im.con, fo->s.dim, fo->ff.hold), nk->found ? "true" : "false", JsonNumber(b[2], 32, nk->found ? nk->r : none), JsonNumber(b[3], 32, nk->found ? nk->z : none), JsonNumber(b[4], 32, nk->found ? nk->Z[1] : none), JsonNumber(b[5], 32, nk->found ? nk->EG : none),
           JsonNumber(b[6], 32, nk->found ? nk->EGsharp : none), JsonNumber(b[7], 32, nk->found ? nk->r * fo->u.eps_nm : none), (double)fo->u.eps_nm, wall);
  PetscCall(OutputWriteText(&fo->out, "summary.json", text));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Compute(MPI_Comm comm, Forces *fo)
{
  double        t0 = MPI_Wtime();
  char          xmf[PETSC_MAX_PATH_LEN];
  FieldData     f[5];
  XdmfAttribute a[5] = {{"forces.h5", "phi", "phi", PETSC_FALSE}, {"forces.h5", "force", "force", PETSC_TRUE}, {"forces.h5", "force_normal", "force_normal", PETSC_FALSE}, {"forces.h5", "residual", "residual", PETSC_FALSE}, {"forces.h5", "force_wall", "force_wall", PETSC_TRUE}};
  PetscInt      nf = 4;
  PetscReal     t = 0;

  PetscFunctionBeginUser;
  PetscCall(SetUp(comm, fo));
  PetscCall(ForceFieldCompute(&fo->ctx, &fo->im, &fo->ff));
  PetscCall(NeckMeasure(&fo->m.em, &fo->s, fo->im.phi, fo->ff.dens, &fo->neck));
  PetscCall(OutputOpen(comm, fo->dir, PETSC_FALSE, &fo->out));
  PetscCall(OutputWriteText(&fo->out, "run.opts", fo->given));
  f[0] = (FieldData){fo->im.phi, "phi", NULL}, f[1] = (FieldData){fo->ff.f, "force", NULL};
  f[2] = (FieldData){fo->ff.fn, "force_normal", NULL}, f[3] = (FieldData){fo->ff.R, "residual", NULL};
  if (fo->ff.fw) f[nf++] = (FieldData){fo->ff.fw, "force_wall", NULL};
  PetscCall(OutputWriteFields(&fo->out, &fo->s, &fo->m.g, "forces", nf, f, PETSC_FALSE, 0));
  PetscCall(OutputPath(&fo->out, "forces.xmf", xmf));
  PetscCall(XdmfWriteCollection(&fo->m.g, xmf, 1, nf, a, &t, PETSC_FALSE));
  PetscCall(WriteSummary(fo, MPI_Wtime() - t0));
  PetscCall(PetscFPrintf(comm, stderr, "forces: E = %.10f, gamma = %.6g, dp = %.6g, ||dEbar/dphi|| = %.3e, max |f| = %.3e (8 pi k / eps^4)%s; see %s\n", (double)fo->im.e.E, (double)fo->ff.gamma, (double)fo->ff.dp, (double)fo->ff.resnorm, (double)fo->ff.fmax, fo->neck.found ? ", a neck" : "", fo->dir));
  if (fo->ff.fw)
    PetscCall(PetscFPrintf(comm, stderr, "forces: the walls hold the membrane with E_W = %.10f over A_contact = %.6g eps^2 and push it with a net force (%.6g, %.6g, %.6g) (8 pi k / eps; force_wall in forces.h5)\n", (double)fo->im.e.EW, (double)fo->im.e.Acontact, (double)fo->ff.Fw[0], (double)fo->ff.Fw[1], (double)fo->ff.Fw[2]));
  if (fo->neck.found)
    PetscCall(PetscFPrintf(comm, stderr, "forces: neck r_n = %.4f eps (%.3f nm) at z = %.4f, boundary Z = %.4f; E_G^neck = %.6f, sharp %.6f (8 pi k)\n", (double)fo->neck.r, (double)(fo->neck.r * fo->u.eps_nm), (double)fo->neck.z, (double)fo->neck.Z[1], (double)fo->neck.EG, (double)fo->neck.EGsharp));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CommandForces(MPI_Comm comm)
{
  Forces *fo;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc1(1, &fo));
  PetscErrorCode ierr = Compute(comm, fo);
  PetscCall(OutputClose(&fo->out));
  PetscCall(ForceFieldDestroy(&fo->ff));
  PetscCall(ImageDestroy(&fo->im));
  PetscCall(StepContextDestroy(&fo->ctx));
  PetscCall(ModelDestroy(&fo->m));
  PetscCall(PetscFree(fo));
  PetscFunctionReturn(ierr);
}
