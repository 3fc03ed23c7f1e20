#pragma once
// Private: the pieces of the rendered scene, made once per scene or object and blended per frame.
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

#include "tactile/sim/contact.hpp"

namespace tactile::sim::detail {

/// A cluttered scene (room, robot parts, objects, dark holes and edges), already out of focus. CV_8UC3.
cv::Mat make_background(int width, int height, double scale, uint64_t seed, bool cluttered);
/// The object as seen through the gel, CV_8UC4 (alpha in channel 3), centred on the sprite.
cv::Mat make_object_sprite(const ObjectProps& object, double px_per_mm, double blur_px);
/// A fingertip (skin, nail, shading), pointing along +x, CV_8UC4.
cv::Mat make_finger_sprite(double px_per_mm, uint64_t seed);

/// Marker dot alpha masks at sub-pixel phases: mask(size, fx, fy) for a dot whose centre is at
/// (half + fx / phases, half + fy / phases) inside a (2 half + 1)^2 patch. Values 0..255.
struct MarkerSprites {
  int half = 0;
  int phases = 8;
  std::vector<cv::Mat> masks;  // [size class][fy][fx]
  int size_classes = 0;
  const cv::Mat& mask(int size_class, int fx, int fy) const {
    return masks[(static_cast<size_t>(size_class) * phases + fy) * phases + fx];
  }
};
MarkerSprites make_marker_sprites(double radius_px, double blur_px, const std::vector<double>& size_factors);

/// dst (CV_8UC3) = dst * (1 - a) + src * a over the overlap, a = src alpha * opacity; src is CV_8UC4 and
/// placed with its top-left pixel at tl.
void blend_bgra(cv::Mat& dst, const cv::Mat& src, cv::Point tl, double opacity);
/// dst += gain * src (saturating) for a CV_8UC1 intensity src; gain may be negative (darkening in
/// proportion to dst: dst *= 1 + gain * src / 255).
void add_light(cv::Mat& dst, const cv::Mat& src, cv::Point tl, double gain);

}  // namespace tactile::sim::detail
