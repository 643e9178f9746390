#include "pipeline/run_scores.h"

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "io/config_loader.h"
#include "pipeline/parallel_for.h"

namespace ridesense::pipeline {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t tab = line.find('\t', start);
    out.push_back(line.substr(start, tab == std::string::npos ? std::string::npos : tab - start));
    if (tab == std::string::npos) return out;
    start = tab + 1;
  }
}

void append_number(double v, std::string* out) {
  char b[40];
  std::snprintf(b, sizeof b, "\t%.17g", v);
  *out += b;
}

/// The four groups of six numbers of a run, in the file's order.
std::array<MetricValues*, 4> value_groups(EvaluatedRun& r) {
  return {&r.errors.rmse, &r.errors.max_abs, &r.relative.rmse, &r.relative.max_abs};
}

/// A run line's fields: version 1 (no consistency), version 2 (six consistency fields after).
constexpr std::size_t kRunFieldsV1 = 6 + 4 * kMetricCount;
constexpr std::size_t kConsistencyFields = 6;
constexpr std::size_t kRunFieldsV2 = kRunFieldsV1 + kConsistencyFields;

/// The six consistency fields of a run line: K, m, mean NIS, m_s, mean NIS_s, mean NEES (integers
/// as integers, the means %.17g); all six empty without statistics, the last three each empty
/// where the file lacks that statistic.
void append_consistency(const std::optional<RunConsistency>& c, std::string* out) {
  if (!c) {
    *out += std::string(kConsistencyFields, '\t');
    return;
  }
  *out += "\t" + std::to_string(c->nis.updates) + "\t" + std::to_string(static_cast<long long>(c->nis.expected));
  append_number(c->nis.mean, out);
  if (c->sensor_nis) {
    *out += "\t" + std::to_string(static_cast<long long>(c->sensor_nis->expected));
    append_number(c->sensor_nis->mean, out);
  } else {
    *out += "\t\t";
  }
  if (c->nees)
    append_number(c->nees->mean, out);
  else
    *out += "\t";
}

/// The six consistency fields of a run line from f[k] on (append_consistency's layout); `bad`
/// makes the error naming the line.
template <class Bad>
std::optional<RunConsistency> parse_consistency(const std::vector<std::string>& f, std::size_t k, const Bad& bad) {
  bool all_empty = true;
  for (std::size_t j = k; j < k + kConsistencyFields; ++j) all_empty = all_empty && f[j].empty();
  if (all_empty) return std::nullopt;
  auto count = [&](std::size_t j, const char* what) {
    char* end = nullptr;
    errno = 0;
    const unsigned long long v = std::strtoull(f[j].c_str(), &end, 10);
    if (f[j].empty() || *end || errno || v == 0 || f[j][0] == '-')
      throw bad(std::string(what) + " '" + f[j] + "' is not a positive integer");
    return static_cast<std::size_t>(v);
  };
  auto mean = [&](std::size_t j, const char* what) {
    char* end = nullptr;
    const double v = std::strtod(f[j].c_str(), &end);
    if (f[j].empty() || *end || !(v >= 0)) throw bad(std::string(what) + " '" + f[j] + "' is not a mean >= 0");
    return v;
  };
  RunConsistency c;
  c.nis.updates = count(k, "updates K");
  c.nis.expected = static_cast<double>(count(k + 1, "measurement rows m"));
  c.nis.mean = mean(k + 2, "mean NIS");
  if (!f[k + 3].empty() || !f[k + 4].empty()) {
    const std::size_t ms = count(k + 3, "sensor rows m_s");
    if (static_cast<double>(ms) > c.nis.expected)
      throw bad("sensor rows m_s = " + f[k + 3] + ", expected 1 to " + f[k + 1]);
    c.sensor_nis = NormalisedErrorMean{c.nis.updates, static_cast<double>(ms), mean(k + 4, "mean NIS_s")};
  }
  if (!f[k + 5].empty()) c.nees = NormalisedErrorMean{c.nis.updates, kNeesExpected, mean(k + 5, "mean NEES")};
  return c;
}

/// The road numbers of a road line after its file and estimator, in the file's order.
std::array<double*, 9> road_numbers(RoadRunScore& r) {
  return {&r.contact_rmse, &r.contact_nrmse, &r.band_lo, &r.band_hi, &r.band_nrmse,
          &r.target_share, &r.target_nrmse, &r.true_gd_n0, &r.estimated_gd_n0};
}
constexpr std::size_t kRoadFixedFields = 3 + 9 + 2 + 1;  // kind, file, estimator; numbers; classes; bins

