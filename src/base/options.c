/* The key table behind --help and behind the check that every option given is one the program
 * or PETSc/hypre knows, plus strict value parsers: a bad value stops the run before any work,
 * with one line naming the key and what was expected. */
#include "base/options.h"
#include <ctype.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

typedef struct {
  const char *name; /* without the leading dash; "shape<N>_..." keys are matched by pattern */
  const char *arg;  /* what the value looks like; NULL for a flag without a value */
  const char *def;
  const char *unit;
  const char *help;
} KeyInfo;

static const KeyInfo keys[] = {
  {"options_file", "FILE", "none", "", "read keys from FILE (one '-key value' per line, or YAML with -options_file_yaml)"},
  {"geometry", "axisymmetric|cartesian", "axisymmetric", "", "axisymmetric (r, z) grid with the axis at r = 0, or 3D Cartesian (x, y, z)"},
  {"domain", "Lr,Lz | Lx,Ly,Lz", "40,40 | 40,40,40", "eps", "domain lengths; the domain runs from 0 to L along every direction"},
  {"cells", "nr,nz | nx,ny,nz", "80,80 | 40,40,40", "", "cell counts"},
  {"fd", "c4|e2|spectral", "c4", "", "derivatives: compact fourth order, second-order central, or cosine/sine transforms (one rank)"},
  {"skip_bulk", "REAL", "1e-12", "", "c4: a grid line whose input varies by less than this (an odd one: stays within it of 0) gets derivative 0 without a solve (0: off; e2 and spectral never skip)"},
  {"quadrature", "midpoint|corrected", "midpoint", "", "midpoint rule, or midpoint with the axis/wall end correction (fourth order in r)"},
  {"kG", "REAL", "-1", "k", "Gaussian modulus k_G / k"},
  {"m", "REAL", "0", "1/eps", "spontaneous curvature m* = m eps"},
  {"symmetry", "x,y,z | z", "none", "", "axes whose lower wall is a symmetry plane; reported E, A, V are then those of the whole vesicle"},
  {"shape<N>_type", "sphere|torus|cylinder|capsule", "none", "", "shape N (0, 1, ...) of the initial field; shapes combine as a union"},
  {"shape<N>_center", "0,z | x,y,z", "the domain centre (r-z: 0,Lz/2)", "eps", "centre of shape N (axisymmetric: 0,z on the axis)"},
  {"shape<N>_radius", "R | R,r", "10 | 20,10", "eps", "radius (torus: major, minor)"},
  {"shape<N>_length", "REAL", "20", "eps", "capsule: length of the straight part"},
  {"shape<N>_axis", "x|y|z", "z", "", "axis of a torus, cylinder or capsule (axisymmetric: z)"},
  {"shape<N>_modulation", "a,wavelength", "none", "eps", "cylinder, capsule: radius R (1 + a cos(2 pi t / wavelength)) along the axis (seeds pearling)"},
  {"noise", "a[,seed]", "off (seed 1)", "", "add a reproducible uniform perturbation in [-a, a] to the field built from shapes (a hash of seed and cell index: the same on any rank count; not re-applied on -restart)"},
  {"init", "FILE.h5", "none", "", "read the initial field from a file written by vesicle (same geometry and grid)"},
  {"save", "FILE.h5", "none", "", "energy: also write the field to FILE.h5 (readable by -init)"},
  {"json", NULL, "off", "", "print exactly one JSON object on stdout"},
  {"repeat", "N", "1", "", "energy: evaluate N times and report the fastest (benchmarks)"},
  {"out", "DIR", "none", "", "relax, string, forces: output folder (must not exist): log.csv, summary.json, final.h5 (string: mep.csv, string.h5, forces.h5, forces.csv; forces: forces.h5), snapshots, checkpoint.h5"},
  {"restart", "DIR", "none", "", "relax, string: continue the run in DIR from its checkpoint up to -steps / -t_end (counted from the run's start)"},
  {"dt", "REAL", "80 (linearized) | 1 (stabilized) | 1e4 (newton)", "tau", "relax, string: time step dt*; the linearized step's default was measured over the validation scenes (fewest solves per unit time without an energy rise; 160 saves 10 % more), the stabilized step is stable to about 1.6; newton: the first pseudo-time step"},
  {"mobility", "REAL", "1", "", "relax, string: mobility M* = 8 pi k M tau / eps^3"},
  {"beta", "REAL", "1.5", "", "relax, string: stabilization of the implicit step, P = (I - s Lap_2)^2, s^2 = beta dt M c (>= 9/8)"},
  {"steps", "N", "100000", "", "relax, string: largest number of steps (a cap: the validation scenes reach their steady states in 335 to about 60000 linearized steps)"},
  {"t_end", "REAL", "none", "tau", "relax, string: stop at this time instead of after -steps"},
  {"tol", "REAL", "1e-9 | 1e-8 (string)", "", "string: converged when the largest image displacement per unit time, over the path's length, is below tol, the largest residual (normal to the path at interior images) below rtol times its first value, and every image's constraints within ctol. relax: steady state when |E_aug(n) - E_aug(n-1)| / (dt |E_aug(n)|) < tol, the residual's volume-weighted L2 norm is below rtol times its first value, every constraint on has |A/A0 - 1|, |V/V0 - 1| < ctol, and the energy still to come is below etol. summary.json E_to_go is Aitken's extrapolation of the energy history (null with -anderson, whose iterates are no time history), for information"},
  {"rtol", "REAL", "1e-4", "", "relax, string: residual tolerance of the steady state (see -tol)"},
  {"ctol", "REAL", "1e-8", "", "relax, string: constraint tolerance of the steady state (see -tol)"},
  {"etol", "REAL", "1e-8", "", "relax: the steady state also needs the energy still to come, estimated from the residual's rate of decay over the last tenth of the run (max |dE_aug| q/(1 - q), q the residual's ratio per step), below this fraction of E: a slow mode passes the local tests long before its end; 0: off"},
  {"every", "N", "100 | 0 (string)", "", "relax, string: snapshot interval in steps (string: the whole string; 0: none)"},
  {"checkpoint_every", "N", "100", "", "relax, string: checkpoint interval in steps (and at the end)"},
  {"constrain", "area,volume | area | volume | none", "area,volume", "", "relax, string: the constraints held (how: -constraint_method)"},
  {"A0", "REAL", "initial A", "eps^2", "relax, string: area target (whole vesicle)"},
  {"V0", "REAL", "initial V", "eps^3", "relax, string: volume target (whole vesicle)"},
  {"M1", "REAL", "auto", "8 pi k / eps^4", "relax, string: area penalty (auto: 0.5 / (dt M <dA, P^-1 dA>))"},
  {"M2", "REAL", "auto", "8 pi k / eps^6", "relax, string: volume penalty (auto: 1 / (dt M <dV, P^-1 dV>))"},
  {"solver", "auto|pfmg|smg|jacobi|fft", "auto", "", "relax, string: the Helmholtz solves: hypre PCG preconditioned by pfmg, smg or jacobi, or fft: the direct cosine-transform solve (one rank only; fastest); auto = fft on one rank, pfmg on more"},
  {"solver_tol", "REAL", "1e-4", "", "relax, string: relative tolerance of each Helmholtz solve (the correction form makes the steady state independent of it; 1e-8 halves the speed of a step and changes the path by ~1e-9)"},
  {"step", "linearized|stabilized|newton", "linearized", "", "relax, string: linearized: (I + beta dt M c L^2) delta = -dt M R with L = Lap_2 - W''(phi^n), by FGMRES (the slow modes move at large dt); stabilized: P delta = -dt M R with the fixed P = (I - s Lap_2)^2 (the paper's dynamics at small dt); newton (relax and string; in a string every interior image held to the hyperplane normal to the path, the climbing image on its saddle: -string_dt_max, -string_newton_rtol): one Newton-Krylov iteration of PETSc's SNES per step on phi and the multipliers, (I/(dt M) + J) on phi with dt grown by the residual's fall (-newton_pc, -newton_dt_max; PETSc's -snes_ and -ksp_ options apply: -snes_monitor, -ksp_monitor, -snes_converged_reason, -ksp_rtol (default 1e-4), -ksp_max_it (default 300; a solve cut there is still taken: -snes_max_linear_solve_fail 1 refuses it), -ksp_type (default fgmres, right-preconditioned; gmres, left-preconditioned, with -newton_pc helmholtz)); t counts iterations, -etol is off unless given"},
  {"constraint_method", "projection|augmented", "projection", "", "relax, string: the multipliers that put A and V exactly on target after each step, or the paper's augmented Lagrangian"},
  {"newton_pc", "factored|helmholtz|linearized", "factored", "", "relax -step newton: the preconditioner of the phi block of the Newton system: factored, c K^2 with K = sigma + W''(phi) - Lap_2 (W'' frozen at the iterate; the principal part of the bending Jacobian c L^2, exact on the interface's shape modes), each K by CG preconditioned with (2 - Lap_2) (-newton_factored_shift, -newton_factored_ksp_*), FGMRES outside; helmholtz, the pair (4c + 1/(dt M)) (I - Lap_2/2)^2 (the bulk of c L^2: cheaper per Krylov iteration, the better choice on small grids and for the string's images), left-preconditioned GMRES; or the linearized operator (I + dt M c L^2) by its own FGMRES (-ksp_step_rtol); the multipliers by their Schur complement in each"},
  {"newton_jacobian", "fd|analytic", "fd", "", "relax -step newton: the Jacobian-vector product: a finite difference of the residual (PETSc's MFFD, -mat_mffd_*), or the second variation of the energy (the exact linearization of the compact scheme's mu_B + mu_G and dA/dphi)"},
  {"newton_dt_max", "REAL", "1e10", "tau", "relax -step newton: largest pseudo-time step; the step starts at -dt and grows by the fall of a smooth norm of the residual (switched evolution relaxation), at least doubling after an iteration that lowered it; at 1e10 the step is Newton's own"},
  {"index", "K", "0 (none)", "", "relax: at the final state (string, with -climb: at the climbing image, summary saddle_index and saddle_eigenvalues, the unstable mode in saddle.h5), the K lowest eigenpairs (K <= 32) of the constrained Hessian (the second variation with the least-squares multipliers, on the tangent space of the constraints on) by SLEPc (generalized Davidson preconditioned by the Helmholtz pair; -eps_ and -st_ options apply): summary.json index (the eigenvalues below -4e-6 c, c the bending coefficient) and eigenvalues (L2), the modes in modes.h5 (mode_000, ...) with modes.xmf; 0 at a minimum, 1 at a transition state"},
  {"newton_factored_shift", "REAL", "0.1", "1/eps^2", "relax -step newton -newton_pc factored: the shift sigma of K = sigma + W''(phi) - Lap_2, which keeps K positive definite (Lap_2 errs on the interface's profile by O(h^2), so K is indefinite at small sigma: its CG then doubles sigma); the inner CG takes -newton_factored_ksp_ options (default -newton_factored_ksp_rtol 1e-2)"},
  {"newton_deflate", "H", "0", "eps", "relax -step newton: the interface's shape modes, (1 - phi^2) times the hats of a coarse grid of spacing H, solved exactly inside the preconditioner (one Jacobian product per mode and iteration; the Helmholtz pair misses them); 0: none"},
  {"newton_update", "linear|profile", "profile", "", "relax -step newton (string: every image's step): how a Newton step is added to phi: linear, phi - delta, cut to max |delta| = 0.1; profile, in u = atanh(phi) inside the interface (|phi| < 0.999, linear in the bulk beyond 0.9999), where a displacement of the interface is linear, cut to a shift of u of 1 (sqrt(2) eps)"},
  {"newton_merit", "residual|energy", "energy", "", "relax -step newton (string: the free ends): what cuts a step: residual, only a more than 10-fold rise of a smooth norm of the residual (halving); energy, first, for a step that descends the Lagrangian E + gamma (A - A0) + dp (V - V0) by more than 1e-6 of it, a backtracking search on it (Armijo, the minimum of a parabola); an uphill step (towards a saddle) is left to the residual's rule"},
  {"ksp_step_rtol", "REAL", "1e-3", "", "relax, string: relative tolerance of the linearized step's FGMRES solve"},
  {"anderson", "INT", "0", "", "relax: Anderson mixing of the last N steps (0: off); the same fixed point, reached in far fewer steps for slow shape modes (a torus: ~1e4 steps to a residual 2e-8 of its first, the plain step 3.8e-4 after 40000); the energy need not fall every step, it can climb towards a saddle (two spheres), and a restart starts a new history; use with -constraint_method projection"},
  {"progress", "SECONDS", "5", "s", "relax, string: interval of the progress line on stderr (0: none)"},
  {"images", "N", "24", "", "string: number of images along the path (>= 3)"},
  {"reparam", "linear|cubic", "linear", "", "string: interpolation of the re-placement at equal arc length: piecewise linear (the paper's) or the not-a-knot cubic spline; both keep V exactly, neither A (the next step's projection puts it back)"},
  {"string_ends", "relax|free|fixed", "relax", "", "string: the end images: relax: each relaxed alone to its minimum first, then pinned (the paper's free ends at one image's cost, not the string's); free: relaxed within the string, as in the paper; fixed: pinned as given"},
  {"string_ends_rtol", "REAL", "1e-6", "", "string: -string_ends relax stops each end when its residual is below this fraction of its first"},
  {"string_ends_steps", "N", "100000", "", "string: -string_ends relax: largest number of steps per end"},
  {"string_ends_newton", NULL, "off", "", "string: -string_ends relax by Newton-Krylov (relax -step newton's solver, its -newton_* keys, the first pseudo-time step -dt) instead of the string's step"},
  {"string_upwind", "true|false", "true", "", "string: correct each interior image's step for its uphill neighbour's (an implicit upwind sweep): the normal step's tangent otherwise carries wrinkles along the string, unstable above a dt that falls like the image spacing squared; the fixed point is unchanged"},
  {"string_tangent", "central|spline", "central", "", "string: the interior images' tangent: the central difference of the neighbours, or the slope of the cubic spline through the string (closer to the path: on Mueller-Brown 42 times at 81 images; use with -string_upwind)"},
  {"string_dt_max", "REAL", "200", "", "string -step newton: the largest pseudo-time step of an interior image's Newton iteration: the cap starts at 200 (or this, if smaller) when Newton takes over and rises with the fall of the largest residual below that point, up to this (the climbing image's grows further as its own residual falls; the ends' go to -newton_dt_max). Far from the path a large step throws the images off; near it the soft shape modes need one (input/fusion_small.opts: 2000)"},
  {"string_newton_rtol", "REAL", "0.1", "", "string -step newton: the images take the linearized step (dt 50) until the largest residual is this fraction of its first, then Newton's: a first path's images are no steady profiles (interpolated interfaces, phi inside the spinodal), where the Jacobian is indefinite and a Newton step throws the image off (measured on input/fusion_small.opts: E 1.3 -> 51 in one iteration)"},
  {"climb", NULL, "off", "", "string: once the string has settled (-climb_rtol), the highest interior image climbs to the saddle (its gradient reflected along the path), the images on either side re-placed separately"},
  {"climb_rtol", "REAL", "1e-2", "", "string: the climbing image starts when the largest residual is below this fraction of its first"},
  {"init_path", "FILE,FILE,... | DIR", "built in", "", "string: the first path: field files written by vesicle in path order, or a relax folder (its snap_*.h5 in order, then final.h5), re-sampled at equal arc length; without it, the k_G = 0 merge of the scene's shapes (touching spheres grow a neck into a dumbbell)"},
  {"init_apart", "d1,d2,...", "none", "eps", "string: the first path starts with the scene's pair drawn apart by these distances, largest first (two shapes along the line between them; one shape away from its symmetry plane), then follows -init_path or the merge: the paper's rigid approach of separated spheres"},
  {"init_merge_steps", "N", "20000", "", "string: largest number of steps of the built-in path's merge"},
  {"init_merge_rtol", "REAL", "1e-2", "", "string: the built-in path's merge stops once one vesicle is left and its residual has fallen to this fraction of its peak after the merge (the neck then widens slowly; the string's free end finishes it)"},
  {"kappa_kT", "REAL", "20", "k_BT", "string: bending rigidity k in k_BT, for the barriers in k_BT and the protein force in pN (E in 8 pi k)"},
  {"eps_nm", "REAL", "0.8333", "nm", "string, forces: the interface width eps in nm, for the neck radius and the protein force (the paper: 6 eps = 5 nm, the bilayer's thickness)"},
};
static const size_t nkeys = sizeof(keys) / sizeof(keys[0]);

