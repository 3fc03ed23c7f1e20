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
  if (interpolator_version_ != tracker_.marker_set_version()) {
    const auto ref = tracker_.reference();
    if (interpolator_version_ != 0 && reference_version_ == tracker_.reference_version()) {
      // The same reference with markers adopted into it (appended): the weights extended, not rebuilt.
      interpolator_ = interpolator_.extended(ref);
    } else {
      if (!options_.grid) grid_ = GridSpec::inset(tracker_.image_size());
      interpolator_ = FieldInterpolator(ref, {}, *grid_, options_.interpolation);
    }
    interpolator_version_ = tracker_.marker_set_version();
    reference_version_ = tracker_.reference_version();
    known_.assign(tracker_.reference().size(), 1);
  }
  // The field is the spline through the markers measured in this frame: tracked ones that agree with their
  // neighbours. Filled markers and those the consistency check replaced are left to the spline (their
  // tracker estimates, local affine or quadratic fits of their neighbours, were measured to be worse: 640x480
  // field RMSE 1.19 -> 1.08 px, docs/tracking.md). Covered: the positions and this mask are held, so is the field.
  const auto trk = tracker_.tracked();
  const auto pos = tracker_.positions();
  const auto fpos = tracker_.field_positions();
  if (known_.size() != trk.size()) known_.assign(trk.size(), 1);
  if (out.stats.status != TrackingStatus::Covered) {
    for (size_t i = 0; i < trk.size(); ++i) known_[i] = trk[i] && fpos[i] == pos[i];
  }
  interpolator_.apply(fpos, known_, out.field);
}

}  // namespace tactile::tracking
