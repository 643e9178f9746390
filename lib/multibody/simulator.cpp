#include "multibody/simulator.h"

#include <cmath>
#include <cstdio>
#include <cstdarg>
#include <cstring>
#include <limits>
#include <memory>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "vehicle/tyre_contact.h"

namespace ridesense::multibody {
namespace {

constexpr int kStateSize = 2 * kDof;  ///< [z, z_dot]: the paper's model
constexpr int kDeflectionStates = 2 * vehicle::kNumCorners;  ///< [d_x, d_y] per corner

/// Size of the CVODE state of a vehicle: the deflections only with tangential tyre forces.
int state_size(const VehicleModel& model) {
  return kStateSize + (model.parameters().has_horizontal_tyres() ? kDeflectionStates : 0);
}

/// The contact-patch deflections of the state's deflection entries `y` (8).
void read_deflections(const double* y, TyreDeflections* d) {
  for (int i = 0; i < vehicle::kNumCorners; ++i) (*d)[i] = Vec2(y[2 * i], y[2 * i + 1]);
}

struct RhsContext {
  const VehicleModel* model = nullptr;
  const vehicle::RoadInput* road = nullptr;
  VehicleData* data = nullptr;
  bool horizontal = false;  ///< the state carries the contact-patch deflections
  TyreDeflections deflections;  ///< of the state, read at each right-hand side
  EvaluationStatus last_status = EvaluationStatus::kOk;
  // Model evaluations that failed (recoverable for CVODE: it retries a smaller step).
  long failed_evaluations = 0;
  EvaluationStatus last_failure = EvaluationStatus::kOk;
  double last_failure_time = 0;
  // What CVODE reported through its error handler (instead of printing to stderr, where the
  // messages of parallel runs would interleave without saying which run they belong to).
  std::string last_cvode_error;
  long cvode_warnings = 0;
  long step_underflow_warnings = 0;  ///< "t + h = t": the step no longer advances time
  bool abort_step_underflow = false;  ///< set once CVODE stops repeating that warning
};

/// CVODE's error and warning messages: kept for the run's error message, not printed.
void cvode_message(int error_code, const char* /*module*/, const char* /*function*/, char* msg,
                   void* user_data) {
  auto* ctx = static_cast<RhsContext*>(user_data);
  const std::string text = msg ? msg : "";
  if (error_code != CV_WARNING) {
    ctx->last_cvode_error = text;
    return;
  }
  ++ctx->cvode_warnings;
  if (text.find("t + h = t") != std::string::npos) ++ctx->step_underflow_warnings;
  // CVODE says this after its last "t + h = t" warning (mxhnil, 10 by default). By then the step
  // has been below the round-off of t for many steps: the run cannot progress, and going on
  // would only burn max_steps futile steps (tens of seconds) before CV_TOO_MUCH_WORK.
  if (text.find("will not be issued again") != std::string::npos && ctx->step_underflow_warnings > 0)
    ctx->abort_step_underflow = true;
}

std::array<vehicle::ContactInput, vehicle::kNumCorners> road_at(const vehicle::RoadInput& road,
                                                                double t) {
  std::array<vehicle::ContactInput, vehicle::kNumCorners> in;
  for (int i = 0; i < vehicle::kNumCorners; ++i) in[i] = road.at(i, t);
  return in;
}

int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* ctx = static_cast<RhsContext*>(user_data);
  if (ctx->abort_step_underflow) return -1;  // unrecoverable: CVode returns CV_RHSFUNC_FAIL
  const double* yv = N_VGetArrayPointer(y);
  double* dv = N_VGetArrayPointer(ydot);
  const Eigen::Map<const GenVec> z(yv), z_dot(yv + kDof);
  if (ctx->horizontal) {
    read_deflections(yv + kStateSize, &ctx->deflections);
    ctx->last_status = evaluate(*ctx->model, *ctx->data, z, z_dot, road_at(*ctx->road, t),
                                EvaluationLevel::kDynamics, &ctx->deflections);
  } else {
    ctx->last_status = evaluate(*ctx->model, *ctx->data, z, z_dot, road_at(*ctx->road, t));
  }
  if (ctx->last_status != EvaluationStatus::kOk) {
    ++ctx->failed_evaluations;
    ctx->last_failure = ctx->last_status;
    ctx->last_failure_time = t;
  }
  switch (ctx->last_status) {
    case EvaluationStatus::kOk: break;
    case EvaluationStatus::kPositionProblemFailed:
    case EvaluationStatus::kNonFinite: return 1;  // recoverable: CVODE retries a smaller step
    case EvaluationStatus::kMassMatrixSingular: return -1;
  }
  Eigen::Map<GenVec> velocity_out(dv), acceleration_out(dv + kDof);
  velocity_out = z_dot;
  acceleration_out = ctx->data->z_ddot;
  if (ctx->horizontal) {
    for (int i = 0; i < vehicle::kNumCorners; ++i) {
      const Vec2& rate = ctx->data->corners[i].horizontal.deflection_rate;
      dv[kStateSize + 2 * i] = rate.x();
      dv[kStateSize + 2 * i + 1] = rate.y();
    }
  }
  return 0;
}

int contact_roots(sunrealtype t, N_Vector y, sunrealtype* gout, void* user_data) {
  auto* ctx = static_cast<RhsContext*>(user_data);
  const double* yv = N_VGetArrayPointer(y);
  const Eigen::Map<const GenVec> z(yv), z_dot(yv + kDof);
  const vehicle::VehicleParameters& par = ctx->model->parameters();
  for (int i = 0; i < vehicle::kNumCorners; ++i) {
    const vehicle::AxleParameters& axle = par.axle(i);
    const vehicle::ContactInput in = ctx->road->at(i, t);
    const double zi = z[Coord::wheel_z(i)];
    gout[i] = vehicle::tyre_contact_function(axle, zi - in.height, in.rate, z_dot[Coord::wheel_z(i)]);
  }
  return 0;
}

/// RAII owner of the SUNDIALS objects of one run (context freed last).
struct Cvode {
  SUNContext context = nullptr;
  N_Vector y = nullptr;
  N_Vector abstol = nullptr;
  N_Vector dky = nullptr;  ///< dy/dt from the interpolant at an output time
  SUNMatrix matrix = nullptr;
  SUNLinearSolver solver = nullptr;
  SUNNonlinearSolver fixed_point = nullptr;
  void* memory = nullptr;
  ~Cvode() {
    if (memory) CVodeFree(&memory);
    if (fixed_point) SUNNonlinSolFree(fixed_point);
    if (solver) SUNLinSolFree(solver);
    if (matrix) SUNMatDestroy(matrix);
    if (dky) N_VDestroy(dky);
    if (abstol) N_VDestroy(abstol);
    if (y) N_VDestroy(y);
    if (context) SUNContext_Free(&context);
  }
};

std::string flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  std::string s = name ? name : "unknown flag";
  free(name);
  return s;
}