std::array<double*, 4> seat_numbers(SeatMetrics& m) { return {&m.a_wz, &m.vdv_z, &m.mtvv_z, &m.a_v}; }

/// A field of a line that must not hold the file's separators.
const std::string& plain_field(const std::string& text, const char* what) {
  if (text.empty() || text.find_first_of("\t\n\r") != std::string::npos)
    throw std::invalid_argument(std::string(what) + " '" + text + "' is empty or holds a tab or a line break: not kept in a score file");
  return text;
}

std::string file_bytes_or_throw(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot read the file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

std::string comfort_settings_fingerprint(const std::string& model_path, const std::string& vehicle_path,
                                         double iri_spacing) {
  char spacing[40];
  std::snprintf(spacing, sizeof spacing, "%.17g", iri_spacing);
  return io::config_hash("model " + io::config_hash(file_bytes_or_throw(model_path)) + "\nvehicle " +
                         io::config_hash(file_bytes_or_throw(vehicle_path)) + "\niri_spacing " + spacing + "\n");
}

std::string scores_path(const std::string& estimator_folder) {
  return (fs::path(estimator_folder) / kScoresFileName).string();
}

std::vector<ScoredFile> estimate_files_of(const std::string& folder) {
  std::vector<ScoredFile> files;
  for (const auto& e : fs::directory_iterator(folder)) {
    if (e.path().extension() != ".h5") continue;
    struct stat st {};
    if (::stat(e.path().c_str(), &st) != 0) continue;  // removed meanwhile
    if (!S_ISREG(st.st_mode)) continue;
    ScoredFile f;
    f.name = e.path().filename().string();
    f.size = static_cast<std::uintmax_t>(st.st_size);
    f.mtime_ns = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
    files.push_back(std::move(f));
  }
  std::sort(files.begin(), files.end(), [](const ScoredFile& a, const ScoredFile& b) { return a.name < b.name; });
  return files;
}

FolderScores score_folder(const std::string& folder, ReferenceSet& references, const EvaluateOptions& options,
                          const ComfortScoring* comfort) {
  FolderScores s;
  s.files = estimate_files_of(folder);
  std::vector<std::string> paths;
  for (const auto& f : s.files) paths.push_back((fs::path(folder) / f.name).string());
  // In chunks of files, each scored against a reference set of its own released after it: the
  // truth of a few runs is held at a time (0.6 MB a 5 s run, 2.6 MB a 20 s one), not that of the
  // whole folder. The same runs in the same order; the error thrown is the first bad file's.
  const std::size_t chunk = 4 * static_cast<std::size_t>(std::max(options.jobs, 1));
  for (std::size_t first = 0; first < paths.size(); first += chunk) {
    ReferenceSet chunk_refs(references.folder());
    const std::vector<std::string> part(paths.begin() + static_cast<std::ptrdiff_t>(first),
                                        paths.begin() + static_cast<std::ptrdiff_t>(std::min(paths.size(), first + chunk)));
    std::vector<EvaluatedRun> runs = evaluate_estimates(part, chunk_refs, options);
    // The filter's consistency statistics, kept in the score file (the report's consistency
    // table); the innovations are the filter's, so a smoothed run has none of its own.
    parallel_for_each(runs.size(), options.jobs, [&](std::size_t k) {
      EvaluatedRun& r = runs[k];
      if (r.smoother.empty()) r.consistency = read_run_consistency(r.path);
      r.consistency_known = true;
    });
    // The random-road section's scores of the runs of ISO 8608 roads (their files read again).
    std::vector<std::string> road_files;
    for (const EvaluatedRun& r : runs)
      if (r.smoother.empty() && r.scenario.road == vehicle::RoadKind::kIso8608) road_files.push_back(r.path);
    if (!road_files.empty())
      for (RoadRunScore& r : score_road_runs(road_files, chunk_refs, options)) s.roads.push_back(std::move(r));
    for (EvaluatedRun& r : runs) s.runs.push_back(std::move(r));
  }
  s.roads_known = true;
  if (comfort) {
    if (!comfort->model) throw std::logic_error("score_folder: comfort scoring without a model");
    ComfortOptions c = comfort->options;
    c.estimate_files = paths;
    c.reference_dir = references.folder();
    c.jobs = options.jobs;
    c.keep_series = false;
    s.comfort = evaluate_comfort(*comfort->model, c);
    s.comfort_settings = plain_field(comfort->fingerprint, "comfort settings fingerprint");
    if (s.comfort.size() != s.runs.size())
      throw std::logic_error(folder + ": " + std::to_string(s.comfort.size()) + " comfort runs for " +
                             std::to_string(s.runs.size()) + " runs");
  }
  return s;
}

bool is_estimator_folder(const std::string& folder) {
  return fs::is_directory(folder) && (fs::exists(scores_path(folder)) || !estimate_files_of(folder).empty());
}

std::optional<FolderScores> current_scores(const std::string& folder, ReferenceSet& references,
                                           bool check_fingerprint) {
  const std::string path = scores_path(folder);
  if (!fs::exists(path)) return std::nullopt;
  const std::vector<ScoredFile> present = estimate_files_of(folder);
  std::optional<FolderScores> scored = read_scores(path, folder, references, check_fingerprint);
  if (!scored) {
    if (present.empty())
      throw std::invalid_argument(path + ": a score file of another version (this evaluate writes " +
                                  std::to_string(kScoresFormatVersion) + ") and no estimate files to score again; "
                                  "re-run the sweep's job");
    return std::nullopt;  // of another version: the estimates count
  }
  // Every estimate file there must be one scored, as it was scored; the others were removed.
  const auto by_name = [](const ScoredFile& a, const ScoredFile& b) { return a.name < b.name; };
  for (const ScoredFile& f : present) {
    const auto it = std::lower_bound(scored->files.begin(), scored->files.end(), f, by_name);
    if (it == scored->files.end() || !(*it == f))
      return std::nullopt;  // stale: the estimates count
  }
  return scored;
}

FolderScores evaluate_estimator_folder(const std::string& folder, ReferenceSet& references, const EvaluateOptions& options) {
  if (std::optional<FolderScores> scored = current_scores(folder, references, options.check_fingerprint))
    return std::move(*scored);
  return score_folder(folder, references, options);
}

namespace {

/// The paths of the estimate files of `folder` (sorted).
std::vector<std::string> present_paths(const std::string& folder) {
  std::vector<std::string> paths;
  for (const ScoredFile& f : estimate_files_of(folder)) paths.push_back((fs::path(folder) / f.name).string());
  return paths;
}

/// Throws the error for metrics that the current score file `scored` of `folder` lacks (`what`)
/// while some of the files it lists are gone (`present` are there), saying what to re-run (`how`).
void require_all_present(const std::optional<FolderScores>& scored, const std::string& folder, std::size_t present,
                         const std::string& what, const std::string& how) {
  if (!scored || scored->files.size() <= present) return;
  throw std::invalid_argument(scores_path(folder) + ": " + std::to_string(scored->files.size() - present) + " of the " +
                              std::to_string(scored->files.size()) + " estimate files it lists are gone and it holds no " +
                              what + " (version " + std::to_string(scored->version) + "): " + how);
}

}  // namespace

std::vector<EstimateGroup> estimate_groups(const std::string& dir) {
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(dir)) entries.push_back(e.path());
  std::sort(entries.begin(), entries.end());
  std::vector<EstimateGroup> groups;
  for (const auto& p : entries) {
    if (fs::is_directory(p)) {
      EstimateGroup g{p.string(), present_paths(p.string())};
      if (!g.files.empty() || fs::exists(scores_path(g.folder))) groups.push_back(std::move(g));
    } else if (p.extension() == ".h5") {
      groups.push_back(EstimateGroup{"", {p.string()}});
    }
  }
  return groups;
}

