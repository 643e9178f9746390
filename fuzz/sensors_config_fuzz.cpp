// fuzz_sensors_config: io::load_sensors_from_string (lib/io/config_loader.h) on any bytes.
// Contract: it returns, or throws io::ConfigError with a one-line message.
#include <cmath>

#include "fuzz_support.h"
#include "io/config_loader.h"

using namespace ridesense;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = fuzz::as_text(data, size);
  try {
    const io::LoadedSensors s = io::load_sensors_from_string(text, "fuzz/sensors.yaml");
    if (s.text != text || s.hash != io::config_hash(text)) {
      fuzz::contract_violation("LoadedSensors text or hash differ from the input");
    }
    const vehicle::SensorParameters& p = s.parameters;
    if (!(std::isfinite(p.sample_rate) && p.sample_rate > 0) ||
        !(std::isfinite(p.accelerometer_noise) && p.accelerometer_noise >= 0) ||
        !(std::isfinite(p.gyroscope_noise) && p.gyroscope_noise >= 0) ||
        !(std::isfinite(p.deflection_noise) && p.deflection_noise >= 0)) {
      fuzz::contract_violation("loaded sensors outside the checked ranges");
    }
  } catch (const io::ConfigError& e) {
    fuzz::check_one_line(e, "ConfigError");
  } catch (...) {
    fuzz::unexpected_exception("load_sensors_from_string");
  }
  return 0;
}
