// fuzz_hdf5_reader: io::Hdf5Reader (lib/fileio/hdf5_file.h) on any bytes, written to a scratch file
// and opened; then every reader call on the objects and attributes the seeds have
// (fuzz_make_seeds writes a small table file and a short reference file).
// Contract: every call returns or throws io::Hdf5Error with a one-line message; HDF5 prints
// nothing (scripts/fuzz.sh fails if "HDF5-DIAG" appears in a log).
#include "hdf5_support.h"

using namespace ridesense;

namespace {

template <typename Call>
void guarded(const char* name, Call call) {
  fuzz::guarded<io::Hdf5Error>(name, "Hdf5Error", call);
}

const char* const kObjects[] = {"/", "/t", "/text", "/group", "/group/t", "/truth", "/truth/z",
                                "/truth/time", "/sensors/gyroscope", "/config/vehicle_yaml",
                                "/solver", "/missing", "/t/below"};
const char* const kAttributes[] = {"format", "format_version", "status", "columns", "units",
                                   "unit", "seed", "speed_mps", "note", "count", "names",
                                   "contact_losses", "wall_time_s", "missing"};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fuzz::Hdf5IdCheck no_open_ids;  // checked last, after everything below is closed
  const std::string path = fuzz::write_scratch_file(data, size, "input.h5");
  const fuzz::RemoveOnExit remove_input(path);
  std::optional<io::Hdf5Reader> reader;
  try {
    reader.emplace(path);
  } catch (const io::Hdf5Error& e) {
    fuzz::check_one_line(e, "Hdf5Error");
    return 0;
  } catch (...) {
    fuzz::unexpected_exception("Hdf5Reader::Hdf5Reader");
  }
  const io::Hdf5Reader& r = *reader;
  guarded("require_format", [&] { r.require_format("ridesense-reference", 1); });
  guarded("require_format", [&] { r.require_format("ridesense-fuzz-seed", 1); });
  for (const char* object : kObjects) {
    bool exists = false;
    guarded("has", [&] { exists = r.has(object); });
    if (!exists) {
      guarded("read_text", [&] { (void)r.read_text(object); });  // the "no such dataset" path
      continue;
    }
    guarded("read_table", [&] {
      const io::Table t = r.read_table(object);
      if (t.data.size() != t.rows * t.cols || t.columns.size() != t.cols ||
          t.units.size() != t.cols) {
        fuzz::contract_violation(std::string("read_table(") + object + ") returned a table of " +
                                 "inconsistent sizes");
      }
    });
    guarded("read_table", [&] { (void)r.read_table(object, 2, 4, {"a", "b"}); });
    guarded("read_text", [&] { (void)r.read_text(object); });
    for (const char* name : kAttributes) {
      bool has_attribute = false;
      guarded("has_attribute", [&] { has_attribute = r.has_attribute(object, name); });
      if (!has_attribute) continue;
      guarded("string_attribute", [&] { (void)r.string_attribute(object, name); });
      guarded("double_attribute", [&] { (void)r.double_attribute(object, name); });
      guarded("int_attribute", [&] { (void)r.int_attribute(object, name); });
      guarded("uint_attribute", [&] { (void)r.uint_attribute(object, name); });
      guarded("string_array_attribute", [&] { (void)r.string_array_attribute(object, name); });
    }
  }
  guarded("string_attribute", [&] { (void)r.string_attribute("/", "missing"); });
  return 0;
}
