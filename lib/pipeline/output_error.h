// Failed writes of outputs versus bad inputs. The apps map io::Hdf5Error to exit 2 (a bad
// input file) and std::runtime_error to exit 1 (a write failed: a full disk, an unwritable
// folder; docs/architecture.md "Exit codes"). An Hdf5Error thrown while *writing* an output is
// the second kind: write_output() rethrows it as std::runtime_error with the same one-line
// message, as an OutputWriteError, so that the loops over runs can tell it from a failed run
// and stop: the next runs would fail the same way (a full disk).
#pragma once

#include <stdexcept>
#include <utility>

#include "fileio/hdf5_file.h"

namespace ridesense::pipeline {

/// A failed write of an output file (exit 1).
class OutputWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs `write`; an io::Hdf5Error or std::runtime_error it throws becomes an OutputWriteError
/// with the same message.
template <class Write>
void write_output(Write&& write) {
  try {
    std::forward<Write>(write)();
  } catch (const OutputWriteError&) {
    throw;
  } catch (const io::Hdf5Error& e) {
    throw OutputWriteError(e.what());
  } catch (const std::runtime_error& e) {
    throw OutputWriteError(e.what());
  }
}

}  // namespace ridesense::pipeline
