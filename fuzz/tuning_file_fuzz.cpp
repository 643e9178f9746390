// fuzz_tuning_file: io::read_tuning_from_string (lib/io/tuning_file.h) on any bytes, then
// find_estimator and check_tuning_matches_model on what loaded.
// Contract: they return, or throw io::ConfigError with a one-line message. A tuning that loads
// is written back by tuning_text (what write_tuning_file writes) and that text must load again
// and give the same text: the file round-trips bit for bit.
#include "fuzz_support.h"
#include "io/config_loader.h"
#include "io/tuning_file.h"

using namespace ridesense;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = fuzz::as_text(data, size);
  io::TuningFile tuning;
  try {
    tuning = io::read_tuning_from_string(text, "fuzz/tuning.yaml");
  } catch (const io::ConfigError& e) {
    fuzz::check_one_line(e, "ConfigError");
    return 0;
  } catch (...) {
    fuzz::unexpected_exception("read_tuning_from_string");
  }
  if (tuning.text != text || tuning.hash != io::config_hash(text)) {
    fuzz::contract_violation("TuningFile text or hash differ from the input");
  }
  for (const char* name : {"imu", "imu+deflection", "no such estimator"}) {
    try {
      const estimation::EstimatorTuning& e = io::find_estimator(tuning, name);
      if (e.name != name) fuzz::contract_violation("find_estimator returned another estimator");
    } catch (const io::ConfigError& e) {
      fuzz::check_one_line(e, "ConfigError");
    } catch (...) {
      fuzz::unexpected_exception("find_estimator");
    }
  }
  for (const bool allow : {false, true}) {
    try {
      io::check_tuning_matches_model(tuning, "0123456789abcdef", allow);
    } catch (const io::ConfigError& e) {
      if (allow) fuzz::contract_violation("check_tuning_matches_model threw with allow_mismatch");
      fuzz::check_one_line(e, "ConfigError");
    } catch (...) {
      fuzz::unexpected_exception("check_tuning_matches_model");
    }
  }
  try {
    const std::string written = io::tuning_text(tuning.parameters);
    const io::TuningFile again = io::read_tuning_from_string(written, "written");
    if (io::tuning_text(again.parameters) != written) {
      fuzz::contract_violation("a loaded tuning does not round-trip through tuning_text");
    }
  } catch (const std::exception& e) {
    fuzz::contract_violation(std::string("a loaded tuning, written back, does not load: ") +
                             e.what());
  }
  return 0;
}
