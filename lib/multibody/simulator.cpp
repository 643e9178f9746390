#include "multibody/simulator.h"

#include <cmath>
#include <cstdio>
#include <memory>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

namespace ridesense::multibody {
namespace {

constexpr int kStateSize = 2 * kDof;

struct RhsContext {
  const VehicleModel* model = nullptr;
  const vehicle::RoadInput* road = nullptr;
  VehicleData* data = nullptr;
  EvaluationStatus last_status = EvaluationStatus::kOk;
};

std::array<vehicle::ContactInput, vehicle::kNumCorners> road_at(const vehicle::RoadInput& road,
                                                                double t) {
  std::array<vehicle::ContactInput, vehicle::kNumCorners> in;
  for (int i = 0; i < vehicle::kNumCorners; ++i) in[i] = road.at(i, t);
  return in;
}

int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* ctx = static_cast<RhsContext*>(user_data);
  const double* yv = N_VGetArrayPointer(y);
  double* dv = N_VGetArrayPointer(ydot);
  const Eigen::Map<const GenVec> z(yv), z_dot(yv + kDof);
  ctx->last_status = evaluate(*ctx->model, *ctx->data, z, z_dot, road_at(*ctx->road, t));
  switch (ctx->last_status) {
    case EvaluationStatus::kOk: break;
    case EvaluationStatus::kPositionProblemFailed:
    case EvaluationStatus::kNonFinite: return 1;  // recoverable: CVODE retries a smaller step
    case EvaluationStatus::kMassMatrixSingular: return -1;
  }
  Eigen::Map<GenVec> velocity_out(dv), acceleration_out(dv + kDof);
  velocity_out = z_dot;
  acceleration_out = ctx->data->z_ddot;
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
    gout[i] = axle.tyre_stiffness * (axle.tyre_unloaded_radius - (zi - in.height)) +
              axle.tyre_damping * (in.rate - z_dot[Coord::wheel_z(i)]);
  }
  return 0;
}

