// The one process-wide mutex held around every call into HDF5 (fileio/hdf5_file.h, "Thread
// safety"): whether or not the library is built thread-safe, behaviour does not depend on it.
#pragma once

#include <mutex>

namespace ridesense::io {

/// True if the linked HDF5 library was built thread-safe (H5is_library_threadsafe).
bool hdf5_library_is_threadsafe();

/// The mutex this layer holds around every HDF5 call; hold it to call HDF5 directly.
std::mutex& hdf5_mutex();

namespace detail {

/// Held by every function of lib/fileio that calls HDF5, declared before any HDF5 id handle so
/// that the handles close while it is still held. Taking it also switches off HDF5's printing
/// of its error stack for the calling thread and, once per process, HDF5's atexit handler.
struct ApiLock {
  ApiLock();
  std::lock_guard<std::mutex> guard;
};

}  // namespace detail
}  // namespace ridesense::io
