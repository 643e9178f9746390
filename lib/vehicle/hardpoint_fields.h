// The hardpoints of paper Table 1 by name: the one list of the vehicle file's hardpoint keys
// (configs/vehicle.yaml, docs/configs.md), in the file's order, with the Hardpoints member each
// names. The loader, the writer and the perturbation all iterate over it.
#pragma once

#include <array>

#include "vehicle/parameters.h"

namespace ridesense::vehicle {

struct HardpointField {
  const char* key;          ///< the vehicle file's key, e.g. "lca_outer"
  Vec3 Hardpoints::*member;  ///< the point it names [m]
};

inline constexpr std::array<HardpointField, 11> kHardpointFields = {{
    {"wheel_centre", &Hardpoints::wheel_centre},
    {"lca_front", &Hardpoints::lca_front},
    {"lca_outer", &Hardpoints::lca_outer},
    {"lca_rear", &Hardpoints::lca_rear},
    {"uca_front", &Hardpoints::uca_front},
    {"uca_outer", &Hardpoints::uca_outer},
    {"uca_rear", &Hardpoints::uca_rear},
    {"tierod_inner", &Hardpoints::tierod_inner},
    {"tierod_outer", &Hardpoints::tierod_outer},
    {"strut_lower_mount", &Hardpoints::strut_lower_mount},
    {"strut_top_mount", &Hardpoints::strut_top_mount},
}};

/// The names of a point's coordinates in the vehicle file, in order.
inline constexpr std::array<const char*, 3> kAxisNames = {"x", "y", "z"};

}  // namespace ridesense::vehicle