/// RAII owner of the SUNDIALS objects of one run (context freed last).
struct Cvode {
  SUNContext context = nullptr;
  N_Vector y = nullptr;
  N_Vector abstol = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver solver = nullptr;
  SUNNonlinearSolver fixed_point = nullptr;
  void* memory = nullptr;
  ~Cvode() {
    if (memory) CVodeFree(&memory);
    if (fixed_point) SUNNonlinSolFree(fixed_point);
    if (solver) SUNLinSolFree(solver);
    if (matrix) SUNMatDestroy(matrix);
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

SolverStatistics read_statistics(void* memory, long restarts, long roots) {
  SolverStatistics s;
  CVodeGetNumSteps(memory, &s.steps);
  CVodeGetNumRhsEvals(memory, &s.rhs_evaluations);
  CVodeGetNumLinSolvSetups(memory, &s.linear_setups);
  CVodeGetNumErrTestFails(memory, &s.error_test_failures);
  CVodeGetNumNonlinSolvConvFails(memory, &s.nonlinear_failures);
  CVodeGetLastStep(memory, &s.last_step);
  s.restarts = restarts;
  s.root_returns = roots;
  return s;
}

TruthSample make_sample(const VehicleModel& model, VehicleData& data,
                        const vehicle::RoadInput& road, double t, const GenVec& z,
                        const GenVec& z_dot, bool* ok) {
  TruthSample s;
  const auto in = road_at(road, t);
  *ok = evaluate(model, data, z, z_dot, in) == EvaluationStatus::kOk;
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
  RhsContext ctx{&model, &road, &data};
  Cvode cv;
  long restarts = 0, roots = 0;
  auto fail = [&](const std::string& what, int flag, double t) {
    result.ok = false;
    result.time_reached = t;
    if (cv.memory) result.statistics = read_statistics(cv.memory, restarts, roots);
    char buffer[512];
    std::snprintf(buffer, sizeof buffer,
                  "%s failed with %s at t = %.6f s (steps %ld, rhs evaluations %ld, error-test "
                  "failures %ld, last step %.3g s%s%s)",
                  what.c_str(), flag_name(flag).c_str(), t, result.statistics.steps,
                  result.statistics.rhs_evaluations, result.statistics.error_test_failures,
                  result.statistics.last_step, flag == CV_RHSFUNC_FAIL || flag == CV_REPTD_RHSFUNC_ERR || flag == CV_UNREC_RHSFUNC_ERR ? "; model: " : "",
                  flag == CV_RHSFUNC_FAIL || flag == CV_REPTD_RHSFUNC_ERR || flag == CV_UNREC_RHSFUNC_ERR ? to_string(ctx.last_status) : "");
    result.error = buffer;
    return result;
  };

  if (SUNContext_Create(nullptr, &cv.context) != 0) return fail("SUNContext_Create", CV_MEM_FAIL, 0);
  cv.y = N_VNew_Serial(kStateSize, cv.context);
  cv.abstol = N_VNew_Serial(kStateSize, cv.context);
  if (!cv.y || !cv.abstol) return fail("N_VNew_Serial", CV_MEM_FAIL, 0);
  double* yv = N_VGetArrayPointer(cv.y);
  double* av = N_VGetArrayPointer(cv.abstol);
  for (int k = 0; k < kDof; ++k) {
    yv[k] = z0[k];
    yv[kDof + k] = z0_dot[k];
    av[k] = settings.abs_tol_position;
    av[kDof + k] = settings.abs_tol_velocity;
  }
  cv.memory = CVodeCreate(CV_ADAMS, cv.context);
  if (!cv.memory) return fail("CVodeCreate", CV_MEM_FAIL, 0);
  int flag = CVodeInit(cv.memory, rhs, 0.0, cv.y);
  if (flag != CV_SUCCESS) return fail("CVodeInit", flag, 0);
  if ((flag = CVodeSVtolerances(cv.memory, settings.relative_tolerance, cv.abstol)) != CV_SUCCESS)
    return fail("CVodeSVtolerances", flag, 0);
  if ((flag = CVodeSetUserData(cv.memory, &ctx)) != CV_SUCCESS) return fail("CVodeSetUserData", flag, 0);
  if (settings.nonlinear_solver == vehicle::NonlinearSolver::kNewtonDense) {
    cv.matrix = SUNDenseMatrix(kStateSize, kStateSize, cv.context);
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
  bool ok = true;
  result.samples.push_back(make_sample(model, data, road, 0.0, z0, z0_dot, &ok));
  if (!ok) return fail("evaluation of the initial state", CV_RHSFUNC_FAIL, 0);
  std::array<bool, vehicle::kNumCorners> in_contact;
  for (int i = 0; i < vehicle::kNumCorners; ++i)
    in_contact[i] = result.samples.back().tyre_force[i] > 0.0;

  std::size_t next_break = 0;
  while (next_break < breaks.size() && breaks[next_break] <= 0.0) ++next_break;
  if ((flag = CVodeSetStopTime(cv.memory, breaks[next_break])) != CV_SUCCESS)
    return fail("CVodeSetStopTime", flag, 0);
  long k = 1;
  double t = 0.0;
  const double eps = 1e-12;
  auto restart = [&](double at) {
    ++restarts;
    return CVodeReInit(cv.memory, at, cv.y);
  };
  while (k <= n_out) {
    const double t_out = k * settings.output_step;
    const double t_break = breaks[next_break];
    const double target = std::min(t_out, t_break);
    flag = CVode(cv.memory, target, cv.y, &t, CV_NORMAL);
    if (flag == CV_ROOT_RETURN) {
      ++roots;
      std::array<int, vehicle::kNumCorners> which{};
      CVodeGetRootInfo(cv.memory, which.data());
      for (int i = 0; i < vehicle::kNumCorners; ++i) {
        if (which[i] < 0 && in_contact[i]) ++result.contact_losses;
        if (which[i] != 0) in_contact[i] = which[i] > 0;
      }
      if ((flag = restart(t)) != CV_SUCCESS) return fail("CVodeReInit", flag, t);
      if ((flag = CVodeSetStopTime(cv.memory, t_break)) != CV_SUCCESS)
        return fail("CVodeSetStopTime", flag, t);
      continue;
    }
    if (flag < 0) return fail("CVode", flag, t);
    if (std::abs(t - t_out) <= eps * std::max(1.0, t_out)) {
      const Eigen::Map<const GenVec> z(yv), z_dot(yv + kDof);
      result.samples.push_back(make_sample(model, data, road, t_out, z, z_dot, &ok));
      if (!ok) return fail("evaluation of an output sample", CV_RHSFUNC_FAIL, t);
      ++k;
      if (progress && !progress(t_out, duration)) {
        result.error = "cancelled";
        result.time_reached = t;
        return result;
      }
    }
    if (std::abs(t - t_break) <= eps * std::max(1.0, t_break)) {
      if (++next_break >= breaks.size()) break;
      if ((flag = restart(t)) != CV_SUCCESS) return fail("CVodeReInit", flag, t);
      if ((flag = CVodeSetStopTime(cv.memory, breaks[next_break])) != CV_SUCCESS)
        return fail("CVodeSetStopTime", flag, t);
    }
  }
  result.statistics = read_statistics(cv.memory, restarts, roots);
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
