/* The geometry of a string of images phi_0 .. phi_{n-1} for the simplified string method (E, Ren,
 * Vanden-Eijnden 2007): arc lengths in a Metric (the model.s volume-weighted L2 for fields), re-placement of the
 * images at equal arc length by interpolation in that parameter, and unit tangents. No stepping. */
#pragma once
#include "base/metric.h"

/* How the path between images is interpolated in the arc-length parameter s: piecewise linear
 * (the paper's), or the cubic spline through all n images with not-a-knot ends (one cubic over the
 * first two cells and one over the last two; on 3 images the parabola through them, on 2 the
 * line). */
typedef enum { PATH_LINEAR, PATH_CUBIC } PathInterp;

extern const char *const PathInterpNames[];

/* s[0] = 0, s[i] = s[i-1] + ||phi_i - phi_{i-1}||, ||.||^2 = pm's inner product (the model's: 2 pi r dr dz
 * in r-z, times the symmetry factor): the chord lengths of the polygon through the images. Every image and work
 * have pm's layout (n >= 2). Coinciding images are measured (a zero segment), not refused. */
PetscErrorCode PathArcLength(const Metric *pm, PetscInt n, Vec *phi, Vec work, PetscReal *s);

/* Replaces phi_1 .. phi_{n-2} by the path interpolated at s = alpha_j s[n-1], alpha_j = j/(n-1);
 * phi_0 and phi_{n-1} are not touched (bit for bit). s (n entries) returns the arc lengths of the
 * images before, by PathArcLength; work holds max(n - 2, 1) scratch vectors laid out like the
 * images.
 * Every new image is sum_k w_jk phi_k with weights that depend only on s and sum to 1 (linear: its
 * two neighbours; cubic: all n, from the spline's n x n weight matrix, formed once per call, so
 * n vector updates per image), so a constraint affine in phi, such as the volume
 * V = int (1 + phi)/2, keeps on the new images the value the old ones share, to round-off; the
 * area, not affine, is not kept.
 * Accuracy, h = 1/(n-1): the parameter is the chords' length, which falls short of the arc by
 * (kappa ds)^2/24 per segment, so on an uneven string the new images land O(h^2) off equal arc
 * length with either kind (a second call, on the nearly even result, evens the segments 20 to
 * 1000 times more; where the path's curvature kappa does not vary along it, as on a translation,
 * that landing error then goes). The linear images are O(h^2) from the path (the chords' sag),
 * the cubic ones O(h^4) at every image, the end cells included (natural ends, S'' = 0, would miss
 * the path's curvature there: O(h^2)). Measured on a translating sphere: tools/report/2026-12-16-string-geometry.md. n = 2 moves nothing.
 * n < 2, or two consecutive images that coincide (a zero segment: no arc-length parameter), is
 * an error naming the images. */
PetscErrorCode PathReparametrize(const Metric *pm, PathInterp kind, PetscInt n, Vec *phi, Vec *work, PetscReal *s);

/* The m images dst_0 .. dst_{m-1} at equal arc length along the path through the n images src
 * (the same interpolation as PathReparametrize; dst_0 = src_0, dst_{m-1} = src_{n-1}): a path
 * of another number of images, such as a relax run's snapshots turned into a string. s (n
 * entries) returns the arc lengths of src. The dst must not be src. */
PetscErrorCode PathResample(const Metric *pm, PathInterp kind, PetscInt n, Vec *src, PetscInt m, Vec *dst, PetscReal *s);

/* The largest value of the not-a-knot cubic spline through (s_i, y_i), i < n, s increasing, and
 * where it is: the highest point, or a higher one in the two cells beside it (sampled at 1/4096
 * of a cell). The saddle estimate of a string between its images. */
PetscErrorCode PathSplineMax(PetscInt n, const PetscReal *s, const PetscReal *y, PetscReal *smax, PetscReal *ymax);

/* The unit tangent at image i: phi_{i+1} - phi_{i-1} for interior images (second order on an
 * evenly spaced path, as reparametrized ones are), phi_1 - phi_0 and phi_{n-1} - phi_{n-2} at
 * the ends (first order), normalised in pm. Coinciding images are an error. */
PetscErrorCode PathTangent(const Metric *pm, PetscInt n, Vec *phi, PetscInt i, Vec tau);

/* The slopes of the not-a-knot cubic spline through (s_k, y_k), k < n (s the images' chord arc
 * lengths, PathArcLength's), as weights: S'(s_i) = sum_k W[i n + k] y_k (each row sums to zero),
 * W n x n. n = 2 is the line, n = 3 the parabola. Fourth order on a smooth path where the central
 * difference of PathTangent is second. */
PetscErrorCode PathSplineSlopeWeights(PetscInt n, const PetscReal *s, PetscScalar *W);

/* The unit tangent sum_k w_k phi_k / ||.|| for one row w of PathSplineSlopeWeights (the images'
 * own, so every image is read: n vector updates), normalised in pm. Closer to the path than
 * PathTangent's (tools/report/2026-12-16-string-geometry.md). */
PetscErrorCode PathSplineTangent(const Metric *pm, PetscInt n, Vec *phi, const PetscScalar *w, Vec tau);
