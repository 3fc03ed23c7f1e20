#include "tactile/tracking/pipeline.hpp"

#include <algorithm>

namespace tactile::tracking {

Pipeline::Pipeline(PipelineOptions options)
    : options_(options), tracker_(options.tracker, options.detector), grid_(options.grid) {
  if (grid_) grid_->validate();
}

std::optional<GridSpec> Pipeline::grid() const { return grid_; }

FrameResult Pipeline::process(const cv::Mat& image) {
  FrameResult r;
  process(image, r);
  return r;
}

void Pipeline::process(const cv::Mat& image, FrameResult& out) {
  out.stats = tracker_.update(image);
  const auto zero = [&](const GridSpec& g) {
    if (out.field.rows != g.rows || out.field.cols != g.cols || out.field.dx.size() != out.field.size()) {
      out.field = Field(g.rows, g.cols);
    }
    std::fill(out.field.dx.begin(), out.field.dx.end(), 0.f);
    std::fill(out.field.dy.begin(), out.field.dy.end(), 0.f);
    out.field.bounds = g.bounds;
  };
  const bool measured = tracker_.has_reference() && out.stats.status != TrackingStatus::BadInput &&
                        out.stats.status != TrackingStatus::NoReference;
  if (!measured) {
    GridSpec g = grid_ ? *grid_ : GridSpec{};
    if (!grid_) {
      const cv::Size s = tracker_.image_size().width > 0 ? tracker_.image_size() : cv::Size(640, 480);
      g = GridSpec::inset(s, g.rows, g.cols);
    }
    zero(g);
    return;
  }
  if (interpolator_version_ != tracker_.reference_version()) {
    if (!options_.grid) grid_ = GridSpec::inset(tracker_.image_size());
    interpolator_ = FieldInterpolator(tracker_.reference(), {}, *grid_, options_.interpolation);
    interpolator_version_ = tracker_.reference_version();
  }
  interpolator_.apply(tracker_.field_positions(), out.field);
}

}  // namespace tactile::tracking