/// The counters of the run: those of CVODE since its last (re)initialisation, which CVodeReInit
/// resets to zero, plus `before`, the sum over the earlier segments.
SolverStatistics read_statistics(void* memory, const SolverStatistics& before, long restarts,
                                 long roots) {
  SolverStatistics s;
  CVodeGetNumSteps(memory, &s.steps);
  CVodeGetNumRhsEvals(memory, &s.rhs_evaluations);
  CVodeGetNumLinSolvSetups(memory, &s.linear_setups);
  CVodeGetNumErrTestFails(memory, &s.error_test_failures);
  CVodeGetNumNonlinSolvConvFails(memory, &s.nonlinear_failures);
  CVodeGetLastStep(memory, &s.last_step);
  s.steps += before.steps;
  s.rhs_evaluations += before.rhs_evaluations;
  s.linear_setups += before.linear_setups;
  s.error_test_failures += before.error_test_failures;
  s.nonlinear_failures += before.nonlinear_failures;
  s.restarts = restarts;
  s.root_returns = roots;
  return s;
}

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* fmt, ...) {
  char buffer[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buffer, sizeof buffer, fmt, args);
  va_end(args);
  return buffer;
}

/// What a CVODE failure flag means for this simulation, in terms of its settings.
std::string explain_flag(int flag, const vehicle::SimulationSettings& settings) {
  switch (flag) {
    case CV_TOO_MUCH_WORK:
      return format("more than simulation.max_steps = %ld steps without reaching the next output "
                    "time (output_step_s %g)",
                    settings.max_steps, settings.output_step);
    case CV_TOO_MUCH_ACC:
      return format("the tolerances cannot be met in double precision (relative_tolerance %g, "
                    "abs_tol_position %g, abs_tol_velocity %g)",
                    settings.relative_tolerance, settings.abs_tol_position,
                    settings.abs_tol_velocity);
    case CV_ERR_FAILURE: return "the local error test failed repeatedly";
    case CV_CONV_FAILURE: return "the corrector iteration failed to converge repeatedly";
    default: return {};
  }
}