std::optional<std::vector<RoadRunScore>> stored_road_scores(const std::string& folder, ReferenceSet& references) {
  std::optional<FolderScores> scored = current_scores(folder, references);
  if (scored && scored->roads_known) return std::move(scored->roads);
  require_all_present(scored, folder, estimate_files_of(folder).size(), "road metrics",
                      "re-run ekf-run on the folder's reference runs, then evaluate score");
  return std::nullopt;
}

std::optional<std::vector<ComfortRun>> stored_comfort(const std::string& folder, ReferenceSet& references,
                                                      const std::string& fingerprint) {
  std::optional<FolderScores> scored = current_scores(folder, references);
  if (scored && !fingerprint.empty() && scored->comfort_settings == fingerprint) return std::move(scored->comfort);
  require_all_present(scored, folder, estimate_files_of(folder).size(),
                      scored && !scored->comfort_settings.empty()
                          ? "comfort metrics of this model, seats' vehicle file and IRI spacing (its comfort-settings " +
                                scored->comfort_settings + ", these are " + fingerprint + ")"
                          : std::string("comfort metrics"),
                      "re-run ekf-run on the folder's reference runs, then evaluate score --comfort-vehicle <file> "
                      "--model <file>");
  return std::nullopt;
}

std::vector<EvaluatedRun> evaluate_estimates_or_scores(const std::vector<std::string>& inputs, ReferenceSet& references,
                                                       const EvaluateOptions& options) {
  std::vector<EvaluatedRun> runs;
  std::vector<std::string> files;  // consecutive estimate files, evaluated together
  auto flush = [&]() {
    if (files.empty()) return;
    for (auto& r : evaluate_estimates(files, references, options)) runs.push_back(std::move(r));
    files.clear();
  };
  auto folder_runs = [&](const std::string& folder) {
    flush();
    for (auto& r : evaluate_estimator_folder(folder, references, options).runs) runs.push_back(std::move(r));
  };
  for (const auto& input : inputs) {
    if (!fs::is_directory(input)) {
      for (auto& f : estimate_files_in(input)) files.push_back(std::move(f));  // a file, or the error
      continue;
    }
    std::vector<fs::path> entries;
    for (const auto& e : fs::directory_iterator(input)) entries.push_back(e.path());
    std::sort(entries.begin(), entries.end());
    // A folder with a score file is an estimator folder (its estimate files scored with it); its
    // sub-folders, if any, follow.
    const bool scored_here = fs::exists(scores_path(input));
    if (scored_here) folder_runs(input);
    bool any = scored_here;
    for (const auto& p : entries) {
      if (fs::is_directory(p)) {
        const std::size_t before = runs.size() + files.size();
        if (is_estimator_folder(p.string())) folder_runs(p.string());
        any = any || runs.size() + files.size() > before || fs::exists(scores_path(p.string()));
      } else if (p.extension() == ".h5" && !scored_here) {
        files.push_back(p.string());
        any = true;
      }
    }
    if (!any) throw std::invalid_argument(input + ": no estimate files (*.h5)");
  }
  flush();
  return runs;
}

