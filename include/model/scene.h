/* A scene: everything the options say about the domain, the grid, the scheme, the model
 * parameters and the initial field. Filled once from the options database, then read-only. */
#pragma once
#include "base/options.h"

#define VESICLE_MAX_SHAPES OPTIONS_MAX_N


typedef enum { GEOM_AXISYMMETRIC, GEOM_CARTESIAN } Geometry;
typedef enum { FD_C4, FD_E2, FD_SPECTRAL } FDScheme;
typedef enum { QUAD_MIDPOINT, QUAD_CORRECTED } Quadrature;
typedef enum { SHAPE_SPHERE, SHAPE_TORUS, SHAPE_CYLINDER, SHAPE_CAPSULE, SHAPE_PLANE } ShapeType;

extern const char *const GeometryNames[];
extern const char *const FDSchemeNames[];
extern const char *const QuadratureNames[];
extern const char *const ShapeTypeNames[];
extern const char *const AxisNames[]; /* x, y, z: -symmetry, -shape<N>_axis */

typedef struct {
  ShapeType type;
  PetscReal center[3]; /* axisymmetric: (0, z); cartesian: (x, y, z) */
  PetscReal radius[2]; /* sphere, cylinder, capsule: radius[0]; torus: major, minor */
  PetscReal length;    /* capsule: length of the straight part */
  PetscReal modulation[2]; /* cylinder, capsule: relative amplitude and wavelength of a radius
                              modulation R (1 + a cos(2 pi t / wavelength)), t along the axis */
  PetscInt  key;       /* N of its -shape<N>_ keys */
  PetscInt  axis;      /* torus, cylinder, capsule: 0, 1, 2 = x, y, z (axisymmetric: the z axis);
                          plane: its normal (the half-space below the plane through center) */
} Shape;

typedef enum { SUBSTRATE_PLANE, SUBSTRATE_SPHERE, SUBSTRATE_CYLINDER } SubstrateType;
extern const char *const SubstrateTypeNames[];

/* A solid body inside the domain (model/walls.c): a plane's half-space behind its normal, or a
 * sphere's or cylinder's inside, given as a shape (its distance, positive inside the solid). */
typedef struct {
  SubstrateType type;
  Shape         body;      /* sphere, cylinder: the solid; plane: its point in center */
  PetscReal     normal[3]; /* plane: unit normal into the fluid */
  PetscInt      key;       /* N of its -substrate<N>_ keys */
} Substrate;

/* Solid walls: faces of the domain and substrates that the membrane may not cross, with an
 * adhesive band in front of them (model/walls.c). Off (on = false) in a scene of mirrors. */
typedef struct {
  PetscBool on;
  PetscBool solid[3][2]; /* the face of grid direction d, lower (0) or upper (1), is solid */
  PetscInt  nsub;
  Substrate sub[VESICLE_MAX_SHAPES];
  PetscReal W;         /* adhesion energy per unit contact area, 8 pi k / eps^2 */
  PetscReal range;     /* the adhesive band's width beyond the gap, eps */
  PetscReal gap;       /* the layer next to the wall kept free of the inside phase, eps */
  PetscReal stiffness; /* the penalty per unit volume on the inside phase in that layer */
} Walls;

typedef enum { PATCH_BALL, PATCH_SLAB, PATCH_CYLINDER } PatchType;
extern const char *const PatchTypeNames[];

/* A patch of the Gaussian modulus (model/gauss_modulus.c): k_G / k changes by dkG inside a ball,
 * a slab or a cylinder, through an edge 1/2 (tanh((t + R)/w) - tanh((t - R)/w)) even in t, the
 * distance from the centre, the mid-plane or the axis. */
typedef struct {
  PatchType type;
  PetscReal center[3]; /* axisymmetric: (0, z) */
  PetscReal radius;    /* ball, cylinder: radius; slab: half-thickness */
  PetscReal width;     /* the edge's width w */
  PetscReal dkG;       /* the change of k_G / k inside */
  PetscInt  axis;      /* slab: its normal; cylinder: its axis (grid direction) */
  PetscInt  key;       /* N of its -kG_patch<N>_ keys */
} KGPatch;

/* k_G / k as a field: the constant -kG plus patches, or a file's values. Off (on = false): the
 * constant alone, which the model takes by a path of its own. */
typedef struct {
  PetscBool on;
  PetscInt  npatch;
  KGPatch   patch[VESICLE_MAX_SHAPES];
  char      file[PETSC_MAX_PATH_LEN]; /* -kG_file, or empty */
} GaussModulus;

typedef struct {
  Geometry   geometry;
  PetscInt   dim;       /* number of grid directions: 2 (r, z) or 3 (x, y, z) */
  PetscInt   cells[3];  /* unused directions hold 1 */
  PetscInt   layout[3]; /* ranks per direction from -da_processors_* (0: free) */
  PetscReal  domain[3];
  FDScheme   fd;
  Quadrature quadrature;
  PetscReal  skip_bulk; /* c4: lines whose input varies by less than this get derivative 0 */
  PetscReal  kG;        /* k_G / k (with a field: its constant part) */
  GaussModulus kG_field;
  PetscReal  m;         /* spontaneous curvature m* = m eps */
  PetscBool  symmetry[3]; /* lower wall of this grid direction is a symmetry plane */
  PetscInt   nshapes;
  Shape      shapes[VESICLE_MAX_SHAPES];
  PetscReal  blend;      /* the shapes joined by a smooth union of this width (0: their plain union) */
  char       init[PETSC_MAX_PATH_LEN]; /* -init file, or empty */
  PetscReal  noise;      /* amplitude of the -noise perturbation of a field from shapes (0: off) */
  PetscInt64 noise_seed;
  Walls      walls;
} Scene;

/* The point of key (-shape<N>_center, -substrate<N>_center) into c: the domain's centre unless
 * given (r-z: on the axis, which a given point must be on); what names the object in errors. */
PetscErrorCode SceneReadCenter(MPI_Comm comm, const Scene *s, const char *key, const char *what, PetscReal c[3]);
/* -geometry, -domain and -cells alone (defaults included) into s: a ladder's first rung's box. */
PetscErrorCode SceneGridFromOptions(MPI_Comm comm, Scene *s);
/* Read and check the scene keys; any bad value is a one-line user-input error. */
PetscErrorCode SceneFromOptions(MPI_Comm comm, Scene *s);
/* 2^(number of declared symmetry planes): reported integrals are those of the whole vesicle. */
PetscReal SceneSymmetryFactor(const Scene *s);
