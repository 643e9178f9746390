// Crash-safe HDF5 writing and checked reading (SPEC sections 5 and 11), over the HDF5 C API:
// the one header to include. Its parts, one job each:
//   hdf5_types.h      Hdf5Error, Table and the root attribute names writer and reader share
//   hdf5_lock.h       the process-wide mutex held around every HDF5 call
//   hdf5_writer.h     Hdf5Writer (temporary file, status last, rename) and its options
//   hdf5_reader.h     Hdf5Reader (checked reading, size guards)
// and, internal to lib/fileio: hdf5_detail.h (HDF5 error stack to one line, RAII ids, object
// paths), hdf5_temp_file.h (temporary names, their registry and stale-file cleanup) and
// hdf5_chunk_codec.h (HDF5's chunk filters, byte for byte, for direct chunk writes).
//
// Guarantees (details and reasons in docs/hdf5.md):
// - A final path is never opened for writing. Hdf5Writer writes a temporary file beside it,
//   "<stem>.<pid>.<n><ext>.tmp" for "<stem><ext>" (run.h5 -> run.4242.7.h5.tmp: unique per
//   process and writer, created with O_EXCL), and commit() writes the root attribute
//   status = "complete" last, flushes, closes, syncs the file to disk and renames it over the
//   final path (atomic on POSIX). A writer destroyed without commit() deletes its temporary
//   file: the final path is then exactly as it was before. Two processes writing the same file
//   each write their own temporary file; the last rename wins, and the final path only ever
//   names a complete file. (A process killed outright leaves a stale temporary file; the next
//   writer of that final path removes it, see remove_stale_temp_files(); readers never look at
//   *.tmp files.)
// - Tables are 2-D float64 datasets [rows = samples, cols = signals], time-major, stored
//   row-major, so numpy/h5py read them as [N, k] exactly as written, with string-array
//   attributes "columns" and "units" (and "unit" when all units are equal).
// - Strings (attributes and texts) are variable-length, marked UTF-8; bytes are stored as given.
// - Every HDF5 return value is checked; failures throw Hdf5Error, a one-line message
//   "<file>: <object path>: <problem>" that includes the innermost HDF5 error description.
//   HDF5's own printing of its error stack is switched off (per thread, as HDF5 requires in
//   thread-safe builds) for every thread that calls into this layer.
//
// Thread safety: every call into HDF5 made by this layer holds one process-wide mutex
// (hdf5_mutex()). The library may or may not be built thread-safe (Debian 12's serial libhdf5
// 1.10.8 is; a self-built or conda one often is not); hdf5_library_is_threadsafe() tells. The lock
// is taken in both cases: a thread-safe HDF5 serialises all API calls behind its own global lock
// anyway, so the extra mutex costs no parallelism, and behaviour does not depend on the build.
// Consequence: several simulations in threads may each write their own file concurrently
// (their HDF5 work is interleaved, not parallel). Code outside this layer that calls HDF5
// directly must hold hdf5_mutex() too. The const member functions of one Hdf5Reader may be
// called from several threads; an Hdf5Writer belongs to one thread at a time.
//
// Object paths are absolute HDF5 paths: "/" (root), "/truth", "/truth/z".
#pragma once

#include "fileio/hdf5_lock.h"
#include "fileio/hdf5_reader.h"
#include "fileio/hdf5_types.h"
#include "fileio/hdf5_writer.h"
