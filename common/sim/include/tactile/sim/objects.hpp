#pragma once
// The simulated object catalogue: a training set and a disjoint held-out set (different objects: no
// name, and no combination of shape, size, hardness and friction, is shared), so generalisation to
// unseen objects can be measured.
#include <optional>
#include <string_view>
#include <vector>

#include "tactile/sim/contact.hpp"

namespace tactile::sim {

enum class ObjectSet : uint8_t { Training = 0, HeldOut = 1, All = 2 };

/// "training", "held_out", "all"; parse_object_set throws InvalidInput on anything else.
const char* object_set_name(ObjectSet s);
ObjectSet parse_object_set(std::string_view name);

/// The objects of a set (All = training then held-out).
const std::vector<ObjectProps>& objects(ObjectSet set);
/// Looks an object up by name in both sets.
std::optional<ObjectProps> find_object(std::string_view name);
/// A plausible object for a live ContactState whose object_name is not in the catalogue.
ObjectProps object_from_state(const ContactState& s);

}  // namespace tactile::sim
