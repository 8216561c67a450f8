/* The one table of the program's keys: name, value, default, unit, the commands that read it
 * and a one-line help. Each key's long explanation is its entry in input/README.md (vesicle --help
 * KEY prints it); tools/keys.py keeps that reference's generated lines in step with this table. */
#include "commands/keys.h"
#include "model/scene.h"
#include "model/constraints.h"
#include "solve/helmholtz.h"
#include "step/step.h"
#include "step/newton_options.h"
#include "path/first_path.h"
#include "path/path_geometry.h"
#include "path/string_method.h"
#include "commands/string_run.h"

#define E CMD_ENERGY
#define R CMD_RELAX
#define S CMD_STRING
#define F CMD_FORCES
#define RS (CMD_RELAX | CMD_STRING)



const KeyInfo VesicleKeys[] = {
  /* the scene: every command */
  {"options_file", "FILE", NULL, NULL, {{0}}, NULL, "", CMD_ALL, "read keys from FILE, one '-key value' a line", NULL},
  {"geometry", NULL, GeometryNames, "axisymmetric", {{0}}, NULL, "", CMD_ALL, "(r, z) about the axis r = 0, or 3D (x, y, z)", NULL},
  {"domain", "Lr,Lz|Lx,Ly,Lz", NULL, "40,40", {{"geometry=cartesian", "40,40,40"}}, NULL, "eps", CMD_ALL, "domain lengths: [0, L] per direction", NULL},
  {"cells", "nr,nz|nx,ny,nz", NULL, "80,80", {{"geometry=cartesian", "40,40,40"}}, NULL, "", CMD_ALL, "cell counts", NULL},
  {"fd", NULL, FDSchemeNames, "c4", {{0}}, NULL, "", CMD_ALL, "derivatives: compact 4th order, 2nd order, transforms", NULL},
  {"skip_bulk", "REAL", NULL, "1e-14", {{0}}, NULL, "", CMD_ALL, "c4: no solve on lines flatter than this (0: off)", NULL},
  {"quadrature", NULL, QuadratureNames, "midpoint", {{0}}, NULL, "", CMD_ALL, "midpoint rule, or with the axis end correction", NULL},
  {"kG", "REAL", NULL, "-1", {{0}}, NULL, "k", CMD_ALL, "Gaussian modulus k_G / k", NULL},
  {"kG_patch<N>_type", NULL, PatchTypeNames, NULL, {{0}}, "none", "", CMD_ALL, "patch N = 0, 1, ... where k_G / k changes", NULL},
  {"kG_patch<N>_center", "0,z|x,y,z", NULL, NULL, {{0}}, "domain centre", "eps", CMD_ALL, "its centre, a point of its mid-plane or axis", NULL},
  {"kG_patch<N>_radius", "REAL", NULL, "5", {{0}}, NULL, "eps", CMD_ALL, "ball, cylinder: its radius; slab: its half-thickness", NULL},
  {"kG_patch<N>_width", "REAL", NULL, "1", {{0}}, NULL, "eps", CMD_ALL, "the width of its tanh edge", NULL},
  {"kG_patch<N>_dkG", "REAL", NULL, NULL, {{0}}, "none", "k", CMD_ALL, "the change of k_G / k inside it", NULL},
  {"kG_patch<N>_axis", NULL, AxisNames, "z", {{0}}, NULL, "", CMD_ALL, "slab: its normal; cylinder: its axis", NULL},
  {"kG_file", "FILE.h5", NULL, NULL, {{0}}, "none", "", CMD_ALL, "k_G / k on the grid: dataset /kG of a vesicle file", NULL},
  {"m", "REAL", NULL, "0", {{0}}, NULL, "1/eps", CMD_ALL, "spontaneous curvature m* = m eps", NULL},
  {"symmetry", "x,y,z|z", NULL, "none", {{0}}, NULL, "", CMD_ALL, "axes whose lower wall is a symmetry plane", NULL},
  {"shape<N>_type", NULL, ShapeTypeNames, NULL, {{0}}, "none", "", CMD_ALL, "shape N = 0, 1, ... of the initial field", NULL},
  {"shape<N>_center", "0,z|x,y,z", NULL, NULL, {{0}}, "domain centre", "eps", CMD_ALL, "its centre (axisymmetric: on the axis)", NULL},
  {"shape<N>_radius", "R|R,r", NULL, "10", {{"shape<N>_type=torus", "20,10"}}, NULL, "eps", CMD_ALL, "its radius (torus: major, minor)", NULL},
  {"shape<N>_length", "REAL", NULL, "20", {{0}}, NULL, "eps", CMD_ALL, "capsule: length of the straight part", NULL},
  {"shape<N>_axis", NULL, AxisNames, "z", {{0}}, NULL, "", CMD_ALL, "axis of a torus, cylinder or capsule; a plane's normal", NULL},
  {"shape<N>_modulation", "a,wavelength", NULL, NULL, {{0}}, "none", "eps", CMD_ALL, "radius R (1 + a cos(2 pi t / wavelength))", NULL},
  {"wall", "r1,z0,z1|x0,...,z1", NULL, "none", {{0}}, NULL, "", CMD_ALL, "faces that are solid walls instead of mirrors", NULL},
  {"substrate<N>_type", NULL, SubstrateTypeNames, NULL, {{0}}, "none", "", CMD_ALL, "solid body N = 0, 1, ... of the walls", NULL},
  {"substrate<N>_center", "0,z|x,y,z", NULL, NULL, {{0}}, "domain centre", "eps", CMD_ALL, "a point of its plane or axis, or its centre", NULL},
  {"substrate<N>_normal", "0,1|nx,ny,nz", NULL, "0,0,1", {{"geometry=axisymmetric", "0,1"}}, NULL, "", CMD_ALL, "plane: its normal, into the fluid", NULL},
  {"substrate<N>_radius", "REAL", NULL, "10", {{0}}, NULL, "eps", CMD_ALL, "sphere, cylinder: its radius", NULL},
  {"substrate<N>_axis", NULL, AxisNames, "z", {{0}}, NULL, "", CMD_ALL, "cylinder: its axis", NULL},
  {"adhesion", "W", NULL, "0", {{0}}, NULL, "8 pi k / eps^2", CMD_ALL, "walls: adhesion energy per unit contact area", NULL},
  {"adhesion_range", "REAL", NULL, "1", {{0}}, NULL, "eps", CMD_ALL, "walls: width of the adhesive well beyond the gap", NULL},
  {"wall_gap", "REAL", NULL, "1", {{0}}, NULL, "eps", CMD_ALL, "walls: the layer kept free of the inside phase", NULL},
  {"wall_stiffness", "REAL", NULL, "0.3", {{0}}, NULL, "8 pi k / eps^3", CMD_ALL, "walls: penalty on the inside phase in that layer", NULL},
  {"shapes_blend", "K", NULL, "0", {{0}}, NULL, "eps", CMD_ALL, "the shapes joined by a smooth union of width K: a neck", NULL},
  {"noise", "a[,seed]", NULL, NULL, {{0}}, "none", "", CMD_ALL, "a uniform perturbation in [-a, a]", NULL},
  {"init", "FILE.h5", NULL, NULL, {{0}}, "none", "", CMD_ALL, "the initial field, from a file vesicle wrote", NULL},
  /* energy */
  {"save", "FILE.h5", NULL, NULL, {{0}}, "none", "", E, "also write the field (and k_G's, /kG) to FILE.h5 (for -init)", NULL},
  {"json", NULL, NULL, "false", {{0}}, NULL, "", E, "print exactly one JSON object on stdout", NULL},
  {"repeat", "N", NULL, "1", {{0}}, NULL, "", E, "evaluate N times, report the fastest (benchmarks)", NULL},
  /* a run's folder */
  {"out", "DIR", NULL, NULL, {{0}}, "none", "", R | S | F, "the output folder (must not exist)", NULL},
  {"restart", "DIR", NULL, NULL, {{0}}, "none", "", RS, "go on with the run in DIR from its checkpoint", NULL},
  {"run", "DIR", NULL, NULL, {{0}}, "none", "", E | F, "a run folder: its scene (run.opts) and final state", NULL},
  /* the step */
  {"step", NULL, NULL, "linearized", {{0}}, NULL, "", RS, "how an image moves: two flows, or Newton-Krylov", StepMethodNames},
  {"dt", "REAL", NULL, "80", {{"step=stabilized", "1"}, {"step=newton", "1e4"}}, NULL, "tau", RS, "time step (newton: its first)", NULL},
  {"mobility", "REAL", NULL, "1", {{0}}, NULL, "", RS, "mobility M* = 8 pi k M tau / eps^3", NULL},
  {"beta", "REAL", NULL, "1.5", {{0}}, NULL, "", RS, "stabilization of P = (I - s Lap_2)^2 (>= 9/8)", NULL},
  {"solver", NULL, HelmholtzSolverChoices, "auto", {{0}}, NULL, "", RS, "Helmholtz solves (auto: fft on one rank, pfmg on more)", NULL},
  {"solver_tol", "REAL", NULL, "1e-4", {{0}}, NULL, "", RS, "relative tolerance of each Helmholtz solve", NULL},
  {"ksp_step_rtol", "REAL", NULL, "1e-3", {{0}}, NULL, "", RS, "relative tolerance of the linearized step's FGMRES", NULL},
  {"anderson", "N", NULL, "0", {{0}}, NULL, "", R, "Anderson mixing of the last N steps (0: off)", NULL},
  {"constrain", "LIST|none", NULL, "area,volume", {{0}}, NULL, "", RS, "the constraints held: area, volume, centroid", NULL},
  {"constraint_method", NULL, ConstraintMethodNames, "projection", {{0}}, NULL, "", RS, "exact multipliers or augmented Lagrangian", NULL},
  {"A0", "REAL", NULL, NULL, {{0}}, "initial A", "eps^2", RS, "area target (whole vesicle)", NULL},
  {"V0", "REAL", NULL, NULL, {{0}}, "initial V", "eps^3", RS, "volume target (whole vesicle)", NULL},
  {"M1", "REAL", NULL, NULL, {{0}}, "auto", "8 pi k / eps^4", RS, "augmented: area penalty", NULL},
  {"M2", "REAL", NULL, NULL, {{0}}, "auto", "8 pi k / eps^6", RS, "augmented: volume penalty", NULL},
  {"newton_pc", NULL, NewtonPCNames, "factored", {{0}}, NULL, "", RS, "newton: preconditioner of the phi block", NULL},
  {"newton_jacobian", NULL, NewtonJacobianNames, "fd", {{0}}, NULL, "", RS, "newton: finite-difference or analytic Jacobian", NULL},
  {"newton_dt_max", "REAL", NULL, "1e10", {{0}}, NULL, "tau", RS, "newton: largest pseudo-time step", NULL},
  {"newton_factored_shift", "REAL", NULL, "0.1", {{0}}, NULL, "1/eps^2", RS, "newton: the factored preconditioner's shift", NULL},
  {"newton_factored_cycle", NULL, NewtonCycleNames, "k", {{0}}, NULL, "", RS, "newton: K solves under a cycle on K, or on (2 - Lap_2)", NULL},
  {"newton_deflate", "H", NULL, "0", {{0}}, NULL, "eps", RS, "newton: shape modes of spacing H solved exactly (0: off)", NULL},
  {"newton_update", NULL, NewtonUpdateNames, "profile", {{0}}, NULL, "", RS, "newton: add a step to phi, or to its profile atanh(phi)", NULL},
  {"newton_merit", NULL, NewtonMeritNames, "energy", {{0}}, NULL, "", RS, "newton: what cuts a step", NULL},
  {"index", "K", NULL, "0", {{0}}, NULL, "", RS, "the K lowest eigenpairs of the constrained Hessian at the end", NULL},
  /* the run */
  {"steps", "N", NULL, "100000", {{0}}, NULL, "", RS, "largest number of steps", NULL},
  {"t_end", "REAL", NULL, NULL, {{0}}, "none", "tau", RS, "stop at this time instead", NULL},
  {"tol", "REAL", NULL, "1e-9", {{"command=string", "1e-8"}}, NULL, "", RS, "steady: rate of change (E; string: images)", NULL},
  {"rtol", "REAL", NULL, "1e-4", {{0}}, NULL, "", RS, "steady: residual below this fraction of its first", NULL},
  {"ctol", "REAL", NULL, "1e-8", {{0}}, NULL, "", RS, "steady: |A/A0 - 1| and |V/V0 - 1| below this", NULL},
  {"etol", "REAL", NULL, "1e-8", {{"step=newton", "0"}}, NULL, "", R, "steady: energy to come, fraction of E", NULL},
  {"every", "N", NULL, "100", {{"command=string", "0"}}, NULL, "", RS, "snapshot interval in steps (0: none)", NULL},
  {"checkpoint_every", "N", NULL, "100", {{"path=trace", "10"}}, NULL, "", RS, "checkpoint interval in steps (trace: points)", NULL},
  {"progress", "SECONDS", NULL, "5", {{0}}, NULL, "s", RS, "interval of the progress line on stderr (0: none)", NULL},
  /* the string */
  {"images", "N", NULL, "24", {{0}}, NULL, "", S, "images along the path (>= 3)", NULL},
  {"reparam", NULL, PathInterpNames, "linear", {{0}}, NULL, "", S, "re-placement at equal arc length: linear or cubic", NULL},
  {"string_ends", NULL, StringEndsNames, "relax", {{0}}, NULL, "", S, "the ends: relaxed alone first, in the string, or fixed", NULL},
  {"string_ends_rtol", "REAL", NULL, "1e-6", {{0}}, NULL, "", S, "relaxed ends: residual fraction they stop at", NULL},
  {"string_ends_steps", "N", NULL, "100000", {{0}}, NULL, "", S, "relaxed ends: largest number of steps each", NULL},
  {"string_ends_newton", NULL, NULL, "false", {{0}}, NULL, "", S, "relaxed ends by Newton-Krylov, whatever -step", NULL},
  {"string_upwind", "true|false", NULL, "true", {{0}}, NULL, "", S, "correct each step for its uphill neighbour's", NULL},
  {"string_tangent", NULL, StringTangentNames, "central", {{0}}, NULL, "", S, "interior tangent: central difference or spline", NULL},
  {"string_dt_max", "REAL", NULL, "200", {{0}}, NULL, "", S, "newton: the interior images' largest pseudo-time step", NULL},
  {"string_newton_rtol", "REAL", NULL, "0.1", {{0}}, NULL, "", S, "newton: the flow's residual fraction Newton starts at", NULL},
  {"climb", NULL, NULL, "false", {{0}}, NULL, "", S, "the highest image climbs to the saddle", NULL},
  {"climb_rtol", "REAL", NULL, "1e-2", {{0}}, NULL, "", S, "climbing starts at this fraction of the first residual", NULL},
  {"init_path", "FILE,...|DIR", NULL, NULL, {{0}}, "built in", "", S, "the first path: field files, or a relax folder", NULL},
  {"init_apart", "d1,d2,...", NULL, NULL, {{0}}, "none", "eps", S, "the pair drawn apart by these starts the path (trace: its E)", NULL},
  {"init_merge_steps", "N", NULL, "20000", {{0}}, NULL, "", S, "built-in path: largest number of merge steps", NULL},
  {"init_merge_rtol", "REAL", NULL, "1e-2", {{0}}, NULL, "", S, "built-in path: the merge's residual fraction to stop at", NULL},
  /* -path trace */
  {"path", NULL, StringPathNames, "string", {{0}}, NULL, "", S, "the string method, or the path traced down from its saddle", NULL},
  {"ladder_start", "FILE", NULL, NULL, {{0}}, "none", "", S, "trace: the scene file of the ladder's first string", NULL},
  {"trace_from", "FILE.h5", NULL, NULL, {{0}}, "none", "", S, "trace: a near-saddle field and its mode, not a ladder", NULL},
  {"ladder", "R1,R2,...", NULL, NULL, {{0}}, "none", "eps", S, "trace: the radii of the saddle's stages up to the scene's", NULL},
  {"ladder_box", "a,b", NULL, NULL, {{0}}, "the scene's", "", S, "trace: a stage's box in multiples of its radius", NULL},
  {"saddle_dt", "REAL", NULL, "1e3", {{0}}, NULL, "tau", S, "trace: a saddle search's first pseudo-time step", NULL},
  {"saddle_its", "N", NULL, "200", {{0}}, NULL, "", S, "trace: a stage's Newton iterations at most", NULL},
  {"trace_ell", "REAL", NULL, NULL, {{0}}, "0.8 R", "", S, "trace: the largest step along the path", NULL},
  {"trace_theta", "REAL", NULL, "0.05", {{0}}, NULL, "", S, "trace: the turn of the downhill direction a step aims at", NULL},
  {"trace_rtol", "REAL", NULL, "1e-6", {{0}}, NULL, "", S, "trace: a point converged at this fraction of |g|", NULL},
  {"trace_its", "N", NULL, "12", {{0}}, NULL, "", S, "trace: Newton iterations of an attempt at a point at most", NULL},
  {"trace_points", "N", NULL, "1000", {{0}}, NULL, "", S, "trace: points of a branch at most", NULL},
  {"kappa_kT", "REAL", NULL, "20", {{0}}, NULL, "k_BT", S, "bending rigidity k, for barriers in k_BT and forces in pN", NULL},
  {"eps_nm", "REAL", NULL, "0.83333333333333337", {{0}}, "5/6", "nm", S | F, "interface width eps (the neck, protein force)", NULL},
};
const size_t VesicleKeyCount = sizeof VesicleKeys / sizeof VesicleKeys[0];
