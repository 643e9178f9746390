// Internal to lib/fileio (hdf5_writer.cpp): the temporary files of Hdf5Writer (docs/hdf5.md,
// "Temporary file names"): their names "<stem>.<pid>.<n><ext>.tmp" beside the final path, the
// registry of the names live writers of this process use, the removal of the files of killed
// writers, and the rename over the final path with the fsyncs that make it durable.
// Every function that reads or changes the registry requires the caller to hold hdf5_mutex()
// (detail::ApiLock).
#pragma once

#include <cstddef>
#include <set>
#include <string>

namespace ridesense::io::detail {

/// Final paths being written by live writers of this process, as normalized_key()s.
std::set<std::string>& active_final_paths();

/// Temporary paths of live writers of this process, as normalized_key()s: the stale-file cleanup
/// never removes one of them, even though their pid is this process's.
std::set<std::string>& active_temp_paths();

/// The absolute, lexically normal form of `path` (the path itself if that fails): the key of
/// both registries.
std::string normalized_key(const std::string& path);

/// The next temporary name of `final_path` for this process, "<dir>/<stem>.<pid>.<n><ext>.tmp"
/// (n from a process-wide counter; run.h5 -> run.4242.7.h5.tmp). Not created here.
std::string next_temp_path(const std::string& final_path);

/// Removes the temporary files of `final_path` that no live writer owns (see
/// remove_stale_temp_files() in fileio/hdf5_writer.h). Never throws.
std::size_t remove_stale_temps_locked(const std::string& final_path) noexcept;

/// fsync of a file (Hdf5Error naming file_for_errors if it cannot be opened or synced) or of a
/// folder (best effort: never throws).
void sync_path(const std::string& path, bool is_folder, const std::string& file_for_errors);

/// Renames the complete temporary file over `final_path` (atomic on POSIX; Hdf5Error naming
/// final_path if it fails) and, with sync_folder, fsyncs the folder so that the rename survives
/// a power loss.
void rename_into_place(const std::string& temp_path, const std::string& final_path,
                       bool sync_folder);

}  // namespace ridesense::io::detail
