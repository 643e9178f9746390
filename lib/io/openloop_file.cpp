// Writer and reader of the open-loop trajectory file (io/openloop_file.h).
#include "io/openloop_file.h"

#include "fileio/hdf5_file.h"
#include "reduced/ride_state.h"

namespace ridesense::io {

using reduced::StateIndex;

void write_openloop_file(const std::string& path, const std::string& id,
                         const reduced::OpenLoopTrajectory& traj) {
  Hdf5Writer w(path);
  w.set_format(kOpenLoopFormat, kOpenLoopFormatVersion);
  w.set_attribute("/", "scenario_id", id);
  const std::size_t n = traj.time.size();
  std::vector<double> time(traj.time), z(n * 7), dl(n * 4), rl(n * 4);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& x = traj.state[k];
    for (int j = 0; j < 7; ++j) z[k * 7 + j] = x[StateIndex::kZ + j];
    for (int i = 0; i < 4; ++i) {
      dl[k * 4 + i] = x[StateIndex::kDl + i];
      rl[k * 4 + i] = x[StateIndex::kZ + StateIndex::kWheel + i] - x[StateIndex::kZr + i];
    }
  }
  w.write_table("/openloop/time", n, 1, time.data(), {"t"}, {"s"});
  w.write_table("/openloop/z", n, 7, z.data(), {"z_CG", "phi", "theta", "z_FL", "z_FR", "z_RL", "z_RR"},
                {"m", "rad", "rad", "m", "m", "m", "m"});
  w.write_table("/openloop/strut_length", n, 4, dl.data(), {"dl_FL", "dl_FR", "dl_RL", "dl_RR"},
                {"m", "m", "m", "m"});
  w.write_table("/openloop/loaded_radius", n, 4, rl.data(), {"rl_FL", "rl_FR", "rl_RL", "rl_RR"},
                {"m", "m", "m", "m"});
  w.commit();
}

OpenLoopFile read_openloop_file(const std::string& path) {
  const Hdf5Reader r(path);
  r.require_format(kOpenLoopFormat, kOpenLoopFormatVersion);
  OpenLoopFile f;
  f.scenario_id = r.string_attribute("/", "scenario_id");
  const Table time = r.read_table("/openloop/time", 1, 0);
  const Table z = r.read_table("/openloop/z", 7, time.rows);
  const Table dl = r.read_table("/openloop/strut_length", 4, time.rows);
  const Table rl = r.read_table("/openloop/loaded_radius", 4, time.rows);
  f.time = time.column(0);
  f.z_cg = z.column(0);
  f.roll = z.column(1);
  f.pitch = z.column(2);
  for (int i = 0; i < 4; ++i) {
    f.strut_length[i] = dl.column(i);
    f.loaded_radius[i] = rl.column(i);
  }
  return f;
}

}  // namespace ridesense::io
