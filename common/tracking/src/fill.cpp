#include "tactile/tracking/fill.hpp"

#include <cmath>
#include <string>

#include "local_fit.hpp"
#include "tactile/core/error.hpp"

namespace tactile::tracking {

void FillOptions::validate() const {
  if (!(max_displacement_fraction >= 0.f && std::isfinite(max_displacement_fraction))) {
    throw InvalidInput("fill options: max_displacement_fraction " + std::to_string(max_displacement_fraction) +
                       " must be >= 0 (0: no bound)");
  }
}

int fill_missing(MarkerSet& s, const FillOptions& o) {
  const size_t n = s.size();
  std::vector<float> xs, ys;
  for (size_t i = 0; i < n; ++i) {
    if (!s.tracked[i]) continue;
    xs.push_back(s.position[i].x - s.reference[i].x);
    ys.push_back(s.position[i].y - s.reference[i].y);
  }
  if (xs.empty()) return 0;  // nothing to go by: positions held
  const cv::Point2f global(detail::median_of(xs), detail::median_of(ys));
  std::vector<cv::Point2f> pts, vals;
  int filled = 0;
  for (size_t i = 0; i < n; ++i) {
    if (s.tracked[i]) continue;
    detail::gather(s.neighbours[i], s.tracked, s.reference, s.position, s.reference, pts, vals);
    cv::Point2f d = global;
    if (!pts.empty()) detail::affine_at(s.reference[i], pts, vals, d);
    const float bound = o.max_displacement_fraction * s.spacing[i];
    if (bound > 0.f && std::hypot(d.x, d.y) > bound) d = global;
    s.position[i] = s.reference[i] + d;
    ++filled;
  }
  return filled;
}

}  // namespace tactile::tracking
