#include "pipeline/mbsim_perturb.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <exception>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "fileio/text_file.h"
#include "io/reference_file.h"
#include "io/vehicle_writer.h"
#include "math/demand.h"
#include "pipeline/generate.h"

namespace ridesense::pipeline {

void check_perturb_request(PerturbRequest& r) {
  const char* first = r.seed_text.data();
  const char* last = first + r.seed_text.size();
  const auto [end, error] = std::from_chars(first, last, r.seed);
  if (r.seed_text.empty() || !std::isdigit(static_cast<unsigned char>(r.seed_text[0])) ||
      error != std::errc() || end != last) {
    throw std::invalid_argument("perturb: --seed: expected an unsigned 64-bit decimal integer (got " +
                                r.seed_text + ")");
  }
  if (r.out.empty() == r.out_dir.empty())
    throw std::invalid_argument("perturb: give either --out FILE (one vehicle) or --out-dir DIR (--sets N vehicles)");
  if (!r.out.empty() && r.sets_given)
    throw std::invalid_argument("perturb: --sets needs --out-dir DIR, not --out FILE");
  if (r.sets < 1) throw std::invalid_argument("perturb: --sets must be >= 1 (got " + std::to_string(r.sets) + ")");
  if (const std::string why = r.ranges.validate(); !why.empty()) {
    // The reason starts with the field name; the flag is the same name with dashes.
    std::string flag = why.substr(0, why.find(' '));
    std::replace(flag.begin(), flag.end(), '_', '-');
    throw std::invalid_argument("perturb: --" + flag + why.substr(why.find(' ')));
  }
}

std::string perturb_header(const io::LoadedVehicle& source, std::uint64_t seed, int set_index,
                           const PerturbRequest& r) {
  const vehicle::PerturbationRanges& g = r.ranges;
  const auto factor_range = [](double half_width) {
    return "U(" + io::yaml_number(1.0 - half_width) + ", " + io::yaml_number(1.0 + half_width) + ")";
  };
  std::string seed_line = "seed: " + std::to_string(seed);
  if (set_index > 0) {
    // Not the number of sets: set k is the same vehicle whatever --sets is, and so is its file.
    seed_line += " (set " + std::to_string(set_index) + " of master seed " +
                 std::to_string(r.seed) + ": vehicle::perturbation_set_seed(" + std::to_string(r.seed) + ", " +
                 std::to_string(set_index) + "))";
  }
  return "Perturbed vehicle for the parameter-perturbation sweep (paper section 5.2, Tables 12-13),\n"
         "written by mbsim perturb (ridesense " + std::string(io::kToolVersion) + "); docs/configs.md, "
         "\"Perturbed vehicles\".\n"
         "source: " + source.path + " (stable_hash " + source.hash + ")\n" + seed_line + "\n" +
         "mass_inertia_range: " + io::yaml_number(g.mass_inertia_range) + " (every mass and moment of inertia x " +
         factor_range(g.mass_inertia_range) + "; wheel Ixx = Izz one factor)\n"
         "stiffness_damping_range: " + io::yaml_number(g.stiffness_damping_range) +
         " (spring and tyre stiffness and damping x " + factor_range(g.stiffness_damping_range) + ")\n"
         "hardpoint_sigma: " + io::yaml_number(g.hardpoint_sigma) + " m (every left-corner hardpoint coordinate + N(0, " +
         io::yaml_number(g.hardpoint_sigma) + " m), whole micrometres)\n"
         "not perturbed: gravity, spring natural lengths, tyre unloaded radii; right corners mirror the left";
}

std::vector<PerturbedVehicleFile> make_perturbed_vehicles(PerturbRequest& r) {
  check_perturb_request(r);
  const io::LoadedVehicle nominal = io::load_vehicle(r.vehicle_path);
  std::vector<PerturbedVehicleFile> files;
  const int count = r.out.empty() ? r.sets : 1;
  for (int k = 1; k <= count; ++k) {
    const int set_index = r.out.empty() ? k : 0;
    PerturbedVehicleFile o;
    o.path = r.out.empty() ? (std::filesystem::path(r.out_dir) / ("vehicle_p" + std::to_string(k) + ".yaml")).string()
                           : r.out;
    o.seed = r.out.empty() ? vehicle::perturbation_set_seed(r.seed, k) : r.seed;
    const std::string what = r.out.empty() ? "set " + std::to_string(k) + " (seed " + std::to_string(o.seed) + ")"
                                           : "seed " + std::to_string(o.seed);
    vehicle::VehicleParameters perturbed = vehicle::perturb_vehicle(nominal.parameters, r.ranges, o.seed);
    perturbed.name = nominal.parameters.name + "_perturbed_" + std::to_string(o.seed);
    o.text = io::vehicle_yaml(perturbed, perturb_header(nominal, o.seed, set_index, r));
    // Not a bad flag: this draw gives an unusable vehicle (exit 1); nothing is written.
    const auto unusable = [&what](const std::exception& e) {
      return std::runtime_error("perturb: " + what + ": the perturbed vehicle is unusable, no file written: " + e.what());
    };
    std::optional<io::LoadedVehicle> back;
    try {
      back = io::load_vehicle_from_string(o.text, o.path);
    } catch (const std::exception& e) {
      throw unusable(e);
    }
    const std::string diff = io::first_vehicle_difference(perturbed, back->parameters);
    RIDESENSE_DEMAND(diff.empty(), "perturb: " + what + ": the written text does not read back exactly: " + diff);
    try {
      check_vehicle_assembles(*back);
    } catch (const std::exception& e) {
      throw unusable(e);
    }
    o.hash = back->hash;
    files.push_back(std::move(o));
  }
  return files;
}

void write_perturbed_vehicles(const std::vector<PerturbedVehicleFile>& files, std::ostream& log) {
  for (const PerturbedVehicleFile& o : files) {
    io::write_file_atomically(o.path, o.text, "vehicle file");
    log << "mbsim perturb: wrote " << o.path << " (seed " << o.seed << ", hash " << o.hash << ")\n";
  }
}

}  // namespace ridesense::pipeline
