// fuzz_reference_file: io::read_reference_file and io::existing_reference_fingerprint
// (lib/io/reference_file.h) on any bytes, written to a scratch file.
// Contract: read_reference_file returns or throws io::Hdf5Error, or io::ConfigError for a bad
// vehicle config stored in the file, with a one-line message; existing_reference_fingerprint
// never throws. HDF5 prints nothing (scripts/fuzz.sh checks the logs).
#include "hdf5_support.h"
#include "io/reference_file.h"

using namespace ridesense;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fuzz::Hdf5IdCheck no_open_ids;  // checked last, after everything below is closed
  const std::string path = fuzz::write_scratch_file(data, size, "reference.h5");
  const fuzz::RemoveOnExit remove_input(path);
  try {
    (void)io::existing_reference_fingerprint(path);
  } catch (...) {
    fuzz::unexpected_exception("existing_reference_fingerprint (documented never to throw)");
  }
  try {
    const io::ReferenceFile f = io::read_reference_file(path);
    const std::size_t n = f.truth_time.rows, m = f.sensor_time.rows;
    if (f.z.rows != n || f.z.cols != 7 || f.energy.rows != n || f.deflection.rows != m ||
        f.deflection.cols != 4) {
      fuzz::contract_violation("read_reference_file returned tables of unchecked shapes");
    }
  } catch (const io::Hdf5Error& e) {
    fuzz::check_one_line(e, "Hdf5Error");
  } catch (const io::ConfigError& e) {
    fuzz::check_one_line(e, "ConfigError");
  } catch (...) {
    fuzz::unexpected_exception("read_reference_file");
  }
  return 0;
}
