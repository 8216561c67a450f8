/* Derivatives along grid lines: compact fourth-order (c4), second-order central (e2) or the
 * spectral cosine/sine-transform backend. Inputs carry a parity per direction (+1 even, -1 odd);
 * a derivative of order p along d flips the parity along d when p is odd. */
#pragma once
#include "base/grid.h"
#include "model/scene.h"
#include "model/spectral.h"

/* Factored tridiagonal system tridiag(alpha, diag, alpha) of one rank's block of a line, with the
 * spikes and reduced-system rows that make the distributed solve exact. */
typedef struct {
  PetscInt   n;
  PetscReal  alpha;
  PetscReal *cp, *inv;  /* Thomas factors */
  PetscReal *v, *w;     /* responses to the right and left neighbours' coupling */
  PetscInt   P;         /* ranks along the line */
  PetscReal *rowR, *rowL; /* reduced-inverse rows giving the right neighbour's first value and
                             the left neighbour's last value, 2P entries each */
} LineSystem;

typedef struct {
  FDScheme   scheme;
  Grid      *grid;
  LineSystem sys[3][2][2]; /* direction, order - 1, output parity (0: even, 1: odd) */
  Vec        local;        /* ghosted input */
  PetscInt   localpar[3];
  Vec        input;        /* the input set last (the spectral backend reads it directly) */
  PetscReal *sendbuf, *recvbuf;
  Spectral  *spectral;
  /* Bulk skip (c4): a line along d whose input varies by less than skip_tau (or, odd along d,
   * stays within skip_tau of 0) gets derivative 0 without a solve; the pattern is decided once
   * per input and direction, identically on every rank of a line. 0: off. */
  PetscReal  skip_tau;
  PetscBool  skip_known[3]; /* runs[d] belongs to the input set last */
  PetscReal *extremes;      /* per line: max f, then -min f (2 x lines) */
  PetscBool *groupdone;     /* per row of lines along y or z: all of them vary */
  PetscInt  *runs[3];       /* solved lines along d: (o, q0, q1) triples of the line layout */
  PetscInt   nruns[3], nsolved[3];
  PetscInt64 nlines[3], nskipped[3]; /* line solves and skips so far, reported by -info */
} Diff;

PetscErrorCode DiffCreate(Grid *g, FDScheme scheme, Diff *D);
PetscErrorCode DiffDestroy(Diff *D);
/* Turn the bulk skip on (tau > 0) or off (0); only c4 skips (e2 and spectral ignore it). */
PetscErrorCode DiffSetSkipBulk(Diff *D, PetscReal tau);
/* Take in (parity par) as the input of the next DiffCompute calls: one ghost exchange for many. */
PetscErrorCode DiffSetInput(Diff *D, Vec in, const PetscInt par[3]);
/* out = d^order/dx_dir^order of the input set last. */
PetscErrorCode DiffCompute(Diff *D, PetscInt dir, PetscInt order, Vec out);
/* Both in one call. */
PetscErrorCode DiffApply(Diff *D, Vec in, const PetscInt par[3], PetscInt dir, PetscInt order, Vec out);
/* Every first and second derivative of u, even at every face (phi and k_G's field): d1, d2 along
 * each of the dim directions and the mixed ones (1 in r-z, 3 in 3D) as D1 along one of D1 along
 * another. */
PetscErrorCode DiffAllDerivatives(Diff *D, PetscInt dim, Vec u, Vec d1[3], Vec d2[3], Vec mixed[3]);
