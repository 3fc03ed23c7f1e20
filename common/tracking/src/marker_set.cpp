#include "tactile/tracking/marker_set.hpp"

#include <algorithm>
#include <cmath>

#include "local_fit.hpp"

namespace tactile::tracking {

std::string_view check_name(MarkerCheck c) {
  switch (c) {
    case MarkerCheck::Tracked: return "tracked";
    case MarkerCheck::Filled: return "filled";
    case MarkerCheck::Replaced: return "replaced";
    case MarkerCheck::Lost: return "lost";
    case MarkerCheck::Trusted: return "trusted";
    case MarkerCheck::Kept: return "kept";
  }
  return "tracked";
}

void MarkerSet::reset(std::vector<cv::Point2f> ref, std::vector<cv::Point2f> now, std::vector<float> r,
                      std::vector<float> c, float default_radius, int near, std::vector<float> edge) {
  const size_t n = ref.size();
  reference = std::move(ref);
  radius = r.size() == n ? std::move(r) : std::vector<float>(n, default_radius);
  contrast = c.size() == n ? std::move(c) : std::vector<float>(n, 0.f);
  edge_radius = edge.size() == n ? std::move(edge) : std::vector<float>(n, 0.f);
  edge_now.assign(n, 0.f);
  position = now.size() == n ? std::move(now) : reference;
  previous = position;
  field_position = position;
  tracked.assign(n, 1);
  was_tracked.assign(n, 1);
  weak.assign(n, 0);
  score.assign(n, 1.f);
  clean.assign(n, 0);
  checks.assign(n, {});
  this->near = near;
  build_neighbours();
}

void MarkerSet::append(cv::Point2f ref, cv::Point2f now, float r, float c, int near_count, float edge) {
  reference.push_back(ref);
  edge_radius.push_back(edge);
  edge_now.push_back(0.f);
  radius.push_back(r);
  contrast.push_back(c);
  position.push_back(now);
  previous.push_back(now);
  field_position.push_back(now);
  tracked.push_back(1);
  was_tracked.push_back(0);
  weak.push_back(0);
  score.push_back(1.f);
  clean.push_back(0);
  checks.push_back({});
  near = near_count;
  build_neighbours();
}

void MarkerSet::build_neighbours() {
  const size_t n = reference.size();
  const float default_radius = radius.empty() ? 1.f : radius.front();
  neighbours.assign(n, {});
  wide_neighbours.assign(n, {});
  spacing.assign(n, 0.f);
  std::vector<std::pair<float, int>> d;
  for (size_t i = 0; i < n; ++i) {
    d.clear();
    for (size_t j = 0; j < n; ++j) {
      if (j != i) d.emplace_back(detail::dist(reference[i], reference[j]), static_cast<int>(j));
    }
    const size_t k = std::min(d.size(), static_cast<size_t>(2 * near));
    std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
    for (size_t q = 0; q < k; ++q) {
      if (q < static_cast<size_t>(near)) neighbours[i].push_back(d[q].second);
      wide_neighbours[i].push_back(d[q].second);
    }
    spacing[i] = k > 0 ? d[0].first : 0.f;
  }
  std::vector<float> s = spacing;
  median_spacing = detail::median_of(s);
  if (!(median_spacing > 0.f)) median_spacing = 8.f * default_radius;
  // A marker's spacing stays within half and twice the median (a marker beside a hole, a pair of close rim markers).
  for (auto& v : spacing) v = std::clamp(v, 0.5f * median_spacing, 2.f * median_spacing);
}

}  // namespace tactile::tracking
