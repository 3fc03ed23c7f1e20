#include "tactile/dds/qos.hpp"

#include "tactile/core/error.hpp"

namespace tactile::dds {

QosSpec qos(QosPreset p) {
  switch (p) {
    case QosPreset::Sensor:
      return QosSpec{false, false, 5};
    case QosPreset::Reliable:
      return QosSpec{true, false, 10};
    case QosPreset::State:
      return QosSpec{true, true, 1};
  }
  return {};
}

QosSpec qos_from_name(std::string_view name) {
  if (name == "sensor") return qos(QosPreset::Sensor);
  if (name == "reliable") return qos(QosPreset::Reliable);
  if (name == "state") return qos(QosPreset::State);
  throw InvalidInput("unknown QoS preset '" + std::string(name) + "' (use sensor, reliable or state)");
}

std::string describe(const QosSpec& q) {
  return std::string(q.reliable ? "reliable" : "best_effort") + ", keep_last " + std::to_string(q.depth) + ", " +
         (q.transient_local ? "transient_local" : "volatile");
}

}  // namespace tactile::dds
