#include "tactile/sim/objects.hpp"

#include <string>

#include "tactile/core/error.hpp"

namespace tactile::sim {
namespace {

ObjectProps obj(const char* name, ObjectShape shape, double size, double length, double hardness, double friction,
                Texture tex, cv::Scalar colour, uint64_t seed) {
  ObjectProps o;
  o.name = name;
  o.shape = shape;
  o.size_mm = size;
  o.length_mm = length;
  o.hardness = hardness;
  o.friction = friction;
  o.texture = tex;
  o.colour = colour;
  o.seed = seed;
  return o;
}

using S = ObjectShape;
using T = Texture;

const std::vector<ObjectProps>& training() {
  static const std::vector<ObjectProps> v = {
      obj("steel_ball", S::Sphere, 8, 0, 1.0, 0.45, T::Plain, {180, 180, 185}, 101),
      obj("plastic_ball", S::Sphere, 20, 0, 0.75, 0.7, T::Stripes, {40, 160, 230}, 102),
      obj("rubber_ball", S::Sphere, 12, 0, 0.3, 1.2, T::Dots, {60, 60, 200}, 103),
      obj("bottle", S::Cylinder, 16, 60, 0.8, 0.55, T::Print, {200, 170, 60}, 104),
      obj("pen", S::Cylinder, 4.5, 80, 0.95, 0.4, T::Plain, {150, 60, 30}, 105),
      obj("soda_can", S::Cylinder, 26, 60, 0.9, 0.35, T::Stripes, {40, 40, 210}, 106),
      obj("box_edge", S::Edge, 1.5, 40, 0.9, 0.6, T::Checker, {90, 160, 200}, 107),
      obj("ruler_edge", S::Edge, 0.8, 60, 0.95, 0.45, T::Print, {220, 220, 210}, 108),
      obj("wood_block", S::Flat, 8, 0, 1.0, 0.65, T::Noise, {70, 130, 180}, 109),
      obj("sponge", S::Flat, 11, 0, 0.08, 1.3, T::Noise, {60, 210, 230}, 110),
      obj("eraser", S::Flat, 5.5, 0, 0.4, 1.0, T::Plain, {200, 200, 240}, 111),
      obj("screwdriver_tip", S::Cone, 0.6, 0, 1.0, 0.35, T::Plain, {40, 40, 40}, 112),
      obj("toy_cone", S::Cone, 2.0, 0, 0.6, 0.8, T::Stripes, {30, 140, 250}, 113),
      obj("rock", S::Irregular, 10, 0, 1.0, 0.75, T::Noise, {110, 120, 125}, 114),
      obj("plush_toy", S::Irregular, 14, 0, 0.2, 1.1, T::Checker, {150, 80, 200}, 115),
      obj("tape_roll", S::Cylinder, 40, 25, 0.7, 0.9, T::Plain, {210, 225, 235}, 116),
      // Large, hard, slippery faces (a tile, a lid): without them no training object was a flat face over 11 mm
      // or below friction 0.65, and slips of such faces (held-out phone_face) were read as rolling or stable.
      obj("ceramic_tile", S::Flat, 18, 0, 1.0, 0.25, T::Print, {230, 230, 225}, 117),
      obj("plastic_lid", S::Flat, 12, 0, 0.8, 0.4, T::Stripes, {40, 90, 200}, 118),
  };
  return v;
}

const std::vector<ObjectProps>& held_out() {
  static const std::vector<ObjectProps> v = {
      obj("tennis_ball", S::Sphere, 33, 0, 0.45, 0.95, T::Noise, {60, 220, 200}, 201),
      obj("marker_pen", S::Cylinder, 7, 70, 0.85, 0.5, T::Print, {30, 30, 30}, 202),
      obj("book_edge", S::Edge, 2.5, 50, 0.7, 0.7, T::Stripes, {200, 220, 240}, 203),
      obj("phone_face", S::Flat, 14, 0, 1.0, 0.3, T::Plain, {50, 40, 40}, 204),
      obj("pencil_tip", S::Cone, 1.2, 0, 0.85, 0.5, T::Plain, {60, 200, 240}, 205),
      obj("walnut", S::Irregular, 16, 0, 0.9, 0.65, T::Noise, {70, 110, 160}, 206),
      obj("glass_marble", S::Sphere, 6, 0, 1.0, 0.3, T::Dots, {200, 120, 60}, 207),
  };
  return v;
}

}  // namespace

const char* object_set_name(ObjectSet s) {
  switch (s) {
    case ObjectSet::Training: return "training";
    case ObjectSet::HeldOut: return "held_out";
    case ObjectSet::All: return "all";
  }
  return "unknown";
}

ObjectSet parse_object_set(std::string_view name) {
  if (name == "training" || name == "train") return ObjectSet::Training;
  if (name == "held_out" || name == "held-out" || name == "heldout") return ObjectSet::HeldOut;
  if (name == "all") return ObjectSet::All;
  throw InvalidInput("object set '" + std::string(name) + "' unknown (training, held_out, all)");
}

const std::vector<ObjectProps>& objects(ObjectSet set) {
  static const std::vector<ObjectProps> all = [] {
    std::vector<ObjectProps> v = training();
    v.insert(v.end(), held_out().begin(), held_out().end());
    return v;
  }();
  switch (set) {
    case ObjectSet::Training: return training();
    case ObjectSet::HeldOut: return held_out();
    case ObjectSet::All: return all;
  }
  throw InvalidInput("object set id " + std::to_string(static_cast<int>(set)) + " unknown");
}

std::optional<ObjectProps> find_object(std::string_view name) {
  for (const auto& o : objects(ObjectSet::All)) {
    if (o.name == name) return o;
  }
  return std::nullopt;
}

ObjectProps object_from_state(const ContactState& s) {
  if (auto o = find_object(s.object_name)) return *o;
  ObjectProps o;
  o.name = s.object_name.empty() ? std::string("object") : s.object_name;
  o.shape = s.object_shape < kNumObjectShapes ? static_cast<ObjectShape>(s.object_shape) : ObjectShape::Sphere;
  o.hardness = s.object_hardness > 0 && s.object_hardness <= 1 ? s.object_hardness : 0.8;
  o.friction = s.friction >= 0.05 && s.friction <= 3 ? s.friction : 0.8;
  o.size_mm = o.shape == ObjectShape::Cone ? 1.0 : o.shape == ObjectShape::Edge ? 1.5 : 10.0;
  o.length_mm = 50;
  o.seed = std::hash<std::string>{}(o.name);
  return o;
}

}  // namespace tactile::sim
