// The process-wide HDF5 mutex, and what taking it also does: HDF5's error printing off for the
// calling thread, HDF5's atexit handler off (fileio/hdf5_lock.h).
#include "fileio/hdf5_lock.h"

#include <hdf5.h>

namespace ridesense::io {
namespace {

std::mutex g_hdf5_mutex;

// HDF5 keeps the "automatic error printing" setting per thread in thread-safe builds (and
// globally otherwise): switch it off once for every thread that enters this layer.
void silence_hdf5_error_printing_for_this_thread() {
  thread_local bool silenced = false;
  if (!silenced) {
    // Cannot report a failure here without the error stack we are configuring; a failure
    // would only mean HDF5 keeps printing, which is harmless.
    (void)H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    silenced = true;
  }
}

// HDF5 closes every id still open at exit() in an atexit handler. After a write failed (a full
// disk) H5Fclose can fail and leave the file id open with a dirty cache, and HDF5 1.10.8 then
// crashes (SIGSEGV in H5F__close_cb from H5_term_library) when that handler closes it again:
// the process died at exit without its message (docs/bad_inputs.md, G1). Our writers close or
// abandon every file they open before they return, so nothing needs HDF5's handler: it is
// switched off before the library's first use (H5dont_atexit must precede every other call;
// if another part of the process already used HDF5 it returns an error, which changes nothing).
void disable_hdf5_atexit_once() {
  static std::once_flag once;
  std::call_once(once, [] { (void)H5dont_atexit(); });
}

}  // namespace

namespace detail {

ApiLock::ApiLock() : guard(hdf5_mutex()) {
  disable_hdf5_atexit_once();
  silence_hdf5_error_printing_for_this_thread();
}

}  // namespace detail

bool hdf5_library_is_threadsafe() {
  detail::ApiLock lock;
  hbool_t threadsafe = 0;
  if (H5is_library_threadsafe(&threadsafe) < 0) return false;
  return threadsafe != 0;
}

std::mutex& hdf5_mutex() { return g_hdf5_mutex; }

}  // namespace ridesense::io
