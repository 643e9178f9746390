// Integrator settings of the reference simulation (SUNDIALS CVODE).
#pragma once

#include <string>

namespace ridesense::vehicle {

/// How CVODE solves the implicit corrector equation of its Adams method.
enum class NonlinearSolver {
  kNewtonDense,  ///< Newton iteration with a dense direct linear solver (difference Jacobian)
  kFixedPoint,   ///< functional iteration: no Jacobian; exact left/right symmetry preserved
};

struct SimulationSettings {
  double output_step = 1e-3;          ///< truth output interval [s] (1 kHz)
  double relative_tolerance = 1e-8;   ///< CVODE rtol [-]
  double abs_tol_position = 1e-9;     ///< CVODE atol on positions [m] and angles [rad]
  double abs_tol_velocity = 1e-7;     ///< CVODE atol on velocities [m/s], [rad/s]
  long max_steps = 200000;            ///< CVODE mxstep between outputs
  double max_step = 0.0;              ///< CVODE hmax [s]; 0 = unlimited
  NonlinearSolver nonlinear_solver = NonlinearSolver::kFixedPoint;

  /// Empty if valid, else a one-line reason.
  std::string validate() const;
};

}  // namespace ridesense::vehicle
