#include "pipeline/log_run.h"

#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "fileio/config_error.h"
#include "io/config_loader.h"
#include "io/estimate_export.h"
#include "io/estimate_file.h"
#include "multibody/imu_mounting.h"
#include "pipeline/estimation.h"
#include "reduced/ride_state.h"

namespace ridesense::pipeline {
namespace {

using estimation::SampleOutcome;
using reduced::StateIndex;

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

estimation::SensorSample to_sample(const io::SensorLogRow& r) {
  estimation::SensorSample s;
  s.time = r.time;
  s.accelerometer = r.accelerometer;
  s.gyroscope = r.gyroscope;
  s.strut_length = r.strut_length;
  return s;
}

io::SensorLogRow row_of(const io::SensorLog& log, std::size_t k) {
  io::SensorLogRow r;
  r.time = log.time[k];
  r.accelerometer = log.accelerometer[k];
  r.gyroscope = log.gyroscope[k];
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.strut_length = log.has_strut_length() ? log.strut_length[k] : std::array<double, 4>{nan, nan, nan, nan};
  r.speed = log.has_speed() ? log.speed[k] : nan;
  return r;
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::string LogRunOptions::validate() const {
  if (!(lead_in >= 0.0) || !std::isfinite(lead_in))
    return "--lead-in: must be a finite number of seconds >= 0 (got " + number(lead_in) + ")";
  if (!(ranges.accelerometer > 0.0))
    return "--accel-range: must be > 0 m/s^2 (got " + number(ranges.accelerometer) + ")";
  if (!(ranges.gyroscope > 0.0))
    return "--gyro-range: must be > 0 rad/s (got " + number(ranges.gyroscope) + ")";
  for (const auto& [flag, v] : {std::pair{"--imu-position", imu_position}, std::pair{"--imu-rotation-deg", imu_rotation}})
    if (v)
      for (double c : *v)
        if (!std::isfinite(c)) return std::string(flag) + ": three finite numbers expected (got " + number(c) + ")";
  if (!(gravity > 0.0) || !std::isfinite(gravity)) return "gravity must be > 0 (got " + number(gravity) + ")";
  if (!export_format.empty() && export_format != "csv" && export_format != "mat")
    return "--export: '" + export_format + "' (expected csv or mat)";
  if (jobs < 1) return "--jobs: must be >= 1";
  return {};
}

estimation::ImuModel nominal_imu_model(const io::SensorLog& log, const LogRunOptions& options) {
  std::array<double, 3> position{}, rotation{};
  if (options.vehicle_imu) {
    for (int k = 0; k < 3; ++k) {
      position[static_cast<std::size_t>(k)] = options.vehicle_imu->position[k];
      rotation[static_cast<std::size_t>(k)] = options.vehicle_imu->rotation[k];
    }
  }
  if (log.mounting_given) {
    position = log.imu.position;
    rotation = log.imu.rotation;
  }
  if (options.imu_position) position = *options.imu_position;
  if (options.imu_rotation) rotation = *options.imu_rotation;
  estimation::ImuModel imu;
  imu.position = Eigen::Vector3d(position[0], position[1], position[2]);
  imu.imu_to_body = multibody::imu_to_body_rotation(Vec3(rotation[0], rotation[1], rotation[2]));
  return imu;
}

estimation::EkfSettings log_ekf_settings(const reduced::ReducedModel& model,
                                         const estimation::TuningParameters& tuning,
                                         const std::string& estimator, double gravity) {
  for (const estimation::EstimatorTuning& e : tuning.estimators)
    if (e.name == estimator) return ekf_settings(model, tuning, e, gravity);
  throw std::invalid_argument("the tuning has no estimator '" + estimator + "'");
}

// ---------------------------------------------------------------------------------------------

LogEstimator::LogEstimator(const reduced::ReducedModel& model, estimation::EkfSettings settings,
                           estimation::ImuModel nominal, double lead_in,
                           estimation::SensorRanges ranges, UpdateCallback on_update,
                           estimation::SampleFilter::GridCallback on_grid)
    : model_(model),
      settings_(std::move(settings)),
      imu_(std::move(nominal)),
      lead_in_(lead_in),
      ranges_(ranges),
      on_update_(std::move(on_update)),
      on_grid_(std::move(on_grid)),
      in_lead_in_(lead_in > 0.0) {}

estimation::SampleCounts LogEstimator::counts() const {
  estimation::SampleCounts c = before_restart_;
  if (filter_) {
    const estimation::SampleCounts& f = filter_->counts();
    c.samples += f.samples;
    c.updates += f.updates;
    c.gaps += f.gaps;
    c.masked_rows += f.masked_rows;
    c.clipped += f.clipped;
    c.refused += f.refused;
    if (c.restarts == 0 && f.restarts > 0) {
      c.first_restart_time = f.first_restart_time;
      c.first_restart_error = f.first_restart_error;
    }
    c.restarts += f.restarts;
  }
  return c;
}

void LogEstimator::start(double t0) {
  estimation::EkfSettings s = settings_;
  s.imu = imu_;
  filter_ = std::make_unique<estimation::SampleFilter>(model_, std::move(s), t0, ranges_, on_grid_);
}

void LogEstimator::restart() {
  before_restart_ = counts();
  filter_.reset();
}

void LogEstimator::calibrate() {
  in_lead_in_ = false;
  std::vector<std::array<double, 3>> acc, gyro;
  for (const io::SensorLogRow& r : kept_) {
    acc.push_back(r.accelerometer);
    gyro.push_back(r.gyroscope);
  }
  const reduced::StateVec x0 = model_.static_state();
  try {
    calibration_ = estimation::calibrate_lead_in(acc, gyro, imu_.imu_to_body,
                                                 x0[StateIndex::kZ + StateIndex::kRoll],
                                                 x0[StateIndex::kZ + StateIndex::kPitch], settings_.gravity);
  } catch (const std::invalid_argument& e) {
    kept_.clear();
    throw std::invalid_argument(std::string(e.what()) + " (lead-in of " + number(lead_in_) + " s)");
  }
  imu_ = calibration_.applied_to(imu_);
  calibrated_ = true;
}

SampleOutcome LogEstimator::filter_sample(const io::SensorLogRow& row) {
  if (!filter_) start(row.time);
  const SampleOutcome o = filter_->push(to_sample(row));
  if (o == SampleOutcome::kUpdated && on_update_) on_update_(row.time, filter_->ekf());
  if (o == SampleOutcome::kRefused || o == SampleOutcome::kFailed) error_ = filter_->error();
  return o;
}

SampleOutcome LogEstimator::push(const io::SensorLogRow& row) {
  if (in_lead_in_) {
    if (kept_.empty() || row.time <= kept_.front().time + lead_in_) {
      if (!kept_.empty() && !(row.time > kept_.back().time)) {
        error_ = "sample time " + number(row.time) + " s is not after the previous sample's " +
                 number(kept_.back().time) + " s";
        return SampleOutcome::kRefused;
      }
      kept_.push_back(row);
      return SampleOutcome::kUpdated;
    }
    calibrate();
    std::vector<io::SensorLogRow> kept;
    kept.swap(kept_);
    for (const io::SensorLogRow& r : kept) {
      const SampleOutcome o = filter_sample(r);
      if (o == SampleOutcome::kFailed) return o;
    }
  }
  return filter_sample(row);
}

bool LogEstimator::finish(double end_time) {
  if (in_lead_in_) {
    calibrate();
    std::vector<io::SensorLogRow> kept;
    kept.swap(kept_);
    for (const io::SensorLogRow& r : kept)
      if (filter_sample(r) == SampleOutcome::kFailed) return false;
  }
  if (!filter_) return true;
  if (!filter_->finish(end_time)) {
    error_ = filter_->error();
    return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------

std::vector<LogRun> run_logs(const reduced::ReducedModel& model, const estimation::TuningParameters& tuning,
                             const LogRunOptions& options, std::ostream* progress) {
  if (const std::string reason = options.validate(); !reason.empty()) throw std::invalid_argument(reason);
  // Every log read and checked before any work: a bad one is one error naming it.
  std::vector<io::SensorLog> logs;
  logs.reserve(options.logs.size());
  for (const std::string& path : options.logs) {
    logs.push_back(io::read_sensor_log(path));
    const std::string& v = logs.back().vehicle;
    if (!v.empty() && !options.vehicle_name.empty() && v != options.vehicle_name && v != options.vehicle_file)
      throw std::invalid_argument(path + ": the log is of vehicle '" + v + "', " + options.vehicle_file + " is '" +
                                  options.vehicle_name + "' (give the log's vehicle file with --vehicle)");
  }
  std::vector<std::string> fingerprints;
  for (const std::string& path : options.logs) fingerprints.push_back("log:" + io::config_hash(file_bytes(path)));
  std::vector<LogRun> runs;
  for (std::size_t l = 0; l < logs.size(); ++l)
    for (const std::string& e : options.estimators) {
      LogRun r;
      r.log = options.logs[l];
      r.id = std::filesystem::path(r.log).stem().string();
      r.estimator = e;
      r.path = (std::filesystem::path(options.output_dir) / e / (r.id + ".h5")).string();
      runs.push_back(r);
    }
  // The settings of each estimator (an estimator the tuning lacks is an error now).
  std::vector<estimation::EkfSettings> settings;
  for (const std::string& e : options.estimators) settings.push_back(log_ekf_settings(model, tuning, e, options.gravity));
  if (options.write_files)
    for (const std::string& e : options.estimators)
      std::filesystem::create_directories(std::filesystem::path(options.output_dir) / e);
  std::atomic<std::size_t> next{0};
  std::mutex progress_mutex;
  std::size_t done = 0;
  auto work = [&]() {
    estimation::FilterOutput out;
    for (std::size_t k = next++; k < runs.size(); k = next++) {
      LogRun& run = runs[k];
      const std::size_t l = k / options.estimators.size(), e = k % options.estimators.size();
      const io::SensorLog& log = logs[l];
      try {
        out = estimation::FilterOutput{};
        const double dt = settings[e].time_step;
        double t0 = log.time.front();
        auto on_grid = [&](long n, const estimation::Ekf& ekf) {
          const std::size_t i = static_cast<std::size_t>(n);
          if (out.state.size() <= i) {
            out.time.resize(i + 1);
            out.state.resize(i + 1);
            out.variance.resize(i + 1);
          }
          out.time[i] = t0 + static_cast<double>(n) * dt;
          out.state[i] = ekf.state();
          out.variance[i] = ekf.covariance().diagonal();
        };
        LogEstimator* self = nullptr;
        auto on_update = [&](double t, const estimation::Ekf&) {
          const estimation::UpdateResult& u = self->filter()->last_update();
          out.update_time.push_back(t);
          out.innovation.push_back(u.innovation);
          out.innovation_variance.push_back(u.innovation_variance);
          out.nis.push_back(u.nis);
        };
        LogEstimator estimator(model, settings[e], nominal_imu_model(log, options), options.lead_in,
                               options.ranges, on_update, on_grid);
        self = &estimator;
        const auto t1 = std::chrono::steady_clock::now();
        bool ok = true;
        for (std::size_t i = 0; i < log.time.size() && ok; ++i)
          ok = estimator.push(row_of(log, i)) != SampleOutcome::kFailed;
        ok = ok && estimator.finish(log.time.back());
        run.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
        run.counts = estimator.counts();
        run.calibrated = estimator.calibrated();
        run.calibration = estimator.calibration();
        run.imu = estimator.imu();
        run.duration = log.time.back() - log.time.front();
        if (run.counts.restarts > 0) {  // the file says how many and the first (as run_filter's)
          out.restart_time.assign(static_cast<std::size_t>(run.counts.restarts), run.counts.first_restart_time);
          out.restart_error.assign(static_cast<std::size_t>(run.counts.restarts), run.counts.first_restart_error);
        }
        if (!ok) {
          run.error = estimator.error();
        } else if (options.write_files) {
          io::EstimateProvenance p;
          p.scenario_id = run.id;
          p.estimator = run.estimator;
          p.reference_file = run.log;
          p.reference_fingerprint = fingerprints[l];
          p.model_hash = options.model_hash;
          p.tuning_hash = options.tuning_hash;
          io::write_estimate_file(run.path, out, settings[e].measurements, p, options.states_only);
          if (!options.export_format.empty()) {
            io::EstimateFile file;
            file.path = run.path;
            file.provenance = p;
            file.time = out.time;
            file.state = out.state;
            const std::string ext = options.export_format == "csv" ? ".csv" : ".mat";
            io::export_estimate((std::filesystem::path(run.path).replace_extension(ext)).string(), file,
                                io::estimate_export_format(options.export_format));
          }
          run.ok = true;
        } else {
          run.ok = true;
        }
      } catch (const std::exception& ex) {
        run.ok = false;
        run.error = ex.what();
      }
      if (progress && options.show_progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        *progress << "\rekf-run --log: " << ++done << "/" << runs.size() << std::flush;
      }
    }
  };
  const int threads = std::min<int>(options.jobs, static_cast<int>(runs.size()));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (progress && options.show_progress && !runs.empty()) *progress << "\n";
  return runs;
}

// ---------------------------------------------------------------------------------------------

long stream_estimates(const reduced::ReducedModel& model, const estimation::TuningParameters& tuning,
                      const LogRunOptions& options, std::istream& in, std::ostream& out, std::ostream& err) {
  if (const std::string reason = options.validate(); !reason.empty()) throw std::invalid_argument(reason);
  if (options.estimators.empty()) throw std::invalid_argument("stream: no estimator");
  const estimation::EkfSettings settings = log_ekf_settings(model, tuning, options.estimators.front(), options.gravity);
  io::SensorLogCsvParser parser("stdin");
  std::unique_ptr<LogEstimator> estimator;
  long problems = 0;
  auto problem = [&](const std::string& what) {
    ++problems;
    err << "ekf-run --stream: " << what << "\n" << std::flush;
  };
  // The header line of the estimates, then one line per measurement update.
  {
    std::string header = "time [s]";
    for (int k = 0; k < reduced::kStateSize; ++k)
      header += std::string(",") + reduced::state_names()[k] + " [" + reduced::state_units()[k] + "]";
    out << header << "\n" << std::flush;
  }
  // Shortest round-trip digits (std::to_chars): the same doubles as %.17g once read back, in a
  // third of the time (about 10 us of a line's 31 numbers with snprintf; bench_log_stream).
  std::string text;
  auto append = [&text](double v) {
    char b[32];
    const auto r = std::to_chars(b, b + sizeof b, v);
    text.append(b, r.ptr);
  };
  auto on_update = [&](double t, const estimation::Ekf& ekf) {
    text.clear();
    append(t);
    const reduced::StateVec& x = ekf.state();
    for (int k = 0; k < reduced::kStateSize; ++k) {
      text += ',';
      append(x[k]);
    }
    text += '\n';
    out << text << std::flush;
  };
  std::string line;
  double last_time = 0.0;
  bool any = false;
  while (std::getline(in, line)) {
    bool is_row = false;
    try {
      is_row = parser.feed(line);
    } catch (const std::exception& e) {
      const std::size_t first = line.find_first_not_of(" \t\r");
      const bool header = !parser.has_header() && first != std::string::npos && line[first] != '#';
      if (header) {  // without a header no row can be read: one line, and the stream ends
        problem(std::string(e.what()) + "; the stream cannot go on without a header");
        return problems;
      }
      problem(e.what());
      continue;
    }
    if (!is_row) continue;
    if (!estimator) {
      io::SensorLog meta = parser.metadata();
      estimator = std::make_unique<LogEstimator>(model, settings, nominal_imu_model(meta, options),
                                                 options.lead_in, options.ranges, on_update);
    }
    const io::SensorLogRow& row = parser.row();
    last_time = row.time;
    any = true;
    try {
      const long restarts_before = estimator->counts().restarts;
      const SampleOutcome o = estimator->push(row);
      if (estimator->counts().restarts > restarts_before)  // FilterVariant::restart_on_failure
        problem("stdin:" + std::to_string(parser.line_number()) + ": the filter restarted from its initial state (" +
                (restarts_before == 0 ? estimator->counts().first_restart_error : std::string("a failed update")) + ")");
      if (o == SampleOutcome::kRefused) {
        problem("stdin:" + std::to_string(parser.line_number()) + ": " + estimator->error());
      } else if (o == SampleOutcome::kFailed) {
        problem("stdin:" + std::to_string(parser.line_number()) + ": the filter stopped: " +
                estimator->error() + "; restarting from the static state at the next sample");
        estimator->restart();
      }
    } catch (const std::invalid_argument& e) {  // the lead-in's calibration
      problem("stdin:" + std::to_string(parser.line_number()) + ": " + e.what() +
              "; going on without calibration");
      estimator = std::make_unique<LogEstimator>(model, settings, nominal_imu_model(parser.metadata(), options),
                                                 0.0, options.ranges, on_update);
    }
  }
  if (!parser.has_header()) problem("stdin: no header line (" + std::to_string(parser.line_number()) + " lines read)");
  if (estimator && any) {
    try {
      if (!estimator->finish(last_time)) problem("the filter stopped at the end: " + estimator->error());
    } catch (const std::invalid_argument& e) {
      problem(std::string(e.what()));
    }
  }
  return problems;
}

}  // namespace ridesense::pipeline