std::string scores_text(const FolderScores& scores, ReferenceSet& references) {
  std::string out = "# per-run errors of the estimate files of this folder (evaluate score; docs/evaluate.md)\n";
  out += std::string("format\t") + kScoresFormat + "\nversion\t" + std::to_string(kScoresFormatVersion) + "\n";
  for (const auto& f : scores.files)
    out += "file\t" + f.name + "\t" + std::to_string(f.size) + "\t" + std::to_string(f.mtime_ns) + "\n";
  for (EvaluatedRun r : scores.runs) {
    out += "run\t" + fs::path(r.path).filename().string() + "\t" + r.id + "\t" + r.estimator + "\t" + r.smoother + "\t" +
           references.header(r.id).fingerprint;
    for (const MetricValues* g : value_groups(r))
      for (double v : *g) append_number(v, &out);
    if (!r.consistency_known)
      throw std::logic_error(r.path + ": a run without its consistency statistics in a score file (score_folder sets them)");
    append_consistency(r.consistency, &out);
    out += "\n";
  }
  if (!scores.roads_known) throw std::logic_error("scores_text: road scores not known (score_folder sets them)");
  for (RoadRunScore r : scores.roads) {
    out += "road\t" + fs::path(r.path).filename().string() + "\t" + r.estimator;
    for (double* v : road_numbers(r)) append_number(*v, &out);
    out += std::string("\t") + r.true_class + "\t" + r.estimated_class + "\t" + std::to_string(r.frequency.size());
    if (r.psd_true.size() != r.frequency.size() || r.psd_estimate.size() != r.frequency.size() ||
        r.coherence.size() != r.frequency.size())
      throw std::logic_error(r.path + ": road spectra of different lengths");
    for (const std::vector<double>* series : {&r.frequency, &r.psd_true, &r.psd_estimate, &r.coherence})
      for (double v : *series) append_number(v, &out);
    out += "\n";
  }
  if (!scores.comfort_settings.empty()) {
    out += "comfort-settings\t" + scores.comfort_settings + "\n";
    for (ComfortRun r : scores.comfort) {
      if (!r.has_truth || r.truth.size() != r.seats.size() || r.estimate.size() != r.seats.size())
        throw std::logic_error(r.path + ": a comfort run without its truth in a score file");
      out += "comfort\t" + fs::path(r.path).filename().string() + "\t" + r.estimator + "\t" +
             std::to_string(r.seats.size());
      for (std::size_t k = 0; k < r.seats.size(); ++k) {
        out += "\t" + plain_field(r.seats[k], "seat name");
        for (double* v : seat_numbers(r.truth[k])) append_number(*v, &out);
        for (double* v : seat_numbers(r.estimate[k])) append_number(*v, &out);
      }
      for (double v : {r.iri_truth[0], r.iri_truth[1], r.iri_estimate[0], r.iri_estimate[1]}) append_number(v, &out);
      out += "\n";
    }
  }
  return out;
}