/// `deflections`: those of the state, or nullptr for a vehicle without tangential tyre forces.
/// `z_ddot`: the accelerations from CVODE's interpolant at t (then the model is evaluated at
/// EvaluationLevel::kSample: no R, M or Q), or nullptr for a full evaluation of z_ddot.
TruthSample make_sample(const VehicleModel& model, VehicleData& data,
                        const vehicle::RoadInput& road, double t, const GenVec& z,
                        const GenVec& z_dot, const TyreDeflections* deflections,
                        const double* z_ddot, EvaluationStatus* status) {
  TruthSample s;
  const auto in = road_at(road, t);
  const EvaluationLevel level = z_ddot ? EvaluationLevel::kSample : EvaluationLevel::kDynamics;
  *status = evaluate(model, data, z, z_dot, in, level, deflections);
  if (z_ddot) {
    data.z_ddot = Eigen::Map<const GenVec>(z_ddot);
    data.chassis_acceleration = data.z_ddot.segment<3>(Coord::kX);
  }
  s.time = t;
  s.z = z;
  s.z_dot = z_dot;
  s.z_ddot = data.z_ddot;
  for (int i = 0; i < vehicle::kNumCorners; ++i) {
    const CornerState& c = data.corners[i];
    s.strut_length[i] = c.strut_length;
    s.strut_rate[i] = c.strut_rate;
    s.strut_force[i] = c.strut_force;
    s.contact_height[i] = in[i].height;
    s.contact_rate[i] = in[i].rate;
    s.loaded_radius[i] = c.loaded_radius;
    s.tyre_force[i] = c.tyre_force;
    if (deflections) {
      s.tyre_force_longitudinal[i] = c.horizontal.force.x();
      s.tyre_force_lateral[i] = c.horizontal.force.y();
      s.tyre_deflection_longitudinal[i] = (*deflections)[i].x();
      s.tyre_deflection_lateral[i] = (*deflections)[i].y();
    }
  }
  s.chassis_acceleration = data.chassis_acceleration;
  s.chassis_angular_velocity = data.chassis_angular_velocity;
  s.constraint_residual = data.constraint_residual;
  s.energy = data.kinetic_energy + data.potential_energy;
  return s;
}

}  // namespace

