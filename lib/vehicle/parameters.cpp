#include "vehicle/parameters.h"

#include "vehicle/hardpoint_fields.h"

namespace ridesense::vehicle {

const char* to_string(TyreHorizontalModel model) {
  switch (model) {
    case TyreHorizontalModel::kNone: return "none";
    case TyreHorizontalModel::kSlipRelaxation: return "slip_relaxation";
  }
  return "?";
}

Hardpoints Hardpoints::mirrored() const {
  auto m = [](const Vec3& p) { return Vec3(p.x(), -p.y(), p.z()); };
  Hardpoints h;
  for (const HardpointField& field : kHardpointFields) h.*field.member = m(this->*field.member);
  return h;
}

Hardpoints VehicleParameters::hardpoints(int corner) const {
  const Hardpoints& left = axle(corner).left_hardpoints;
  return is_left(corner) ? left : left.mirrored();
}

double VehicleParameters::wheelbase() const {
  return front.left_hardpoints.wheel_centre.x() - rear.left_hardpoints.wheel_centre.x();
}

double VehicleParameters::total_mass() const {
  return chassis.mass + 2.0 * (front.suspension.mass + front.wheel.mass) +
         2.0 * (rear.suspension.mass + rear.wheel.mass);
}

}  // namespace ridesense::vehicle