/* Prefixes of PETSc and hypre options: the program passes these through untouched. */
static const char *const petsc_prefixes[] = {"help", "version", "options_", "log", "info", "malloc", "memory_", "on_error", "fp_trap", "start_in_debugger", "debugger", "stop_for_debugger", "no_signal_handler", "check_pointer", "objects_", "skip_petscrc", "petsc", "history", "error_output", "mpi", "use_gpu", "device", "viewer_", "vec_", "mat_", "pc_", "ksp_", "snes_", "ts_", "tao_", "dm_", "da_", "sf_", "is_", "mg_", "fieldsplit_", "newton_factored_ksp_", "hypre", "eps_", "st_", "bv_", "ds_", "rg_", "slepc", "draw", "nox", "saws", "sys", "vecscatter", "matload", "blas", "omp", "cuda", "hip", "kokkos", NULL};

static PetscBool IsPetscKey(const char *name)
{
  for (int i = 0; petsc_prefixes[i]; i++)
    if (!strncmp(name, petsc_prefixes[i], strlen(petsc_prefixes[i]))) return PETSC_TRUE;
  return PETSC_FALSE;
}

/* Match "shape12_radius" against "shape<N>_radius"; *num gets 12. */
static PetscBool MatchPattern(const char *pattern, const char *name, long *num)
{
  const char *p = strstr(pattern, "<N>");
  if (!p) return (PetscBool)!strcmp(pattern, name);
  size_t pre = (size_t)(p - pattern);
  if (strncmp(name, pattern, pre)) return PETSC_FALSE;
  const char *s = name + pre;
  if (!isdigit((unsigned char)*s)) return PETSC_FALSE;
  char *end;
  *num = strtol(s, &end, 10);
  return (PetscBool)!strcmp(end, p + 3);
}

