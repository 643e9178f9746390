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
//   (version 3) for each run of an ISO 8608 road (scenario road iso8608), in the same order, what
//   the report's random-road section reads (pipeline/road_report.h, RoadRunScore):
//   road    <file name> <estimator> contact_rmse contact_nrmse band_lo band_hi band_nrmse
//           target_share target_nrmse true_gd_n0 estimated_gd_n0 <true class> <estimated class>
//           <bins> then frequency[bins], psd_true[bins], psd_estimate[bins], coherence[bins]
//           (its errors are the run line's)
//   (version 3, only when scored with comfort settings: evaluate score --comfort-vehicle) what
//   the report's comfort section reads (pipeline/comfort_eval.h, ComfortRun):
//   comfort-settings <fingerprint of the model file, the seats' vehicle file and the IRI spacing>
//   comfort <file name> <estimator> <seats n> then per seat: name, truth a_wz vdv_z mtvv_z a_v,
//           estimate a_wz vdv_z mtvv_z a_v; then IRI truth left right, estimate left right
//           (one a run, in the order of the run lines)
// Staleness: the reference fingerprint of each run must equal its reference file's (else an
// error, as for an estimate of another dataset). The score file is used if every estimate file in
// the folder is one it lists (name, size, modification time): the files it lists and the folder
// lacks were removed after scoring (--remove-estimates, --keep). Otherwise (a file it does not
// list, or one changed since) the estimates are scored. Without estimate files the score file is
// used, and one of another version is an error. Versions 1 (the errors without the consistency
// fields) and 2 (no road and comfort lines) are still read: a version-1 file's runs' consistency
// is then read from the estimate files where they are, and missing from the consistency table
// where they are not; road and comfort metrics of a version 1-2 file are computed from the
// estimate files, and an error if some are gone.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/comfort_eval.h"
#include "pipeline/evaluate.h"
#include "pipeline/road_report.h"
#include "reduced/reduced_model.h"

namespace ridesense::pipeline {

inline constexpr const char* kScoresFileName = "scores.tsv";
inline constexpr const char* kScoresFormat = "ridesense-scores";
/// Bump when evaluate_run() computes other numbers: older score files are then stale. Version 2
/// added the consistency fields, version 3 the road and comfort lines (versions 1 and 2 are still
/// read, see above).
inline constexpr int kScoresFormatVersion = 3;

/// One estimate file as it was scored.
struct ScoredFile {
  std::string name;           ///< file name inside the estimator folder
  std::uintmax_t size = 0;    ///< [bytes]
  std::int64_t mtime_ns = 0;  ///< modification time [ns since the epoch]
  bool operator==(const ScoredFile& o) const { return name == o.name && size == o.size && mtime_ns == o.mtime_ns; }
};

/// The scores of one estimator folder.
struct FolderScores {
  int version = kScoresFormatVersion;  ///< of the file read (score_folder: this one)
  std::vector<ScoredFile> files;  ///< sorted by name
  std::vector<EvaluatedRun> runs;  ///< in evaluate_estimates' order; path = <folder>/<file name>
  /// The runs of ISO 8608 roads scored as score_road_runs does (without the series kept: all of
  /// a RoadRunScore), in the runs' order; known from version 3 on.
  std::vector<RoadRunScore> roads;
  bool roads_known = false;
  /// ComfortRun of every run (evaluate_comfort; without series), when scored with comfort
  /// settings (their fingerprint, comfort_settings_fingerprint; "" = none).
  std::string comfort_settings;
  std::vector<ComfortRun> comfort;
};

/// What score_folder needs to keep the comfort metrics too (evaluate score --comfort-vehicle).
struct ComfortScoring {
  const reduced::ReducedModel* model = nullptr;
  /// seats, vehicle_name, gravity, iri_spacing as the report sets them; estimate_files,
  /// reference_dir and jobs are score_folder's.
  ComfortOptions options;
  std::string fingerprint;  ///< comfort_settings_fingerprint of the model and vehicle files
};

/// 16 hex digits identifying the comfort metrics' inputs other than the runs: the reduced model
/// file's and the seats' vehicle file's bytes and the IRI spacing [m]. Throws
/// std::invalid_argument naming a file it cannot read.
std::string comfort_settings_fingerprint(const std::string& model_path, const std::string& vehicle_path,
                                         double iri_spacing);

/// <folder>/scores.tsv
std::string scores_path(const std::string& estimator_folder);

/// The estimate files (*.h5) directly in `folder`, sorted by name, with size and time.
std::vector<ScoredFile> estimate_files_of(const std::string& folder);

/// Scores the estimate files of `folder` with evaluate_estimates (errors as it), reads each
/// filter run's consistency statistics (read_run_consistency; consistency_known set on every run),
/// scores the runs of ISO 8608 roads as score_road_runs, and with `comfort` evaluates their
/// comfort (evaluate_comfort against references.folder()).
FolderScores score_folder(const std::string& folder, ReferenceSet& references, const EvaluateOptions& options,
                          const ComfortScoring* comfort = nullptr);

/// The text of a score file of `scores` (the fingerprints from `references`).
std::string scores_text(const FolderScores& scores, ReferenceSet& references);

/// Parses the score file `path` of `folder`: the runs get their scenario from `references` and
/// path <folder>/<file>. Throws std::invalid_argument naming path:line for a malformed line, an id
/// without a reference (io::Hdf5Error), or (with `check_fingerprint`) a reference fingerprint that
/// differs from the reference file's. Returns nullopt if the version is not kScoresFormatVersion.
std::optional<FolderScores> read_scores(const std::string& path, const std::string& folder, ReferenceSet& references,
                                        bool check_fingerprint = true);

/// The score file of `folder` if it is current (see the top of this file: every estimate file
/// there is one it lists as it is) and of version 1 to 3; nullopt if there is none or it is stale.
/// Throws like read_scores, and std::invalid_argument if it is of another version and the folder
/// has no estimate files.
std::optional<FolderScores> current_scores(const std::string& folder, ReferenceSet& references,
                                           bool check_fingerprint = true);

/// The runs of one estimator folder: from its score file where it is current (see the top of this
/// file), else from its estimate files (score_folder).
FolderScores evaluate_estimator_folder(const std::string& folder, ReferenceSet& references, const EvaluateOptions& options);

/// The estimate files of `dir` in estimate_files_in's order, in groups: the files of each
/// sub-folder (`folder` = the sub-folder; a sub-folder with a score file and no estimate files
/// too, `files` empty) and each file directly in `dir` alone (`folder` = ""), sorted by path.
struct EstimateGroup {
  std::string folder;
  std::vector<std::string> files;
};
std::vector<EstimateGroup> estimate_groups(const std::string& dir);

/// The random-road scores of the estimator folder `folder` from its current score file (version
/// 3; the same values in the same order as score_road_runs over its estimate files), or nullopt
/// if they are to be scored from its estimate files (no score file, or a stale one, or one of
/// version 1-2 with every file it lists present). Throws std::invalid_argument if neither is
/// possible: a current score file without them whose estimate files are partly gone.
std::optional<std::vector<RoadRunScore>> stored_road_scores(const std::string& folder, ReferenceSet& references);

/// The comfort runs of the estimator folder `folder` from its current score file when it holds
/// them with the settings fingerprint `fingerprint` (the same values in the same order as
/// evaluate_comfort over its estimate files, without series), or nullopt if they are to be
/// computed from its estimate files. Throws std::invalid_argument as stored_road_scores.
std::optional<std::vector<ComfortRun>> stored_comfort(const std::string& folder, ReferenceSet& references,
                                                      const std::string& fingerprint);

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
