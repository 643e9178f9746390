#include "pipeline/mbsim_reports.h"

#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "multibody/static_equilibrium.h"
#include "multibody/suspension_kinematics.h"
#include "multibody/test/paper_vehicle.h"

namespace ridesense::pipeline {
namespace {

using multibody::Coord;
using multibody::CornerIndex;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

/// The line starting with `prefix` (after leading blanks), or "" if none.
std::string line_starting_with(const std::string& text, const std::string& prefix) {
  for (const std::string& line : lines_of(text)) {
    const size_t first = line.find_first_not_of(' ');
    if (first != std::string::npos && line.compare(first, prefix.size(), prefix) == 0)
      return line.substr(first);
  }
  return "";
}

/// The first number after `label` in `line`.
double number_after(const std::string& line, const std::string& label) {
  const size_t at = line.find(label);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(line.c_str() + at + label.size(), nullptr);
}

/// Splits a CSV line; each field must parse as a whole as a double.
bool parse_csv_row(const std::string& line, std::vector<double>* values) {
  values->clear();
  std::istringstream in(line);
  for (std::string field; std::getline(in, field, ',');) {
    char* end = nullptr;
    const double v = std::strtod(field.c_str(), &end);
    if (field.empty() || *end != '\0') return false;
    values->push_back(v);
  }
  return true;
}

class MbsimReportsTest : public ::testing::Test {
 protected:
  MbsimReportsTest() : model_(testing::paper_vehicle()), data_(model_) {
    equilibrium_ = multibody::solve_static_equilibrium(model_, data_);
  }
  multibody::VehicleModel model_;
  multibody::VehicleData data_;  // the solver's evaluation at the equilibrium
  multibody::StaticEquilibrium equilibrium_;
};

TEST_F(MbsimReportsTest, StaticTableHasTheLabelsAndTheNumbers) {
  ASSERT_TRUE(equilibrium_.converged);
  multibody::VehicleData report_data(model_);
  const std::string table = format_static_equilibrium(model_, equilibrium_, report_data);
  for (const char* label : {"z_CG", "roll", "pitch", "deg", "z_i [m]", "dl [m]", "F_s [N]",
                            "F_z [N]", "r_l [m]", "MR [-]", "a_i [m]", "b_i [m]",
                            "total tyre load", "total weight", "front axle load share",
                            "force residual", "converged"})
    EXPECT_NE(table.find(label), std::string::npos) << label << "\n" << table;

  // Front axle share from the tyre forces of the solver's own evaluation.
  double total = 0.0, front = 0.0;
  for (int i = 0; i < 4; ++i) {
    total += data_.corners[i].tyre_force;
    if (vehicle::is_front(i)) front += data_.corners[i].tyre_force;
  }
  const double share = 100.0 * front / total;
  const std::string share_line = line_starting_with(table, "front axle load share");
  ASSERT_FALSE(share_line.empty()) << table;
  EXPECT_NEAR(number_after(share_line, "front axle load share"), share, 0.005 + 1e-12);
  // Statics of the whole vehicle: every external force is vertical (gravity at G and at the
  // wheel centres, where the unsprung mass centres are; tyre forces at the wheel centres), so
  // the pitch moment about G gives the front load from the wheel-centre x positions alone:
  //   sum_i (F_z,i - m_u,i g) (W_x,i - x_G) = 0,  sum_i F_z,i = m g.
  // (SPEC section 2's 51.8 % is the chassis mass alone, 1.327 / 2.560; with the unsprung
  // masses on their own axles the tyre-load share is about 51.2 %.)
  const auto& par = model_.parameters();
  const double g = par.gravity;
  const double x_front = data_.corners[0].x[CornerIndex::kWx] - equilibrium_.z[Coord::kX];
  const double x_rear = data_.corners[2].x[CornerIndex::kWx] - equilibrium_.z[Coord::kX];
  double unsprung_moment = 0.0;
  for (int i = 0; i < 4; ++i) {
    const auto& axle = par.axle(i);
    unsprung_moment += (axle.suspension.mass + axle.wheel.mass) * g *
                       (data_.corners[i].x[CornerIndex::kWx] - equilibrium_.z[Coord::kX]);
  }
  const double weight = par.total_mass() * g;
  const double front_from_moments = (unsprung_moment - weight * x_rear) / (x_front - x_rear);
  EXPECT_NEAR(share, 100.0 * front_from_moments / weight, 1e-6);
  EXPECT_NEAR(number_after(share_line, "front axle load share"),
              100.0 * front_from_moments / weight, 0.005 + 1e-6);

  EXPECT_NEAR(number_after(line_starting_with(table, "total tyre load"), "total tyre load"),
              total, 0.005 + 1e-9);
  EXPECT_NEAR(number_after(line_starting_with(table, "total weight"), "m g"),
              weight, 0.005 + 1e-9);
  EXPECT_NEAR(number_after(line_starting_with(table, "z_CG"), "="), equilibrium_.z[Coord::kZ],
              5e-7);
  const double pitch_deg = number_after(line_starting_with(table, "pitch"), "rad =");
  EXPECT_NEAR(pitch_deg, equilibrium_.z[Coord::kPitch] * 180.0 / 3.14159265358979323846, 5e-7);

  // Each corner row: z_i, dl, F_s, F_z, r_l, MR, a_i, b_i, rounded as printed.
  for (int i = 0; i < 4; ++i) {
    const std::string row = line_starting_with(table, std::string(vehicle::kCornerNames[i]) + " ");
    ASSERT_FALSE(row.empty()) << vehicle::kCornerNames[i] << "\n" << table;
    std::istringstream in(row.substr(2));
    std::vector<double> v(8);
    for (double& x : v) ASSERT_TRUE(in >> x) << row;
    const multibody::CornerState& cs = data_.corners[i];
    const double mr = cs.r(CornerIndex::kDl, Coord::kZ);
    EXPECT_NEAR(v[0], equilibrium_.z[Coord::wheel_z(i)], 5e-7) << row;
    EXPECT_NEAR(v[1], cs.strut_length, 5e-7) << row;
    EXPECT_NEAR(v[2], cs.strut_force, 5e-3) << row;
    EXPECT_NEAR(v[3], cs.tyre_force, 5e-3) << row;
    EXPECT_NEAR(v[4], cs.loaded_radius, 5e-7) << row;
    EXPECT_NEAR(v[5], mr, 5e-7) << row;
    EXPECT_NEAR(v[6], cs.r(CornerIndex::kDl, Coord::kRoll) / mr, 5e-7) << row;
    EXPECT_NEAR(v[7], cs.r(CornerIndex::kDl, Coord::kPitch) / mr, 5e-7) << row;
    // The spring is compressed below its natural length, so it pushes the mounts apart.
    EXPECT_GT(v[2], 0.0) << row;
  }
  // The workspace now holds the evaluation at the equilibrium.
  EXPECT_NEAR(report_data.corners[0].strut_length, data_.corners[0].strut_length, 1e-12);
}

TEST_F(MbsimReportsTest, KinematicsCsvHasTheHeaderAndOneParseableRowPerPoint) {
  ASSERT_TRUE(equilibrium_.converged);
  const int points = 17;
  const auto sweep = multibody::sweep_corner_travel(model_, equilibrium_, 1, -0.08, 0.08, points);
  std::ostringstream out;
  write_kinematics_csv(out, sweep);
  ASSERT_TRUE(out.good());
  const std::vector<std::string> lines = lines_of(out.str());
  ASSERT_EQ(lines.size(), static_cast<size_t>(points + 1));
  EXPECT_EQ(lines[0],
            "travel_m,strut_length_m,motion_ratio,wheel_rate_ratio,roll_lever_m,pitch_lever_m,"
            "wheel_centre_lateral_shift_m,wheel_centre_longitudinal_shift_m,camber_change_rad");
  for (int k = 0; k < points; ++k) {
    std::vector<double> v;
    ASSERT_TRUE(parse_csv_row(lines[k + 1], &v)) << lines[k + 1];
    ASSERT_EQ(v.size(), 9u) << lines[k + 1];
    const multibody::CornerTravelPoint& p = sweep[k];
    // %.17g round-trips exactly.
    EXPECT_EQ(v[0], p.travel);
    EXPECT_EQ(v[1], p.strut_length);
    EXPECT_EQ(v[2], p.motion_ratio);
    EXPECT_EQ(v[3], p.wheel_rate_ratio);
    EXPECT_EQ(v[4], p.roll_lever);
    EXPECT_EQ(v[5], p.pitch_lever);
    EXPECT_EQ(v[6], p.wheel_centre_lateral_shift);
    EXPECT_EQ(v[7], p.wheel_centre_longitudinal_shift);
    EXPECT_EQ(v[8], p.camber_change);
  }
}

TEST_F(MbsimReportsTest, EmptySweepWritesTheHeaderOnly) {
  std::ostringstream out;
  write_kinematics_csv(out, {});
  EXPECT_EQ(out.str(), std::string(kKinematicsCsvHeader) + "\n");
}

}  // namespace
}  // namespace ridesense::pipeline
