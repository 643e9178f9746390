#include "vehicle/perturbation.h"

#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string_view>

#include "math/random.h"
#include "vehicle/hardpoint_fields.h"

namespace ridesense::vehicle {

namespace {

/// Draws of a body's inertia triple before giving up. Unless the nominal moments are at or beyond
/// the edge of the triangle inequality, most draws succeed (all of them for the paper's front
/// uprights and wheels at +-10 %).
constexpr int kMaxInertiaDraws = 1000;
/// Hardpoints are rounded to whole micrometres: 1e6 um per m, 1e3 um per mm.
constexpr double kMicrometresPerMetre = 1e6;
constexpr double kMicrometresPerMillimetre = 1e3;
/// The factor io::load_vehicle multiplies millimetres by (io/config_loader.cpp).
constexpr double kMetresPerMillimetre = 1e-3;


/// The stream of one perturbed value, named by its key path.
math::NormalStream stream_of(std::uint64_t seed, const std::string& name) {
  return math::NormalStream(math::derive_seed(seed, name));
}

/// 1 + r (2u - 1): uniform in (1 - r, 1 + r); exactly 1 when r = 0.
double uniform_factor(math::NormalStream& stream, double half_width) {
  return 1.0 + half_width * (2.0 * stream.uniform() - 1.0);
}

bool satisfies_triangle_inequality(const Vec3& m) {
  return m.x() <= m.y() + m.z() && m.y() <= m.z() + m.x() && m.z() <= m.x() + m.y();
}

/// Mass and the three moments of a body, the moments redrawn as a triple until physical.
/// `axisymmetric`: one factor for Ixx and Izz (a wheel, spin axis y).
BodyInertia perturb_body(const BodyInertia& nominal, double half_width, std::uint64_t seed,
                         const std::string& key, bool axisymmetric) {
  BodyInertia body = nominal;
  if (half_width == 0.0) return body;
  math::NormalStream mass_stream = stream_of(seed, key + ".mass_kg");
  body.mass = nominal.mass * uniform_factor(mass_stream, half_width);
  math::NormalStream inertia_stream = stream_of(seed, key + ".inertia_kgm2");
  for (int attempt = 0; attempt < kMaxInertiaDraws; ++attempt) {
    Vec3 factor;
    if (axisymmetric) {
      factor.x() = uniform_factor(inertia_stream, half_width);
      factor.y() = uniform_factor(inertia_stream, half_width);
      factor.z() = factor.x();
    } else {
      for (int i = 0; i < 3; ++i) factor[i] = uniform_factor(inertia_stream, half_width);
    }
    body.moments = nominal.moments.cwiseProduct(factor);
    if (satisfies_triangle_inequality(body.moments)) return body;
  }
  throw std::runtime_error("perturb_vehicle: " + key + ".inertia_kgm2: no physical moments in " +
                           std::to_string(kMaxInertiaDraws) +
                           " draws (the nominal moments are on the edge of the triangle inequality)");
}

/// p + sigma n, rounded to a whole micrometre the way a vehicle file in mm is read (see header).
double perturb_coordinate(double nominal, double sigma, math::NormalStream&& stream) {
  const double perturbed = nominal + sigma * stream.normal();
  const double micrometres = std::round(perturbed * kMicrometresPerMetre);
  const double millimetres = micrometres / kMicrometresPerMillimetre;
  return millimetres * kMetresPerMillimetre;
}

AxleParameters perturb_axle(const AxleParameters& nominal, const PerturbationRanges& ranges,
                            std::uint64_t seed, const std::string& axle) {
  AxleParameters p = nominal;
  p.suspension = perturb_body(nominal.suspension, ranges.mass_inertia_range, seed,
                              axle + ".suspension_body", /*axisymmetric=*/false);
  p.wheel = perturb_body(nominal.wheel, ranges.mass_inertia_range, seed, axle + ".wheel",
                         /*axisymmetric=*/true);

  const double b = ranges.stiffness_damping_range;
  if (b != 0.0) {
    const auto scaled = [&](double value, const char* key) {
      math::NormalStream stream = stream_of(seed, axle + key);
      return value * uniform_factor(stream, b);
    };
    p.spring_stiffness = scaled(nominal.spring_stiffness, ".spring.stiffness_npm");
    p.spring_damping = scaled(nominal.spring_damping, ".spring.damping_nspm");
    p.tyre_stiffness = scaled(nominal.tyre_stiffness, ".tyre.stiffness_npm");
    p.tyre_damping = scaled(nominal.tyre_damping, ".tyre.damping_nspm");
    // Tangential tyre force: its two stiffnesses, when the axle has the model (own streams, so
    // the draws above are those of a vehicle without it).
    if (nominal.tyre_horizontal.active()) {
      TyreHorizontal& h = p.tyre_horizontal;
      h.cornering_stiffness = scaled(nominal.tyre_horizontal.cornering_stiffness,
                                     ".tyre.cornering_stiffness_nprad");
      h.slip_stiffness = scaled(nominal.tyre_horizontal.slip_stiffness, ".tyre.slip_stiffness_n");
    }
  }

  if (ranges.hardpoint_sigma != 0.0) {
    for (const HardpointField& point : kHardpointFields) {
      const Vec3& q = nominal.left_hardpoints.*point.member;
      Vec3& out = p.left_hardpoints.*point.member;
      for (int i = 0; i < 3; ++i) {
        const std::string name = axle + ".hardpoints." + point.key + "." + kAxisNames[i];
        out[i] = perturb_coordinate(q[i], ranges.hardpoint_sigma, stream_of(seed, name));
      }
    }
  }
  return p;
}

/// Shortest text that reads back as the same double.
std::string number(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string check_range(const char* field, double value, bool below_one) {
  if (!std::isfinite(value) || value < 0.0 || (below_one && !(value < 1.0))) {
    return std::string(field) + " must be a finite number " + (below_one ? "in [0, 1)" : ">= 0") + " (got " +
           number(value) + ")";
  }
  return "";
}

}  // namespace

std::string PerturbationRanges::validate() const {
  if (std::string why = check_range("mass_inertia_range", mass_inertia_range, true); !why.empty())
    return why;
  if (std::string why = check_range("stiffness_damping_range", stiffness_damping_range, true);
      !why.empty())
    return why;
  return check_range("hardpoint_sigma", hardpoint_sigma, false);
}

VehicleParameters perturb_vehicle(const VehicleParameters& nominal, const PerturbationRanges& ranges,
                                  std::uint64_t seed) {
  if (const std::string why = ranges.validate(); !why.empty())
    throw std::invalid_argument("perturbation ranges: " + why);
  VehicleParameters p = nominal;
  p.chassis = perturb_body(nominal.chassis, ranges.mass_inertia_range, seed, "chassis",
                           /*axisymmetric=*/false);
  p.front = perturb_axle(nominal.front, ranges, seed, "front");
  p.rear = perturb_axle(nominal.rear, ranges, seed, "rear");
  return p;
}

std::uint64_t perturbation_set_seed(std::uint64_t master_seed, int set_index) {
  return math::derive_seed(master_seed, "perturbation set " + std::to_string(set_index));
}

}  // namespace ridesense::vehicle
