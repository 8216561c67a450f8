/* The flows, in correction form: K delta = -dt M R_h(phi^n), phi^{n+1} = phi^n + delta, with the
 * fixed K = P = (I - s Lap_2)^2, s = sqrt(beta dt M c) (stabilized: the paper's dynamics at small
 * dt), or the linearized operator (I + beta dt M c L^2) of solve/linearized.h (the slow modes move
 * at large dt). delta = 0 exactly when R_h = 0, so the steady state is the compact-FD one whatever
 * dt, beta or the solver tolerance. On a path the residual's part along the tangent is removed
 * (normal) or reflected (climbing) before the correction, and with exact constraints that of
 * dA/dphi and dV/dphi too: the fixed points are the L2 minimal energy path, not the path of the
 * preconditioner's metric (project first, then precondition). */
#pragma once
#include "step/step.h"

extern const StepMethod StepStabilized, StepLinearized;
