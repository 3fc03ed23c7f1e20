#include "tactile/core/error.hpp"
#include "tactile/services/gripper_driver.hpp"

namespace tactile::services {

SimGripperDriver::SimGripperDriver(grasp::WorldParams params, grasp::GraspObject object)
    : world_(std::move(params), std::move(object)) {}

bool SimGripperDriver::lift_to(double height_mm) {
  world_.lift_to(height_mm);
  return true;
}

bool SimGripperDriver::add_weight(double kg, double offset_mm) {
  world_.add_weight(kg, offset_mm);
  return true;
}

bool SimGripperDriver::reset_scenario(const std::string& object) {
  if (object.empty()) {
    world_.reset();
    return true;
  }
  auto o = grasp::find_grasp_object(object);
  if (!o) throw InvalidInput("scenario reset: unknown object '" + object + "'");
  world_.reset(*o);
  return true;
}

std::vector<sim::ContactState> SimGripperDriver::contact_states(Stamp stamp) const {
  return {world_.contact(0, stamp), world_.contact(1, stamp)};
}

}  // namespace tactile::services
