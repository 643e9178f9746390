// evaluate: RMSE of estimate files against their reference runs, grouped and aggregated (paper
// section 5); `report` builds every table of the paper from a results folder, ours beside theirs.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstdlib>
#include <iostream>
#include <optional>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <CLI/CLI.hpp>

#include "cli_common.h"
#include "fileio/config_error.h"
#include "fileio/hdf5_file.h"
#include "fileio/text_file.h"
#include "io/config_loader.h"
#include "io/reduced_model_file.h"
#include "pipeline/comfort_eval.h"
#include "pipeline/evaluate.h"
#include "pipeline/parallel_for.h"
#include "pipeline/report.h"
#include "pipeline/run_scores.h"
#include "pipeline/tables.h"

namespace {

/// `evaluate report` reads thousands of estimate files of 1-2 MB each, one after the other. With
/// glibc's defaults each of their tables is an mmap of its own, returned to the kernel when freed,
/// so every file faults its pages in afresh and has them zeroed: that was over half of the
/// report's time. Kept in the heap (no mmap below 256 MiB, no trimming below 1 GiB), the freed
/// memory of one file serves the next: 2-3x faster (docs/evaluate.md, "Speed").
void reuse_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ridesense;
  reuse_freed_memory();
  CLI::App app{
      "evaluate: errors of the estimator (ekf-run) and of the open-loop reduced model (fitmodel "
      "openloop) against the reference runs (mbsim generate), as in ISA Transactions 172 (2026) "
      "83-104, section 5. Per run: RMSE of pitch, roll, suspension deflection, contact-point "
      "height and loaded radius (the last three: mean of the four corners' RMSE); per group of "
      "runs: mean, sample std and max."};
  app.require_subcommand(1);

  pipeline::ReportOptions report;
  std::string out_dir = "results";
  auto* rep = app.add_subcommand(
      "report",
      "every table of the paper (6, 8-16 and the tuning sensitivity), the consistency table (NIS, NEES), "
      "Tables 12-13 over the perturbed sets beyond the paper's 5, Tables 10-11 on the tangential-force "
      "reference, and Tables 10-16 of the paper-faithful estimator (<results>/paper_estimator) from a "
      "results folder laid out as scripts/reproduce.sh and the sweep scripts write it (docs/evaluate.md); writes "
      "<out>/report.md, <out>/report.json (keyed like the paper's tables.yaml, with a timing "
      "block), <out>/tables/*.csv and <out>/runs/*.csv, and prints report.md");
  rep->add_option("--results", report.results_dir, "results folder to read")->capture_default_str();
  rep->add_option("--reference", report.reference_dir, "folder of reference files")->capture_default_str();
  auto* tangential = rep->add_option("--tangential-reference", report.tangential_reference_dir,
                                     "folder of the reference files with tangential tyre forces, for Tables 10-11 of "
                                     "<results>/tangential/baseline and <results>/paper_estimator/tangential/baseline "
                                     "(the default missing: those tables are not run; a folder named here must exist)")
                         ->capture_default_str();
  rep->add_option("--model", report.model_path,
                  "reduced model, for the comfort section (accelerations of the estimated states)")
      ->capture_default_str();
  rep->add_option("--random-reference", report.random_reference_dir,
                  "folder of the random-road reference files (scenarios/random.yaml), for the random-road "
                  "section from <results>/random (either missing: the section is not run)")
      ->capture_default_str();
  rep->add_option("--paper", report.paper_path, "the paper's numbers")->capture_default_str();
  rep->add_option("--timing", report.timing_path, "file of '<stage> <seconds>' lines for the timing block");
  rep->add_option("-o,--out", out_dir, "where to write the report")->capture_default_str();
  report.jobs = pipeline::default_jobs();
  rep->add_option("-j,--jobs", report.jobs,
                  "files read and scored in parallel (threads; default: the machine's cores); the report is the "
                  "same for every value, but for its own time in the timing block")
      ->capture_default_str()
      ->check(apps::at_least(1));

  std::vector<std::string> estimates;
  std::string reference_dir = "data/reference", group_by = "symmetry", csv_path, runs_csv_path;
  bool relative = false, no_fingerprint = false;
  auto* tab = app.add_subcommand(
      "table",
      "one table from any estimate files or folders (a folder of <estimator>/ sub-folders is "
      "read whole), grouped by a scenario field; prints Markdown");
  tab->add_option("estimates", estimates, "estimate files or folders (ekf-run output)")->required();
  tab->add_option("--reference", reference_dir, "folder of reference files")->capture_default_str();
  tab->add_option("--group-by", group_by,
                  "symmetry, side, shape, speed, height, length, road, class, estimator or all")
      ->capture_default_str();
  tab->add_flag("--relative", relative,
                "RMSE of each signal minus its steady-state value (mean over the flat lead-in before "
                "the obstacle), estimate and truth separately (Tables 12-13)");
  tab->add_flag("--no-fingerprint-check", no_fingerprint,
                "score estimates even if they were made from another version of the reference file");
  tab->add_option("--csv", csv_path, "also write the group table as CSV here");
  tab->add_option("--runs-csv", runs_csv_path, "also write the per-run errors as CSV here");

