#pragma once
// Named QoS presets, the same for every vendor (see docs/topics.md):
//   sensor   best effort, keep last 5, volatile            camera images, displacement fields
//   reliable reliable, keep last 10, volatile              events, forecasts, commands, diagnostics
//   state    reliable, keep last 1, transient local        gripper state, orchestrator state (late joiners
//                                                          get the last value)
// XML profiles (FASTRTPS_DEFAULT_PROFILES_FILE) still decide transports and discovery.
#include <string>
#include <string_view>

namespace tactile::dds {

struct QosSpec {
  bool reliable = false;
  bool transient_local = false;
  int depth = 5;
  bool operator==(const QosSpec&) const = default;
};

enum class QosPreset { Sensor, Reliable, State };

QosSpec qos(QosPreset p);
/// "sensor", "reliable" or "state"; throws InvalidInput naming the value otherwise.
QosSpec qos_from_name(std::string_view name);
std::string describe(const QosSpec& q);

}  // namespace tactile::dds