std::optional<FolderScores> read_scores(const std::string& path, const std::string& folder, ReferenceSet& references,
                                        bool check_fingerprint) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot read the score file");
  FolderScores s;
  std::string line;
  int n = 0;
  bool format_seen = false, version_seen = false;
  int version = 0;
  auto bad = [&](const std::string& why) {
    return std::invalid_argument(path + ":" + std::to_string(n) + ": " + why +
                                 " (a score file of evaluate score: delete it and re-run the sweep's job)");
  };
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> f = split_tabs(line);
    if (f[0] == "format") {
      if (f.size() != 2 || f[1] != kScoresFormat) throw bad("expected 'format<TAB>" + std::string(kScoresFormat) + "'");
      format_seen = true;
    } else if (!format_seen) {
      throw bad("expected the format line first");
    } else if (f[0] == "version") {
      if (f.size() != 2) throw bad("expected 'version<TAB><n>'");
      version_seen = true;
      if (f[1] == "1")
        version = 1;  // the errors only (still read: their numbers are those of version 3)
      else if (f[1] == "2")
        version = 2;  // no road and comfort lines
      else if (f[1] == std::to_string(kScoresFormatVersion))
        version = kScoresFormatVersion;
      else
        return std::nullopt;
      s.version = version;
      s.roads_known = version >= 3;
    } else if (!version_seen) {
      throw bad("expected the version line second");
    } else if (f[0] == "file") {
      if (f.size() != 4) throw bad("expected 'file<TAB><name><TAB><size><TAB><mtime>'");
      ScoredFile sf;
      sf.name = f[1];
      char* end = nullptr;
      errno = 0;
      sf.size = std::strtoumax(f[2].c_str(), &end, 10);
      if (f[2].empty() || *end || errno) throw bad("size '" + f[2] + "' is not a byte count");
      sf.mtime_ns = std::strtoll(f[3].c_str(), &end, 10);
      if (f[3].empty() || *end || errno) throw bad("time '" + f[3] + "' is not an integer");
      s.files.push_back(std::move(sf));
    } else if (f[0] == "run") {
      const std::size_t fields = version == 1 ? kRunFieldsV1 : kRunFieldsV2;
      if (f.size() != fields)
        throw bad(std::to_string(f.size()) + " fields, a run line of version " + std::to_string(version) + " has " +
                  std::to_string(fields));
      const ReferenceSet::Header& ref = references.header(f[2]);
      if (check_fingerprint && f[5] != ref.fingerprint)
        throw bad("scored against a reference with fingerprint '" + f[5] + "', but " + ref.path + " has '" +
                  ref.fingerprint + "', another dataset");
      EvaluatedRun r;
      r.path = (fs::path(folder) / f[1]).string();
      r.id = f[2];
      r.estimator = f[3];
      r.smoother = f[4];
      r.scenario = ref.scenario;
      std::size_t k = 6;
      for (MetricValues* g : value_groups(r))
        for (double& v : *g) {
          char* end = nullptr;
          v = std::strtod(f[k].c_str(), &end);
          if (f[k].empty() || *end) throw bad("'" + f[k] + "' is not a number");
          ++k;
        }
      if (version >= 2) {
        r.consistency_known = true;
        r.consistency = parse_consistency(f, k, bad);
        if (r.consistency && !r.smoother.empty()) throw bad("consistency statistics on a smoothed run");
      }
      s.runs.push_back(std::move(r));
    } else if (version >= 3 && (f[0] == "road" || f[0] == "comfort")) {
      if (f.size() < 4) throw bad("a " + f[0] + " line of " + std::to_string(f.size()) + " fields");
      const EvaluatedRun* run = nullptr;  // the run line of this file and estimator
      for (const EvaluatedRun& r : s.runs)
        if (fs::path(r.path).filename() == f[1] && r.estimator == f[2]) run = &r;
      if (!run) throw bad("no run line of file '" + f[1] + "' and estimator '" + f[2] + "' before it");
      auto number = [&](std::size_t j) {
        char* end = nullptr;
        const double v = std::strtod(f[j].c_str(), &end);
        if (f[j].empty() || *end) throw bad("'" + f[j] + "' is not a number");
        return v;
      };
      auto count = [&](std::size_t j, const char* what) {
        char* end = nullptr;
        errno = 0;
        const unsigned long long v = std::strtoull(f[j].c_str(), &end, 10);
        if (f[j].empty() || *end || errno || f[j][0] == '-' || v > 1000000)
          throw bad(std::string(what) + " '" + f[j] + "' is not a count");
        return static_cast<std::size_t>(v);
      };
      if (f[0] == "road") {
        if (f.size() < kRoadFixedFields) throw bad("a road line of " + std::to_string(f.size()) + " fields");
        RoadRunScore r;
        r.id = run->id;
        r.estimator = run->estimator;
        r.path = run->path;
        r.scenario = run->scenario;
        r.errors = run->errors;
        std::size_t k = 3;
        for (double* v : road_numbers(r)) *v = number(k++);
        for (char* c : {&r.true_class, &r.estimated_class}) {
          if (f[k].size() != 1) throw bad("class '" + f[k] + "' is not one letter");
          *c = f[k++][0];
        }
        const std::size_t bins = count(k++, "bins");
        if (f.size() != kRoadFixedFields + 4 * bins)
          throw bad(std::to_string(f.size()) + " fields, a road line of " + std::to_string(bins) + " bins has " +
                    std::to_string(kRoadFixedFields + 4 * bins));
        for (std::vector<double>* series : {&r.frequency, &r.psd_true, &r.psd_estimate, &r.coherence}) {
          series->resize(bins);
          for (double& v : *series) v = number(k++);
        }
        s.roads.push_back(std::move(r));
      } else {
        if (s.comfort_settings.empty()) throw bad("a comfort line before the comfort-settings line");
        const std::size_t seats = count(3, "seats");
        const std::size_t fields = 4 + 9 * seats + 4;
        if (seats == 0 || f.size() != fields)
          throw bad(std::to_string(f.size()) + " fields, a comfort line of " + f[3] + " seats has " +
                    std::to_string(fields) + " (at least one seat)");
        ComfortRun r;
        r.id = run->id;
        r.estimator = run->estimator;
        r.path = run->path;
        r.scenario = run->scenario;
        r.has_truth = true;
        std::size_t k = 4;
        for (std::size_t j = 0; j < seats; ++j) {
          if (f[k].empty()) throw bad("an empty seat name");
          r.seats.push_back(f[k++]);
          SeatMetrics t, e;
          for (double* v : seat_numbers(t)) *v = number(k++);
          for (double* v : seat_numbers(e)) *v = number(k++);
          r.truth.push_back(t);
          r.estimate.push_back(e);
        }
        for (double* v : {&r.iri_truth[0], &r.iri_truth[1], &r.iri_estimate[0], &r.iri_estimate[1]}) *v = number(k++);
        s.comfort.push_back(std::move(r));
      }
    } else if (version >= 3 && f[0] == "comfort-settings") {
      if (f.size() != 2 || f[1].empty()) throw bad("expected 'comfort-settings<TAB><fingerprint>'");
      if (!s.comfort_settings.empty()) throw bad("a second comfort-settings line");
      s.comfort_settings = f[1];
    } else {
      throw bad("unknown line kind '" + f[0] + "'");
    }
  }
  if (!version_seen) throw bad("no format and version lines");
  if (!s.comfort_settings.empty() && s.comfort.size() != s.runs.size())
    throw bad(std::to_string(s.comfort.size()) + " comfort lines for " + std::to_string(s.runs.size()) +
              " runs (one a run)");
  return s;
}

std::size_t scored_file_count(const std::string& folder) {
  std::ifstream in(scores_path(folder));
  std::size_t count = 0;
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("file\t", 0) == 0) ++count;
  return count;
}

std::vector<EvaluatedRun> evaluate_estimator_folders(const std::string& dir, ReferenceSet& references, int jobs) {
  EvaluateOptions eo;
  eo.jobs = jobs;
  return evaluate_estimates_or_scores({dir}, references, eo);
}

}  // namespace ridesense::pipeline
