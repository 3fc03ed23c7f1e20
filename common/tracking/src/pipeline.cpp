#include "tactile/tracking/pipeline.hpp"

#include <algorithm>
#include <cmath>

namespace tactile::tracking {

namespace {
TrackerOptions tracker_options(const PipelineOptions& o) {
  TrackerOptions t = o.tracker;
  if (!t.model && o.profile) t.model = o.profile->model;
  return t;
}
}  // namespace

Pipeline::Pipeline(PipelineOptions options)
    : options_(options),
      tracker_(tracker_options(options), options.detector),
      grid_(options.grid),
      support_(options.support) {
  if (grid_) grid_->validate();
  if (options_.profile) options_.profile->validate();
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
  const TrackingStatus st = out.stats.status;
  const bool measured = tracker_.has_reference() && st != TrackingStatus::BadInput && st != TrackingStatus::NoReference;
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
    if (!options_.grid) {
      const cv::Size s = tracker_.image_size();
      if (options_.profile && options_.profile->grid) {
        grid_ = GridSpec::from_bounds(options_.profile->scaled_to(s).grid.value());
      } else {
        grid_ = GridSpec::inset(s);
      }
    }
    interpolator_ = FieldInterpolator(tracker_.reference(), {}, *grid_, options_.interpolation);
    interpolator_version_ = tracker_.marker_set_version();
    known_.assign(tracker_.reference().size(), 1);
    held_ = Field();
  }
  // Covered and implausible frames: the last field is held (and an implausible one is not a measurement).
  if (st == TrackingStatus::Covered || st == TrackingStatus::Implausible) {
    if (held_.size() == 0) {
      zero(*grid_);
    } else {
      out.field = held_;
    }
    return;
  }
  // The field is the spline through the markers measured in this frame: tracked ones that agree with their
  // neighbours. Filled markers and those the consistency check replaced are left to the spline.
  const auto trk = tracker_.tracked();
  const auto pos = tracker_.positions();
  const auto fpos = tracker_.field_positions();
  const auto ref = tracker_.reference();
  if (known_.size() != trk.size()) known_.assign(trk.size(), 1);
  float largest = 0.f;
  for (size_t i = 0; i < trk.size(); ++i) {
    known_[i] = trk[i] && fpos[i] == pos[i];
    if (known_[i]) largest = std::max(largest, std::hypot(pos[i].x - ref[i].x, pos[i].y - ref[i].y));
  }
  interpolator_.apply(fpos, known_, out.field);
  support_.apply(out.field, ref, fpos, known_, tracker_.spacing());
  // Never beyond what the markers support: no cell larger than the largest measured displacement (a spline can
  // overshoot between sparse markers and extrapolates beyond their hull).
  const float cap = largest + 0.05f;
  for (size_t g = 0; g < out.field.size(); ++g) {
    const float m = std::hypot(out.field.dx[g], out.field.dy[g]);
    if (m > cap && m > 0.f) {
      out.field.dx[g] *= cap / m;
      out.field.dy[g] *= cap / m;
    }
  }
  held_ = out.field;
}

}  // namespace tactile::tracking
