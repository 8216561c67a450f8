/* What is read off a converged path, image by image: the force field that holds each image in
 * equilibrium, the neck and its Gaussian energy, and along the fission branch the protein-force
 * curve (paper, Figures 2 to 4). */
#pragma once
#include "analysis/forces.h"
#include "analysis/neck.h"
#include "analysis/protein_force.h"

typedef struct {
  PetscInt     n;
  Neck        *neck;      /* per image, on every rank */
  PetscReal   *fmax;      /* per image: max |f| (with forces) */
  PetscReal   *gamma, *dp; /* per image: the force field's multipliers (with forces) */
  Vec         *f, *fn;    /* per image: the force field and its normal part (with forces) */
  Vec         *fw;        /* per image: the walls' force (with forces, in a scene with walls) */
  ForceField   ff;        /* the work space */
  ProteinCurve pc;
  PetscReal    EGneck_max; /* the largest neck Gaussian energy along the path (NAN: no neck) */
} PathAnalysis;

/* The necks of the n images im (collective on the context's grid), with forces also their force
 * fields (kept for PathAnalysis f, fn), and the protein curve from the saddle image's neck. */
PetscErrorCode PathAnalyse(StepContext *ctx, const Scene *s, PetscInt n, Image *im, PetscBool forces, PetscInt saddle, ProteinUnits u, PathAnalysis *pa);
PetscErrorCode PathAnalysisDestroy(PathAnalysis *pa);
