// fuzz_reduced_model: io::read_reduced_model_from_string (lib/io/reduced_model_file.h) on any
// bytes. Contract: it returns, or throws io::ConfigError with a one-line message. A model that
// loads is written back by reduced_model_text (what write_reduced_model_file writes) and that
// text must load again and give the same text: the file round-trips bit for bit.
#include "fuzz_support.h"
#include "io/reduced_model_file.h"

using namespace ridesense;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = fuzz::as_text(data, size);
  io::ReducedModelFile model;
  try {
    model = io::read_reduced_model_from_string(text, "fuzz/reduced.yaml");
  } catch (const io::ConfigError& e) {
    fuzz::check_one_line(e, "ConfigError");
    return 0;
  } catch (...) {
    fuzz::unexpected_exception("read_reduced_model_from_string");
  }
  if (model.text != text || model.hash != io::config_hash(text)) {
    fuzz::contract_violation("ReducedModelFile text or hash differ from the input");
  }
  try {
    const std::string written = io::reduced_model_text(model.parameters, model.provenance);
    const io::ReducedModelFile again = io::read_reduced_model_from_string(written, "written");
    if (io::reduced_model_text(again.parameters, again.provenance) != written) {
      fuzz::contract_violation("a loaded model does not round-trip through reduced_model_text");
    }
  } catch (const std::exception& e) {
    fuzz::contract_violation(std::string("a loaded model, written back, does not load: ") +
                             e.what());
  }
  return 0;
}