SimulationResult simulate(const VehicleModel& model, const vehicle::RoadInput& road,
                          const GenVec& z0, const GenVec& z0_dot, double duration,
                          const vehicle::SimulationSettings& settings,
                          const ProgressCallback& progress) {
  SimulationResult result;
  const std::string invalid = settings.validate();
  if (!invalid.empty()) {
    result.error = "invalid simulation settings: " + invalid;
    return result;
  }
  VehicleData data(model);
  RhsContext ctx;
  ctx.model = &model;
  ctx.road = &road;
  ctx.data = &data;
  ctx.horizontal = model.parameters().has_horizontal_tyres();
  const int n_state = state_size(model);
  Cvode cv;
  long restarts = 0, roots = 0;
  SolverStatistics earlier;  // counters of the segments before the last CVodeReInit
  auto fail = [&](const std::string& what, int flag, double t) {
    result.ok = false;
    result.time_reached = t;
    if (cv.memory) result.statistics = read_statistics(cv.memory, earlier, restarts, roots);
    const SolverStatistics& st = result.statistics;
    std::string e = what + " failed with " + flag_name(flag) + format(" at t = %.7g s", t);
    std::string why = explain_flag(flag, settings);
    const bool rhs_failed =
        flag == CV_RHSFUNC_FAIL || flag == CV_REPTD_RHSFUNC_ERR || flag == CV_UNREC_RHSFUNC_ERR;
    if (ctx.abort_step_underflow)  // CVode reports it as CV_RHSFUNC_FAIL or CV_CONV_FAILURE
      why = format("stopped by the simulator: the step size fell below the round-off of t "
                   "(CVODE warned \"t + h = t\" %ld times)",
                   ctx.step_underflow_warnings);
    else if (rhs_failed)
      why = std::string("the model evaluation failed: ") + to_string(ctx.last_status);
    // (a failed CVode call's own failed evaluations are listed below)
    if (!why.empty()) e += ": " + why;
    e += format(" (steps %ld, rhs evaluations %ld, error-test failures %ld, corrector failures %ld, "
                "last step %.3g s, restarts %ld",
                st.steps, st.rhs_evaluations, st.error_test_failures, st.nonlinear_failures,
                st.last_step, restarts);
    if (ctx.failed_evaluations > 0)
      e += format("; %ld failed model evaluations, the last at t = %.7g s: %s",
                  ctx.failed_evaluations, ctx.last_failure_time, to_string(ctx.last_failure));
    e += ")";
    if (!ctx.last_cvode_error.empty()) e += " CVODE: " + ctx.last_cvode_error;
    result.error = e;
    return result;
  };

  if (SUNContext_Create(nullptr, &cv.context) != 0) return fail("SUNContext_Create", CV_MEM_FAIL, 0);
  cv.y = N_VNew_Serial(n_state, cv.context);
  cv.abstol = N_VNew_Serial(n_state, cv.context);
  cv.dky = N_VNew_Serial(n_state, cv.context);
  if (!cv.y || !cv.abstol || !cv.dky) return fail("N_VNew_Serial", CV_MEM_FAIL, 0);
  double* yv = N_VGetArrayPointer(cv.y);
  double* av = N_VGetArrayPointer(cv.abstol);
  for (int k = 0; k < kDof; ++k) {
    yv[k] = z0[k];
    yv[kDof + k] = z0_dot[k];
    av[k] = settings.abs_tol_position;
    av[kDof + k] = settings.abs_tol_velocity;
  }
  for (int k = kStateSize; k < n_state; ++k) {  // contact-patch deflections [m], zero at t = 0
    yv[k] = 0.0;
    av[k] = settings.abs_tol_position;
  }
  // The deflections make_sample reads: the state itself, after each CVode return.
  TyreDeflections sample_input;
  auto sample_deflections = [&]() -> const TyreDeflections* {
    if (!ctx.horizontal) return nullptr;
    read_deflections(yv + kStateSize, &sample_input);
    return &sample_input;
  };
  cv.memory = CVodeCreate(CV_ADAMS, cv.context);
  if (!cv.memory) return fail("CVodeCreate", CV_MEM_FAIL, 0);
  int flag = CVodeInit(cv.memory, rhs, 0.0, cv.y);
  if (flag != CV_SUCCESS) return fail("CVodeInit", flag, 0);
  if ((flag = CVodeSVtolerances(cv.memory, settings.relative_tolerance, cv.abstol)) != CV_SUCCESS)
    return fail("CVodeSVtolerances", flag, 0);
  if ((flag = CVodeSetUserData(cv.memory, &ctx)) != CV_SUCCESS) return fail("CVodeSetUserData", flag, 0);
  if ((flag = CVodeSetErrHandlerFn(cv.memory, cvode_message, &ctx)) != CV_SUCCESS)
    return fail("CVodeSetErrHandlerFn", flag, 0);
  if (settings.nonlinear_solver == vehicle::NonlinearSolver::kNewtonDense) {
    cv.matrix = SUNDenseMatrix(n_state, n_state, cv.context);
    cv.solver = SUNLinSol_Dense(cv.y, cv.matrix, cv.context);
    if (!cv.matrix || !cv.solver) return fail("SUNLinSol_Dense", CV_MEM_FAIL, 0);
    if ((flag = CVodeSetLinearSolver(cv.memory, cv.solver, cv.matrix)) != CV_SUCCESS)
      return fail("CVodeSetLinearSolver", flag, 0);
  } else {
    cv.fixed_point = SUNNonlinSol_FixedPoint(cv.y, 0, cv.context);
    if (!cv.fixed_point) return fail("SUNNonlinSol_FixedPoint", CV_MEM_FAIL, 0);
    if ((flag = CVodeSetNonlinearSolver(cv.memory, cv.fixed_point)) != CV_SUCCESS)
      return fail("CVodeSetNonlinearSolver", flag, 0);
  }
  if ((flag = CVodeSetMaxNumSteps(cv.memory, settings.max_steps)) != CV_SUCCESS)
    return fail("CVodeSetMaxNumSteps", flag, 0);
  if (settings.max_step > 0 && (flag = CVodeSetMaxStep(cv.memory, settings.max_step)) != CV_SUCCESS)
    return fail("CVodeSetMaxStep", flag, 0);
  if ((flag = CVodeRootInit(cv.memory, vehicle::kNumCorners, contact_roots)) != CV_SUCCESS)
    return fail("CVodeRootInit", flag, 0);

  std::vector<double> breaks = road.breakpoints();
  breaks.push_back(duration);
  const long n_out = static_cast<long>(std::floor(duration / settings.output_step + 1e-9));
  result.samples.reserve(n_out + 1);
  EvaluationStatus status = EvaluationStatus::kOk;
  result.samples.push_back(
      make_sample(model, data, road, 0.0, z0, z0_dot, sample_deflections(), nullptr, &status));
  if (status != EvaluationStatus::kOk) {
    ctx.last_status = status;
    return fail("evaluation of the initial state", CV_RHSFUNC_FAIL, 0);
  }
  std::array<bool, vehicle::kNumCorners> in_contact;
  for (int i = 0; i < vehicle::kNumCorners; ++i)
    in_contact[i] = result.samples.back().tyre_force[i] > 0.0;

  std::size_t next_break = 0;
  while (next_break < breaks.size() && breaks[next_break] <= 0.0) ++next_break;
  if ((flag = CVodeSetStopTime(cv.memory, breaks[next_break])) != CV_SUCCESS)
    return fail("CVodeSetStopTime", flag, 0);
  long k = 1;
  double t = 0.0;
  // A return at a stop or output time lands on it to round-off. A root return lands anywhere;
  // one within a few ulps of an output or break time must count as reaching it, since CVODE
  // cannot restart towards a time that close (CV_TOO_CLOSE, or CV_ILL_INPUT for tstop <= t).
  const double eps = 1e-12, eps_root = 8 * std::numeric_limits<double>::epsilon();
  auto near = [](double a, double b, double tol) {
    return std::abs(a - b) <= tol * std::max(1.0, std::abs(b));
  };
  while (k <= n_out) {
    const double t_out = k * settings.output_step;
    const double t_break = breaks[next_break];
    const double target = std::min(t_out, t_break);
    flag = CVode(cv.memory, target, cv.y, &t, CV_NORMAL);
    if (flag < 0) return fail("CVode", flag, t);
    // A contact transition (root), an output time and a breakpoint may coincide: each is handled
    // at the same t, and one restart covers the root and the breakpoint.
    bool must_restart = false;
    const double tol = flag == CV_ROOT_RETURN ? eps_root : eps;
    if (flag == CV_ROOT_RETURN) {
      ++roots;
      std::array<int, vehicle::kNumCorners> which{};
      CVodeGetRootInfo(cv.memory, which.data());
      for (int i = 0; i < vehicle::kNumCorners; ++i) {
        if (which[i] < 0 && in_contact[i]) ++result.contact_losses;
        if (which[i] != 0) in_contact[i] = which[i] > 0;
      }
      must_restart = true;
    }
    if (near(t, t_out, tol)) {
      const Eigen::Map<const GenVec> z(yv), z_dot(yv + kDof);
      // z_ddot of the sample from the interpolant's derivative (CVodeGetDky, order 1) instead
      // of a model evaluation with R, M and Q. Its error is about the local error over the step
      // (tolerance / h), so it is used only after a step of order >= 2 no shorter than the
      // output interval; after a restart (order 1, short steps), at a breakpoint (the road rate
      // jumps there, and with it the tyre damping force) and at a contact transition the model
      // is evaluated as before. docs/performance.md, "mbsim speed (issue 16)".
      const double* z_ddot = nullptr;
      int order = 0;
      double last_step = 0.0;
      if (!must_restart && !near(t, t_break, tol) &&
          CVodeGetLastOrder(cv.memory, &order) == CV_SUCCESS && order >= 2 &&
          CVodeGetLastStep(cv.memory, &last_step) == CV_SUCCESS &&
          last_step >= settings.output_step && CVodeGetDky(cv.memory, t, 1, cv.dky) == CV_SUCCESS)
        z_ddot = N_VGetArrayPointer(cv.dky) + kDof;
      result.samples.push_back(make_sample(model, data, road, t_out, z, z_dot,
                                           sample_deflections(), z_ddot, &status));
      if (status != EvaluationStatus::kOk) {
        ctx.last_status = status;
        return fail("evaluation of an output sample", CV_RHSFUNC_FAIL, t);
      }
      ++k;
      if (progress && !progress(t_out, duration)) {
        result.error = "cancelled";
        result.time_reached = t;
        return result;
      }
    }
    if (near(t, t_break, tol)) {
      if (++next_break >= breaks.size()) break;
      must_restart = true;
    }
    if (must_restart) {
      // CVodeReInit resets CVODE's counters: keep those of the segment that ends here.
      earlier = read_statistics(cv.memory, earlier, restarts, roots);
      ++restarts;
      if ((flag = CVodeReInit(cv.memory, t, cv.y)) != CV_SUCCESS) return fail("CVodeReInit", flag, t);
      if ((flag = CVodeSetStopTime(cv.memory, breaks[next_break])) != CV_SUCCESS)
        return fail("CVodeSetStopTime", flag, t);
    }
  }
  result.statistics = read_statistics(cv.memory, earlier, restarts, roots);
  result.time_reached = t;
  result.ok = true;
  return result;
}

SimulationResult simulate_scenario(const VehicleModel& model, const vehicle::Scenario& scenario,
                                   const vehicle::SimulationSettings& settings,
                                   StaticEquilibrium* equilibrium,
                                   const ProgressCallback& progress) {
  VehicleData data(model);
  StaticEquilibriumOptions options;
  options.forward_speed = scenario.speed;
  const StaticEquilibrium eq = solve_static_equilibrium(model, data, options);
  if (equilibrium) *equilibrium = eq;
  if (!eq.converged) {
    SimulationResult result;
    char buffer[160];
    std::snprintf(buffer, sizeof buffer,
                  "static equilibrium not found (force residual %.3g N after %d iterations)",
                  eq.force_residual, eq.iterations);
    result.error = buffer;
    return result;
  }
  const vehicle::RoadInput road(scenario, model.parameters().wheelbase());
  return simulate(model, road, eq.z, eq.z_dot, scenario.duration, settings, progress);
}

}  // namespace ridesense::multibody
