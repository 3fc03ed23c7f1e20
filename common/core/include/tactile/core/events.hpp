#pragma once
// The paper's 7 contact event classes. The numeric values are the class ids on the wire
// (tactile_msgs/msg/ContactEvent.class_id) and in datasets and model files: never reorder them.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tactile {

enum class EventClass : uint8_t {
  TranslationalSlip = 0,
  RotationalSlip = 1,
  Rolling = 2,
  Stable = 3,
  Noncontact = 4,
  MakingContact = 5,
  BreakingContact = 6,
};

constexpr int kNumEventClasses = 7;

/// snake_case names, as in ContactEvent.class_name: "translational_slip", ...
constexpr std::array<std::string_view, kNumEventClasses> kEventNames = {
    "translational_slip", "rotational_slip", "rolling", "stable",
    "noncontact", "making_contact", "breaking_contact"};

std::string_view event_name(EventClass c);
/// Accepts the snake_case name or the id as a number ("3"); nullopt if neither.
std::optional<EventClass> event_from_name(std::string_view name);
/// The classes a command-line word names: "all" (the 7 in order), a snake_case name or an id (one class);
/// empty if it names none.
std::vector<EventClass> classes_named(std::string_view word);
/// What classes_named accepts, for error messages: "all, translational_slip rotational_slip ... breaking_contact,
/// or an id 0-6".
std::string class_word_choices();
/// Valid class id (0..6)?
constexpr bool is_event_id(int id) { return id >= 0 && id < kNumEventClasses; }
/// True for translational slip, rotational slip and rolling: the events the orchestrator tightens on.
constexpr bool is_slip(EventClass c) {
  return c == EventClass::TranslationalSlip || c == EventClass::RotationalSlip || c == EventClass::Rolling;
}

}  // namespace tactile
