/* -step newton as a step method: every image's step is one Newton-Krylov iteration (newton.h) in
 * its role (FREE: a stationary point; NORMAL: held to the hyperplane normal to the path's
 * tangent; CLIMB: the pseudo-time shift reflected along it), each image with its own pseudo-time
 * state. A path's images follow the method's own policy: the flow's steps until the path's
 * residual has fallen to -string_newton_rtol of its first, then Newton with the interior
 * images' pseudo-time step capped, the cap rising as the path converges (-string_dt_max). */
#pragma once
#include "step/step.h"

extern const StepMethod StepNewton;