static const KeyInfo *FindKey(const char *name, long *num)
{
  for (size_t i = 0; i < nkeys; i++)
    if (MatchPattern(keys[i].name, name, num)) return &keys[i];
  return NULL;
}

PetscErrorCode OptionsPrintHelp(FILE *out)
{
  PetscFunctionBeginUser;
  fprintf(out, "usage: vesicle COMMAND [-options_file FILE] [-key value ...]\n\n"
               "commands:\n"
               "  energy   evaluate E_B, E_G, E, A, V and the reduced volume v of the initial field\n"
               "  relax    constrained Allen-Cahn relaxation of the initial field (-out DIR)\n"
               "  string   minimal energy path between two states by the string method: its saddle\n"
               "           and barriers, the necks, force fields and protein force along it (-out DIR)\n"
               "  forces   the force field f = -(dEbar/dphi) grad phi that holds a field in equilibrium,\n"
               "           and its neck (-init FILE.h5 -out DIR)\n\n"
               "Lengths are in units of eps, energies in units of 8 pi k. Every key can be given in a\n"
               "scene file (input/*.opts) and overridden on the command line. PETSc and hypre options\n"
               "(-log_view, -malloc_debug, ...) pass through.\n\nkeys:\n");
  for (size_t i = 0; i < nkeys; i++) {
    char lhs[96];
    snprintf(lhs, sizeof lhs, "-%s %s", keys[i].name, keys[i].arg ? keys[i].arg : "");
    fprintf(out, "  %-46s %s\n  %-46s   default: %s%s%s\n", lhs, keys[i].help, "", keys[i].def, keys[i].unit[0] ? "  unit: " : "", keys[i].unit);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OptionsValidate(MPI_Comm comm)
{
  PetscInt N;
  char   **names, **values;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsLeftGet(NULL, &N, &names, &values));
  PetscErrorCode err = PETSC_SUCCESS;
  char           msg[512] = "";
  for (PetscInt i = 0; i < N && !err; i++) {
    long           num = -1;
    const KeyInfo *k   = FindKey(names[i], &num);
    if (!k) {
      if (IsPetscKey(names[i])) continue;
      snprintf(msg, sizeof msg, "-%s: unknown key (see vesicle --help for the keys)", names[i]);
      err = PETSC_ERR_USER_INPUT;
    } else if (k->arg && (!values[i] || !values[i][0])) {
      snprintf(msg, sizeof msg, "-%s: missing value, expected %s", names[i], k->arg);
      err = PETSC_ERR_USER_INPUT;
    } else if (num >= OPTIONS_MAX_N) {
      snprintf(msg, sizeof msg, "-%s: at most %d shapes (numbered 0 to %d)", names[i], OPTIONS_MAX_N, OPTIONS_MAX_N - 1);
      err = PETSC_ERR_USER_INPUT;
    } else if (num >= 0 && strcmp(k->name, "shape<N>_type")) {
      char      tkey[64];
      PetscBool has;
      snprintf(tkey, sizeof tkey, "-shape%ld_type", num);
      PetscCall(PetscOptionsHasName(NULL, NULL, tkey, &has));
      if (!has) {
        snprintf(msg, sizeof msg, "-%s: no %s is given for this shape", names[i], tkey);
        err = PETSC_ERR_USER_INPUT;
      }
    }
  }
  PetscCall(PetscOptionsLeftRestore(NULL, &N, &names, &values));
  PetscCheck(!err, comm, PETSC_ERR_USER_INPUT, "%s", msg);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OptGetString(MPI_Comm comm, const char *key, const char *def, char *val, size_t len, PetscBool *set)
{
  PetscBool flg = PETSC_FALSE;

  PetscFunctionBeginUser;
  (void)comm; /* reading cannot fail; the parsers that use it report on it */
  PetscCall(PetscStrncpy(val, def, len));
  PetscCall(PetscOptionsGetString(NULL, NULL, key, val, len, &flg));
  if (set) *set = flg;
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscBool ParseReal(const char *s, PetscReal *v)
{
  char *end;
  errno    = 0;
  double d = strtod(s, &end);
  while (*end && isspace((unsigned char)*end)) end++;
  if (end == s || *end || errno == ERANGE || d != d) return PETSC_FALSE;
  *v = (PetscReal)d;
  return PETSC_TRUE;
}

PetscErrorCode OptGetReal(MPI_Comm comm, const char *key, PetscReal def, PetscReal *val, PetscBool *set)
{
  char      buf[256];
  PetscBool flg = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(OptGetString(comm, key, "", buf, sizeof buf, &flg));
  *val = def;
  if (flg) PetscCheck(ParseReal(buf, val), comm, PETSC_ERR_USER_INPUT, "%s: expected a number, got '%s'", key, buf);
  if (set) *set = flg;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OptGetInt(MPI_Comm comm, const char *key, PetscInt def, PetscInt *val, PetscBool *set)
{
  PetscReal r;
  PetscBool flg = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(OptGetReal(comm, key, (PetscReal)def, &r, &flg));
  PetscCheck(r == (PetscReal)(PetscInt)r, comm, PETSC_ERR_USER_INPUT, "%s: expected an integer, got %g", key, (double)r);
  *val = (PetscInt)r;
  if (set) *set = flg;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OptGetBool(MPI_Comm comm, const char *key, PetscBool def, PetscBool *val, PetscBool *set)
{
  char      buf[64];
  PetscBool flg = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsHasName(NULL, NULL, key, &flg));
  *val = def;
  if (flg) {
    PetscCall(OptGetString(comm, key, "", buf, sizeof buf, NULL));
    if (!buf[0] || !strcmp(buf, "1") || !strcasecmp(buf, "true") || !strcasecmp(buf, "yes") || !strcasecmp(buf, "on")) *val = PETSC_TRUE;
    else if (!strcmp(buf, "0") || !strcasecmp(buf, "false") || !strcasecmp(buf, "no") || !strcasecmp(buf, "off")) *val = PETSC_FALSE;
    else SETERRQ(comm, PETSC_ERR_USER_INPUT, "%s: expected true or false, got '%s'", key, buf);
  }
  if (set) *set = flg;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OptGetRealList(MPI_Comm comm, const char *key, PetscInt max, PetscReal *vals, PetscInt *count, PetscBool *set)
{
  char      buf[1024];
  PetscBool flg = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(OptGetString(comm, key, "", buf, sizeof buf, &flg));
  *count = 0;
  if (flg) {
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
      PetscReal v;
      PetscCheck(*count < max, comm, PETSC_ERR_USER_INPUT, "%s: expected at most %" PetscInt_FMT " comma-separated numbers", key, max);
      PetscCheck(ParseReal(tok, &v), comm, PETSC_ERR_USER_INPUT, "%s: expected comma-separated numbers, got '%s'", key, tok);
      vals[(*count)++] = v;
    }
  }
  if (set) *set = flg;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OptGetChoice(MPI_Comm comm, const char *key, const char *const *choices, PetscInt def, PetscInt *idx, PetscBool *set)
{
  char      buf[256], list[512] = "";
  PetscBool flg = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(OptGetString(comm, key, "", buf, sizeof buf, &flg));
  *idx = def;
  if (flg) {
    *idx = -1;
    for (PetscInt i = 0; choices[i]; i++) {
      if (!strcmp(buf, choices[i])) *idx = i;
      PetscCall(PetscStrlcat(list, i ? "|" : "", sizeof list));
      PetscCall(PetscStrlcat(list, choices[i], sizeof list));
    }
    PetscCheck(*idx >= 0, comm, PETSC_ERR_USER_INPUT, "%s: expected %s, got '%s'", key, list, buf);
  }
  if (set) *set = flg;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The options as given (before any is read, since reading marks them used), minus the run's
 * folder, as the lines of an options file. */
PetscErrorCode OptionsRecord(MPI_Comm comm, char *given, size_t len)
{
  PetscInt n;
  char   **names, **values;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsLeftGet(NULL, &n, &names, &values));
  given[0] = 0;
  for (PetscInt i = 0; i < n; i++) {
    char line[1024];
    if (!strcmp(names[i], "out") || !strcmp(names[i], "restart") || !strncmp(names[i], "options_file", 12)) continue;
    PetscCall(PetscSNPrintf(line, sizeof line, "-%s %s\n", names[i], values[i] ? values[i] : ""));
    PetscCall(PetscStrlcat(given, line, len));
  }
  PetscCall(PetscOptionsLeftRestore(NULL, &n, &names, &values));
  PetscCheck(strlen(given) < len - 1, comm, PETSC_ERR_USER_INPUT, "too many options to record in run.opts (%d bytes)", (int)len);
  PetscFunctionReturn(PETSC_SUCCESS);
}
