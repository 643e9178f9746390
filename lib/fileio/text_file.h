// Plain-text outputs (YAML models, CSV, Markdown, JSON) written crash-safely, and the YAML
// scalar formatting shared by the model and tuning writers.
#pragma once

#include <string>

namespace ridesense::io {

/// Writes `text` to "<path>.tmp" (parent folders created), flushes and fsyncs it, then renames
/// it over `path` (atomic on POSIX): `path` is either the old file or the whole new one, never a
/// part. On failure the temporary file is removed and std::runtime_error says
/// "cannot write the <what> <path>: <problem>".
void write_file_atomically(const std::string& path, const std::string& text,
                           const std::string& what = "file");

/// Creates `folder` (and its parents) if missing and checks that files can be created in it, by
/// creating and removing an empty probe file ".ridesense-probe.<pid>.<n>" (O_EXCL). For tools
/// that would otherwise do their work first and fail only when they write the result. Throws
/// std::runtime_error "<what> <folder>: cannot create the folder: <reason>" or "<what> <folder>:
/// cannot create files in it: <reason>" (e.g. Permission denied, Not a directory).
void ensure_writable_folder(const std::string& folder, const std::string& what = "output folder");

/// Shortest text that reads back as the same double. A point is added to an exponent-only
/// mantissa ("1e-05" -> "1.0e-05") because YAML 1.1 readers (PyYAML) take "1e-05" for a string.
std::string yaml_number(double value);

/// A YAML double-quoted scalar (so that paths and ids with ':', '#', spaces or leading digits
/// stay strings for every YAML reader).
std::string yaml_quoted(const std::string& text);

}  // namespace ridesense::io
