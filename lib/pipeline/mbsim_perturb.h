// `mbsim perturb`: seeded perturbed copies of a vehicle config for the parameter-perturbation
// sweep (paper section 5.2, Tables 12-13; docs/configs.md, "Perturbed vehicles"). The draw
// itself is vehicle::perturb_vehicle(); this is the command around it: its flags, the files'
// names and header comments, and the checks that every file reads back to the drawn vehicle and
// assembles before any file is written.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "io/config_loader.h"
#include "vehicle/perturbation.h"

namespace ridesense::pipeline {

/// What `mbsim perturb` was asked for (flags checked by check_perturb_request).
struct PerturbRequest {
  std::string vehicle_path;
  std::string seed_text;   ///< as given: CLI11 would wrap "-1" to 2^64 - 1
  std::uint64_t seed = 0;  ///< parsed by check_perturb_request
  std::string out;         ///< one file: the vehicle perturbed with `seed` itself
  std::string out_dir;     ///< or `sets` files <out_dir>/vehicle_p<k>.yaml, seeds derived from `seed`
  int sets = 5;
  bool sets_given = false;  ///< --sets was on the command line
  vehicle::PerturbationRanges ranges;
};

/// One line per problem, std::invalid_argument (exit 2; "perturb: --<flag> ..."), before any
/// work: the seed (decimal digits only, 64 bits), exactly one of out and out_dir, sets only with
/// out_dir and >= 1, the ranges (PerturbationRanges::validate, named by their flags). Sets r.seed.
void check_perturb_request(PerturbRequest& r);

/// The header comment of a perturbed file: source path and hash, the seed (with set_index > 0:
/// set k of the master seed r.seed), the ranges. No output path and no time, so that the same
/// request writes the same bytes anywhere.
std::string perturb_header(const io::LoadedVehicle& source, std::uint64_t seed, int set_index,
                           const PerturbRequest& r);

/// One perturbed vehicle file, checked and not yet written.
struct PerturbedVehicleFile {
  std::string path;
  std::uint64_t seed = 0;  ///< the seed of its draw
  std::string text;        ///< the YAML text (io::vehicle_yaml with perturb_header)
  std::string hash;        ///< stable hash of `text`, as load_vehicle reports it
};

/// Checks the request, loads the nominal vehicle (io::ConfigError for a bad file) and makes
/// every perturbed file: perturbed, written to text, read back (bit for bit the perturbed
/// parameters: InternalError otherwise, a writer's bug) and checked to assemble. A draw that
/// does not load or assemble is std::runtime_error "perturb: <set or seed>: the perturbed
/// vehicle is unusable, no file written: <why>" (exit 1). Writes nothing.
std::vector<PerturbedVehicleFile> make_perturbed_vehicles(PerturbRequest& r);

/// Writes each file crash-safely (io::write_file_atomically), and after each one the line
/// "mbsim perturb: wrote <path> (seed <seed>, hash <hash>)" to `log`.
void write_perturbed_vehicles(const std::vector<PerturbedVehicleFile>& files, std::ostream& log);

}  // namespace ridesense::pipeline