  // evaluate score (issue 16, docs/evaluate.md "Score files").
  std::vector<std::string> score_folders;
  std::string score_reference = "data/reference";
  bool remove_estimates = false;
  int score_jobs = pipeline::default_jobs();
  auto* sco = app.add_subcommand(
      "score",
      "the per-run errors `evaluate report` takes from a sweep folder (RMSE and max |error|, absolute and "
      "relative to the steady state), computed as the report does, into <estimator folder>/scores.tsv; the "
      "report then reads that file instead of the estimate files, with the same result (docs/evaluate.md, "
      "\"Score files\"). The sweep scripts' --scores-only runs this in each job");
  sco->add_option("folders", score_folders,
                  "estimator folders (holding the *.h5 estimate files) or folders of <estimator>/ sub-folders "
                  "(each scored); a folder without estimate files whose scores.tsv lists files keeps it")
      ->required();
  sco->add_option("--reference", score_reference, "folder of the reference files the estimates were made from")
      ->capture_default_str();
  sco->add_flag("--remove-estimates", remove_estimates,
                "delete the estimate files scored once their score file is written (sweeps: keep the scores only)");
  std::string score_comfort_vehicle, score_model = "models/reduced.yaml";
  std::vector<std::string> score_keep;
  sco->add_option("--comfort-vehicle", score_comfort_vehicle,
                  "also keep each run's comfort metrics and IRI at the seats of this vehicle file, as the report's "
                  "comfort section computes them (its --comfort-vehicle for results/baseline, "
                  "--comfort-random-vehicle for results/random), so that it needs no estimate file either");
  sco->add_option("--model", score_model, "the reduced model of the comfort metrics (with --comfort-vehicle)")
      ->capture_default_str();
  sco->add_option("--keep", score_keep,
                  "with --remove-estimates: the estimate files of these scenario ids stay (e.g. those the figures "
                  "plot); comma-separated or repeated, each must be in every folder scored")
      ->delimiter(',');
  sco->add_option("-j,--jobs", score_jobs, "files read and scored in parallel (threads; default: the machine's cores)")
      ->capture_default_str()
      ->check(apps::at_least(1));

