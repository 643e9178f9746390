// The open-loop trajectory file: what `fitmodel openloop` writes for every reference run (the
// reduced model driven by the run's road input, paper Table 6 and Fig. 7) and `evaluate report`
// reads back for Table 6. HDF5, format "ridesense-openloop" 1, written crash-safely through
// fileio/hdf5_file.h (temporary file, status last, rename); root attribute "scenario_id", and
//   /openloop/time [N, 1] s
//   /openloop/z [N, 7] z_CG, phi, theta, z_FL, z_FR, z_RL, z_RR (m, rad, rad, m, m, m, m)
//   /openloop/strut_length [N, 4] dl_FL ... dl_RR (m)
//   /openloop/loaded_radius [N, 4] rl_FL ... rl_RR (m): z_i - z_r,i
// Corners in the order FL, FR, RL, RR; angles in ISO 8855 (roll phi, pitch theta).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "reduced/open_loop.h"

namespace ridesense::io {

/// Format name and version of open-loop trajectory files.
inline constexpr const char* kOpenLoopFormat = "ridesense-openloop";
inline constexpr int kOpenLoopFormatVersion = 1;

/// Writes the open-loop trajectory of run `scenario_id` (layout in the file comment) to `path`
/// (temp + rename). trajectory.state must hold one state per time. Throws io::Hdf5Error.
void write_openloop_file(const std::string& path, const std::string& scenario_id,
                         const reduced::OpenLoopTrajectory& trajectory);

/// An open-loop trajectory file read back: the signals Table 6 compares, at every time.
struct OpenLoopFile {
  std::string scenario_id;
  std::vector<double> time;                         ///< [s]
  std::vector<double> z_cg, roll, pitch;            ///< [m], [rad], [rad]
  std::array<std::vector<double>, 4> strut_length;  ///< dl_i [m], FL, FR, RL, RR
  std::array<std::vector<double>, 4> loaded_radius; ///< r_l,i [m], FL, FR, RL, RR
};

/// Reads and checks an open-loop file (format, version, status complete, the shapes of the
/// layout with as many rows as /openloop/time, every value finite). Throws io::Hdf5Error naming
/// the file and the object.
OpenLoopFile read_openloop_file(const std::string& path);

}  // namespace ridesense::io
