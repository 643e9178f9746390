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

/// Shortest text that reads back as the same double. A point is added to an exponent-only
/// mantissa ("1e-05" -> "1.0e-05") because YAML 1.1 readers (PyYAML) take "1e-05" for a string.
std::string yaml_number(double value);

/// A YAML double-quoted scalar (so that paths and ids with ':', '#', spaces or leading digits
/// stay strings for every YAML reader).
std::string yaml_quoted(const std::string& text);

}  // namespace ridesense::io