  // evaluate comfort (issue 15, docs/comfort.md).
  std::vector<std::string> comfort_estimates;
  std::string comfort_reference = "data/reference", comfort_vehicle = "configs/vehicle.yaml";
  std::string comfort_model = "models/reduced.yaml", comfort_group = "symmetry", comfort_csv, comfort_runs_csv;
  std::string iri_classes;
  double comfort_speed = 0.0;
  bool estimates_only = false;
  auto* com = app.add_subcommand(
      "comfort",
      "ISO 2631-1 comfort at the vehicle file's seat points (vertical a_w, VDV, MTVV, the point "
      "vibration total value) and the IRI of the left and right tracks, from the truth of the "
      "reference runs and from the estimates (chassis states, accelerations from the reduced model), "
      "with the estimates' relative errors (docs/comfort.md); prints Markdown");
  com->add_option("estimates", comfort_estimates, "estimate files or folders (ekf-run output)")->required();
  com->add_option("--reference", comfort_reference, "folder of reference files")->capture_default_str();
  com->add_flag("--estimates-only", estimates_only,
                "no reference (estimates of a car's log): the estimates' metrics alone");
  com->add_option("--vehicle", comfort_vehicle, "vehicle file with the seats")->capture_default_str();
  com->add_option("--model", comfort_model, "reduced model (accelerations of the estimated states)")
      ->capture_default_str();
  com->add_option("--speed", comfort_speed, "[m/s] the speed for the IRI with --estimates-only (0: no IRI)")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            char* end = nullptr;
            const double v = std::strtod(text.c_str(), &end);
            if (end == text.c_str() || *end != '\0') return {};  // not a number: CLI11's conversion says so
            if (std::isfinite(v) && v >= 0.0) return {};
            return "must be a finite speed >= 0 m/s (got " + text + ")";
          },
          "SPEED >= 0"));
  com->add_option("--group-by", comfort_group, "symmetry, class or all")->capture_default_str()
      ->check(CLI::IsMember({"symmetry", "class", "all"}));
  com->add_option("--iri-classes", iri_classes, "count the IRI only on these ISO 8608 classes, e.g. BCD");
  com->add_option("--csv", comfort_csv, "also write the group table as CSV here");
  com->add_option("--runs-csv", comfort_runs_csv, "also write the per-run table as CSV here");
  std::string series_dir;
  com->add_option("--series-dir", series_dir,
                  "also write each run's driver-seat vertical series (f_z, Wk-weighted a_w, running "
                  "r.m.s.; truth and estimate) as <dir>/<id>.<estimator>.csv (scripts/plot_comfort.py)");

  if (const int status = apps::parse_command_line(app, "evaluate", argc, argv); status >= 0) return status;
  const auto command = [&]() -> int {
    if (*com) {
      const io::LoadedVehicle vehicle = io::load_vehicle(comfort_vehicle);
      const io::ReducedModelFile model_file = io::read_reduced_model_file(comfort_model);
      const reduced::ReducedModel model(model_file.parameters);
      pipeline::ComfortOptions o;
      for (const auto& e : comfort_estimates) {
        const auto more = pipeline::estimate_files_in(e);
        o.estimate_files.insert(o.estimate_files.end(), more.begin(), more.end());
      }
      o.reference_dir = estimates_only ? "" : comfort_reference;
      o.seats = vehicle.parameters.seats;
      if (o.seats.empty())
        throw std::invalid_argument(comfort_vehicle + ": the vehicle file has no seats (add a `seats:` list, docs/configs.md)");
      o.vehicle_name = vehicle.parameters.name;
      o.gravity = vehicle.parameters.gravity;
      o.speed = comfort_speed;
      o.keep_series = !series_dir.empty();
      if (o.keep_series) io::ensure_writable_folder(series_dir, "--series-dir");
      const std::vector<pipeline::ComfortRun> runs = pipeline::evaluate_comfort(model, o);
      for (const pipeline::ComfortRun& r : runs)
        if (o.keep_series) io::write_file_atomically(series_dir + "/" + r.id + "." + r.estimator + ".csv", pipeline::comfort_series_csv(r));
      const evaluation::Table runs_table = pipeline::comfort_run_table(runs);
      std::cout << "Comfort: " << runs.size() << " estimator runs, seats";
      for (const auto& seat : o.seats) std::cout << " " << seat.name;
      std::cout << "\n\n";
      if (!estimates_only) {
        const evaluation::Table groups = pipeline::comfort_group_table(runs, comfort_group, iri_classes);
        std::cout << "## " << groups.title() << "\n\n" << groups.markdown() << "\n## " << runs_table.title()
                  << "\n\n" << runs_table.markdown();
        if (!comfort_csv.empty()) io::write_file_atomically(comfort_csv, groups.csv());
      } else {
        std::cout << runs_table.markdown();
      }
      if (!comfort_runs_csv.empty()) io::write_file_atomically(comfort_runs_csv, runs_table.csv());
      return 0;
    }
    if (*sco) {
      pipeline::ReferenceSet refs(score_reference);
      std::vector<std::string> folders;  // the estimator folders, all found before any is written
      for (const auto& f : score_folders) {
        if (!std::filesystem::is_directory(f))
          throw std::invalid_argument(f + ": no such folder (expected an estimator folder or a folder of them)");
        if (pipeline::is_estimator_folder(f)) {
          folders.push_back(f);
          continue;
        }
        std::vector<std::string> subs;
        for (const auto& e : std::filesystem::directory_iterator(f))
          if (e.is_directory()) subs.push_back(e.path().string());
        std::sort(subs.begin(), subs.end());
        if (subs.empty())
          throw std::invalid_argument(f + ": no estimate files (*.h5) and no estimator folders in it");
        for (const auto& sub : subs)
          for (const auto& e : std::filesystem::directory_iterator(sub))
            if (e.is_directory())
              throw std::invalid_argument(sub + " holds folders (expected estimator folders of *.h5 files in " + f +
                                          "; give each folder of them, e.g. " + sub + ")");
        folders.insert(folders.end(), subs.begin(), subs.end());
      }
      if (!score_keep.empty() && !remove_estimates)
        throw std::invalid_argument("--keep: only with --remove-estimates (without it every estimate file stays)");
      // The comfort settings, read before any folder is scored.
      std::optional<reduced::ReducedModel> comfort_model_of_score;
      pipeline::ComfortScoring comfort_scoring;
      if (!score_comfort_vehicle.empty()) {
        const io::LoadedVehicle vehicle = io::load_vehicle(score_comfort_vehicle);
        if (vehicle.parameters.seats.empty())
          throw std::invalid_argument("--comfort-vehicle: " + score_comfort_vehicle +
                                      ": the vehicle file has no seats (add a `seats:` list, docs/configs.md)");
        comfort_model_of_score.emplace(io::read_reduced_model_file(score_model).parameters);
        comfort_scoring.model = &*comfort_model_of_score;
        comfort_scoring.options.seats = vehicle.parameters.seats;
        comfort_scoring.options.vehicle_name = vehicle.parameters.name;
        comfort_scoring.options.gravity = vehicle.parameters.gravity;
        comfort_scoring.fingerprint = pipeline::comfort_settings_fingerprint(score_model, score_comfort_vehicle,
                                                                            comfort_scoring.options.iri_spacing);
      }
      // Every kept id must name an estimate file of every folder (a typo keeps nothing).
      for (const auto& id : score_keep)
        for (const auto& folder : folders)
          if (!std::filesystem::exists(std::filesystem::path(folder) / (id + ".h5")) &&
              pipeline::scored_file_count(folder) == 0)
            throw std::invalid_argument("--keep: " + id + ": no estimate file " + id + ".h5 in " + folder);
      for (const auto& folder : folders) {
        const std::string path = pipeline::scores_path(folder);
        const std::size_t present = pipeline::estimate_files_of(folder).size();
        // Estimates removed after scoring (all or all but the kept ones): the score file stays, and
        // is the only record of the removed runs; it is scored again only with every file there.
        const std::size_t listed = pipeline::scored_file_count(folder);
        if (listed > present) {
          const auto current = pipeline::current_scores(folder, refs);
          if (present == 0 || current) {
            if (current && !comfort_scoring.fingerprint.empty() &&
                current->comfort_settings != comfort_scoring.fingerprint)
              throw std::invalid_argument(path + ": " + std::to_string(listed - present) + " of the " +
                                          std::to_string(listed) + " estimate files it lists are gone and it holds no "
                                          "comfort metrics of these settings; re-run ekf-run on the folder first");
            std::cout << "evaluate: " << folder << ": " << listed - present << " of the " << listed
                      << " estimate files it lists are gone; kept " << path << "\n";
            continue;
          }
        }
        pipeline::EvaluateOptions eo;
        eo.jobs = score_jobs;
        const pipeline::FolderScores scores =
            pipeline::score_folder(folder, refs, eo, comfort_scoring.model ? &comfort_scoring : nullptr);
        for (const auto& id : score_keep)
          if (std::none_of(scores.files.begin(), scores.files.end(),
                           [&](const pipeline::ScoredFile& f) { return f.name == id + ".h5"; }))
            throw std::invalid_argument("--keep: " + id + ": no estimate file " + id + ".h5 in " + folder);
        io::write_file_atomically(path, pipeline::scores_text(scores, refs), "score file");
        std::size_t removed = 0;
        if (remove_estimates)
          for (const auto& f : scores.files)
            if (std::find(score_keep.begin(), score_keep.end(), std::filesystem::path(f.name).stem().string()) ==
                score_keep.end())
              removed += std::filesystem::remove(std::filesystem::path(folder) / f.name);
        std::cout << "evaluate: " << folder << ": " << scores.files.size() << " estimate files (" << scores.runs.size()
                  << " runs) scored into " << path;
        if (remove_estimates && removed == scores.files.size()) std::cout << ", the estimates removed";
        if (remove_estimates && removed < scores.files.size())
          std::cout << ", " << removed << " estimate files removed, " << scores.files.size() - removed << " kept (--keep)";
        std::cout << "\n";
      }
      return 0;
    }
    if (*rep) {
      // The output folder first (a file in the way, a read-only folder fail here, exit 1), then
      // the results; the progress lines go to stdout, so that an error is the only line on stderr.
      io::ensure_writable_folder(out_dir, "--out");
      report.tangential_reference_required = tangential->count() > 0;
      const pipeline::Report r = pipeline::build_report(report, &std::cout);
      pipeline::write_report(r, out_dir);
      std::cout << r.markdown();
      const auto problems = pipeline::check_report_keys(r.json(), report.paper_path);
      for (const auto& p : problems) std::cerr << "evaluate: report.json: " << p << "\n";
      return problems.empty() ? 0 : apps::kExitRunFailed;
    }
    pipeline::ReferenceSet refs(reference_dir);
    pipeline::group_label(pipeline::EvaluatedRun{}, group_by);  // unknown field: fail before reading
    pipeline::EvaluateOptions options;
    options.check_fingerprint = !no_fingerprint;
    // Estimator folders through their score files where current (a sweep run with --scores-only).
    const auto runs = pipeline::evaluate_estimates_or_scores(estimates, refs, options);
    const auto rows = pipeline::group_runs(runs, group_by, relative);
    const evaluation::Table table = pipeline::group_table(rows, group_by);
    std::cout << (relative ? "RMSE relative to the steady state" : "RMSE") << ", " << runs.size()
              << " runs, grouped by " << group_by << "\n\n"
              << table.markdown();
    if (!csv_path.empty()) io::write_file_atomically(csv_path, table.csv());
    if (!runs_csv_path.empty()) io::write_file_atomically(runs_csv_path, pipeline::runs_csv(runs, relative));
    return 0;
  };
  return apps::run_main("evaluate", command);
}
