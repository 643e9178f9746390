// Score files: the per-run errors of one estimator folder's estimate files, kept so that a sweep
// can delete the estimates (docs/evaluate.md, "Score files"; issue 16).
//
// `evaluate report` takes from a sweep folder (perturbation p<k>, noise, tuning and their
// paper_estimator copies) only each run's id, estimator (and smoother) and the errors of
// evaluate_run(): RMSE and max |error| of the six metrics, absolute and relative to the steady
// state (units m and rad, pipeline/evaluate.h). `evaluate score` computes exactly these with
// evaluate_estimates() and writes them into <estimator folder>/scores.tsv; the report then reads
// them instead of the estimates (evaluate_estimator_folders), and prints the same bytes.
//
// File (text, tab-separated, numbers %.17g so that every double reads back bit for bit; written to
// a temporary file and renamed):
//   # <comment line>
//   format  ridesense-scores
//   version 1
//   file    <estimate file name> <size in bytes> <modification time, ns since the epoch>
//   ...     (one a file scored, sorted by name)
//   run     <file name> <scenario id> <estimator> <smoother or ""> <reference fingerprint>
//           then 24 numbers: rmse[6], max_abs[6] (absolute), rmse[6], max_abs[6] (relative),
//           metrics in the order of pipeline::Metric; "nan" where a metric does not apply;
//           then (version 2) the filter's consistency statistics (pipeline/consistency.h), six
//           fields: K, m, mean NIS, m_s, mean NIS_s, mean NEES; all six empty for a smoothed run
//           and for a file without /innovation (--states-only), m_s and NIS_s empty without
//           /innovation/nis_sensors, NEES empty without /innovation/nees
//   ...     (one a run, in the order of evaluate_estimates: files sorted, a file's smoothed run
//           after its filter's)
// Staleness: the reference fingerprint of each run must equal its reference file's (else an
// error, as for an estimate of another dataset). While estimate files are in the folder, the score
// file is used only if it lists exactly them (names, sizes, modification times) and has this
// version; otherwise the estimates are scored. Without estimate files the score file is used, and
// one of another version is an error. Version 1 (the errors without the consistency fields) is
// still read: its runs' consistency is then read from the estimate files where they are, and
// missing from the consistency table where they are not.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/evaluate.h"

namespace ridesense::pipeline {

inline constexpr const char* kScoresFileName = "scores.tsv";
inline constexpr const char* kScoresFormat = "ridesense-scores";
/// Bump when evaluate_run() computes other numbers: older score files are then stale. Version 2
/// added the consistency fields (version 1 files are still read, see above).
inline constexpr int kScoresFormatVersion = 2;

/// One estimate file as it was scored.
struct ScoredFile {
  std::string name;           ///< file name inside the estimator folder
  std::uintmax_t size = 0;    ///< [bytes]
  std::int64_t mtime_ns = 0;  ///< modification time [ns since the epoch]
  bool operator==(const ScoredFile& o) const { return name == o.name && size == o.size && mtime_ns == o.mtime_ns; }
};

/// The scores of one estimator folder.
struct FolderScores {
  std::vector<ScoredFile> files;  ///< sorted by name
  std::vector<EvaluatedRun> runs;  ///< in evaluate_estimates' order; path = <folder>/<file name>
};

/// <folder>/scores.tsv
std::string scores_path(const std::string& estimator_folder);

/// The estimate files (*.h5) directly in `folder`, sorted by name, with size and time.
std::vector<ScoredFile> estimate_files_of(const std::string& folder);

/// Scores the estimate files of `folder` with evaluate_estimates (errors as it), and reads each
/// filter run's consistency statistics (read_run_consistency; consistency_known set on every run).
FolderScores score_folder(const std::string& folder, ReferenceSet& references, const EvaluateOptions& options);

/// The text of a score file of `scores` (the fingerprints from `references`).
std::string scores_text(const FolderScores& scores, ReferenceSet& references);

/// Parses the score file `path` of `folder`: the runs get their scenario from `references` and
/// path <folder>/<file>. Throws std::invalid_argument naming path:line for a malformed line, an id
/// without a reference (io::Hdf5Error), or (with `check_fingerprint`) a reference fingerprint that
/// differs from the reference file's. Returns nullopt if the version is not kScoresFormatVersion.
std::optional<FolderScores> read_scores(const std::string& path, const std::string& folder, ReferenceSet& references,
                                        bool check_fingerprint = true);

/// The runs of one estimator folder: from its score file where it is current (see the top of this
/// file), else from its estimate files (score_folder).
FolderScores evaluate_estimator_folder(const std::string& folder, ReferenceSet& references, const EvaluateOptions& options);

/// evaluate_estimates(estimate_files_in(input)...) for files and folders as `evaluate table` and
/// the report take them (a file; an estimator folder; a folder of <estimator>/ sub-folders, sorted),
/// but each estimator folder through evaluate_estimator_folder. The same runs, in the same order,
/// whether the estimates or their score files are read. Throws std::invalid_argument for an input
/// that does not exist or holds neither estimate files nor score files.
std::vector<EvaluatedRun> evaluate_estimates_or_scores(const std::vector<std::string>& inputs, ReferenceSet& references,
                                                       const EvaluateOptions& options);

/// The runs of the folder `dir` of <estimator>/ sub-folders (evaluate_estimates_or_scores).
std::vector<EvaluatedRun> evaluate_estimator_folders(const std::string& dir, ReferenceSet& references, int jobs);

/// True if `folder` holds estimate files or a score file.
bool is_estimator_folder(const std::string& folder);

/// The number of files a score file in `folder` lists (0 if there is none or it lists none).
std::size_t scored_file_count(const std::string& folder);

}  // namespace ridesense::pipeline
