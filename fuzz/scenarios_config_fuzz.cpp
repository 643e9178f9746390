// fuzz_scenarios_config: io::load_scenarios_from_string (lib/io/config_loader.h) on any bytes,
// without and with the wheelbase check (the paper's 2.56 m).
// Contract: it returns, or throws io::ConfigError with a one-line message. A returned list has
// at least one run, unique ids, valid simulation settings and 0 <= obstacle time < duration.
#include <cmath>
#include <set>

#include "fuzz_support.h"
#include "io/config_loader.h"

using namespace ridesense;

namespace {

void check_loaded(const io::LoadedScenarios& s, const std::string& text) {
  if (s.text != text || s.hash != io::config_hash(text)) {
    fuzz::contract_violation("LoadedScenarios text or hash differ from the input");
  }
  if (s.runs.empty()) fuzz::contract_violation("loaded scenario file without runs");
  if (const std::string reason = s.simulation.validate(); !reason.empty()) {
    fuzz::contract_violation("loaded invalid simulation settings: " + reason);
  }
  std::set<std::string> ids;
  for (const vehicle::Scenario& run : s.runs) {
    if (run.id.empty() || !ids.insert(run.id).second) {
      fuzz::contract_violation("empty or duplicate scenario id '" + run.id + "'");
    }
    if (!(std::isfinite(run.speed) && run.speed > 0) ||
        !(std::isfinite(run.duration) && run.duration > 0) ||
        !(run.obstacle_time >= 0 && run.obstacle_time < run.duration)) {
      fuzz::contract_violation("run " + run.id + " outside the checked ranges");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = fuzz::as_text(data, size);
  for (const double wheelbase : {0.0, 2.56}) {
    try {
      check_loaded(io::load_scenarios_from_string(text, "fuzz/scenarios.yaml", wheelbase), text);
    } catch (const io::ConfigError& e) {
      fuzz::check_one_line(e, "ConfigError");
    } catch (...) {
      fuzz::unexpected_exception("load_scenarios_from_string");
    }
  }
  return 0;
}
