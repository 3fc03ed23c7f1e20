#include "tactile/tracking/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "local_fit.hpp"
#include "tactile/core/error.hpp"

namespace tactile::tracking {

using detail::dist;

std::string_view status_name(TrackingStatus s) {
  switch (s) {
    case TrackingStatus::NoReference: return "no_reference";
    case TrackingStatus::Ok: return "ok";
    case TrackingStatus::Covered: return "covered";
    case TrackingStatus::Jump: return "jump";
    case TrackingStatus::BadInput: return "bad_input";
    case TrackingStatus::Implausible: return "implausible";
  }
  return "bad_input";
}

void TrackerOptions::validate() const {
  const auto bad = [](const std::string& what) { throw InvalidInput("tracker options: " + what); };
  if (model) model->validate();
  if (calibration_frames < 1 || calibration_frames > 1000) bad("calibration_frames must be 1..1000");
  if (!(covered_fraction >= 0.f && covered_fraction < 1.f)) bad("covered_fraction must be in [0, 1)");
  if (!(reacquire_fraction >= 0.f && reacquire_fraction <= 1.f)) bad("reacquire_fraction must be 0..1");
  if (!(jump_fraction > 0.f && std::isfinite(jump_fraction))) bad("jump_fraction must be > 0");
  if (!(implausible_fraction > 0.f && implausible_fraction <= 1.f)) bad("implausible_fraction must be in (0, 1]");
  if (neighbours < 3 || neighbours > 24) bad("neighbours " + std::to_string(neighbours) + " must be 3..24");
  calibration.validate();
  reference.validate();
  tracking.validate();
  consistency.validate();
  fill.validate();
  adoption.validate();
  wide_search.validate();
}

MarkerTracker::MarkerTracker(TrackerOptions options, DetectorOptions localiser)
    : options_(std::move(options)), localiser_options_(localiser), localiser_(localiser) {
  options_.validate();
  adoption_ = Adoption(options_.adoption);
  wide_search_ = WideSearch(options_.wide_search);
  if (options_.model) {
    given_model_ = true;
    use_model(*options_.model);
  }
  stats_.message = given_model_ ? "taking reference" : "calibrating";
}

float MarkerTracker::marker_radius() const {
  if (set_.radius.empty()) return model_ ? model_->radius : 0.f;
  std::vector<float> r = set_.radius;
  return detail::median_of(r);
}

void MarkerTracker::use_model(MarkerModel m) {
  model_ = std::move(m);
  // The localiser's thresholds from the model: a marker tracked over a darker part of the scene keeps less contrast
  // than the calibration measured (FrameTrackingOptions::min_contrast_fraction).
  DetectorOptions lo = localiser_options_;
  lo.min_contrast = std::max(4.f, options_.tracking.min_contrast_fraction * model_->min_contrast);
  if (model_->blur_sigma > 0.f && lo.blur_sigma <= 0.f) lo.blur_sigma = model_->blur_sigma;
  localiser_ = MarkerDetector(lo);
  builder_.emplace(*model_, options_.reference, localiser_.options());
  collecting_ = true;
}

void MarkerTracker::request_reference() {
  collecting_ = true;
  if (builder_) builder_->restart();
  stats_.reference_frames_left = options_.reference.frames;
}

void MarkerTracker::request_calibration() {
  if (!given_model_) {
    model_.reset();
    builder_.reset();
    calibration_frames_.clear();
  }
  request_reference();
}

void MarkerTracker::set_reference(std::span<const cv::Point2f> reference, cv::Size image, float radius) {
  if (reference.empty()) throw InvalidInput("MarkerTracker::set_reference: no markers");
  if (image.width < 16 || image.height < 16) {
    throw InvalidInput("MarkerTracker::set_reference: image size " + std::to_string(image.width) + "x" +
                       std::to_string(image.height) + " is too small");
  }
  for (size_t i = 0; i < reference.size(); ++i) {
    if (!std::isfinite(reference[i].x) || !std::isfinite(reference[i].y)) {
      throw InvalidInput("MarkerTracker::set_reference: position of marker " + std::to_string(i) + " is not finite");
    }
  }
  std::vector<cv::Point2f> ref(reference.begin(), reference.end());
  const float spacing = median_spacing(ref);
  if (model_ && model_->image_size != image) use_model(model_->scaled_to(image));
  if (!model_) {
    // A model from the positions alone: their spacing, and the radius given (or a tenth of the spacing).
    MarkerModel m;
    m.image_size = image;
    m.radius = radius > 0.f ? radius : std::max(1.5f, 0.1f * spacing);
    m.radius_min = 0.7f * m.radius, m.radius_max = 1.3f * m.radius;
    m.radius_field = QuadraticField::constant(m.radius);
    m.spacing = std::max(spacing, 2.f * m.radius);
    m.sites = ref;
    m.contrast = 40.f, m.min_contrast = 12.f;
    use_model(m);
  }
  std::vector<float> radii;
  for (const auto& p : ref) radii.push_back(radius > 0.f ? radius : model_->radius_at(p));
  image_size_ = image;
  Reference r;
  r.positions = std::move(ref);
  r.radius = std::move(radii);
  r.quality.markers = static_cast<int>(r.positions.size());
  r.quality.expected = r.quality.markers;
  r.quality.coverage = gel_coverage(r.positions, *model_);
  install(r, cv::Mat());
}

bool MarkerTracker::ensure_model(const cv::Mat& grey) {
  if (model_) {
    if (model_->image_size == grey.size()) return true;
    if (has_reference() && !collecting_) return true;  // the size check of update() reports it
    try {
      use_model(model_->scaled_to(grey.size()));  // a profile of another size, or the sensor's size changed
      return true;
    } catch (const InvalidInput& e) {
      stats_ = TrackingStats{};
      stats_.status = TrackingStatus::BadInput;
      stats_.message = e.what();
      return false;
    }
  }
  if (!calibration_frames_.empty() && calibration_frames_.front().size() != grey.size()) calibration_frames_.clear();
  calibration_frames_.push_back(grey.clone());
  stats_ = TrackingStats{};
  stats_.status = TrackingStatus::NoReference;
  const int n = static_cast<int>(calibration_frames_.size());
  stats_.message = "calibrating (frame " + std::to_string(n) + " of " + std::to_string(options_.calibration_frames) +
                   ")";
  if (n < options_.calibration_frames) return false;
  try {
    const Calibration cal = calibrate(calibration_frames_, options_.calibration);
    calibration_frames_.clear();
    use_model(cal.model);
    stats_.message = "calibrated: " + describe(*model_);
  } catch (const InvalidInput& e) {
    // Nothing like markers in these frames (a covered sensor, no gel): try the next ones.
    calibration_frames_.clear();
    stats_.message = e.what();
  }
  return false;
}

TrackingStats MarkerTracker::update(const cv::Mat& image) {
  cv::Mat grey;
  try {
    grey = to_grey(image);
  } catch (const Error& e) {
    stats_.status = TrackingStatus::BadInput;
    stats_.message = e.what();
    return stats_;
  }
  if (grey.cols < 16 || grey.rows < 16) {
    stats_.status = TrackingStatus::BadInput;
    stats_.message = "image " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) + " is too small";
    return stats_;
  }
  if (!collecting_ && grey.size() != image_size_) {
    stats_.status = TrackingStatus::BadInput;
    stats_.message = "image " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
                     " differs from the reference's " + std::to_string(image_size_.width) + "x" +
                     std::to_string(image_size_.height) + " (request a new reference to change size)";
    return stats_;
  }
  if (!ensure_model(grey)) return stats_;
  const cv::Mat marker = marker_image(grey, model_->polarity);
  const PaddedFrame frame(marker, 1.2f * model_->radius_max);
  if (collecting_) {
    stats_ = TrackingStats{};
    if (builder_->add(frame)) {
      image_size_ = grey.size();
      install(builder_->result(), marker);
      stats_.status = TrackingStatus::Ok;
      stats_.tracked = stats_.expected = static_cast<int>(set_.size());
      stats_.reference = quality_;
      if (quality_.poor) stats_.message = "reference " + quality_.summary();
      return stats_;
    }
    stats_.status = TrackingStatus::NoReference;
    stats_.message = builder_->status();
    stats_.reference_frames_left = builder_->frames_left();
    return stats_;
  }
  track(frame);
  return stats_;
}

void MarkerTracker::install(const Reference& r, const cv::Mat& marker_grey) {
  set_.reset(r.positions, r.current, r.radius, r.contrast, model_->radius, options_.neighbours, r.edge_radius);
  quality_ = r.quality;
  collecting_ = false;
  ++reference_version_;
  ++marker_set_version_;
  adoption_.reset(set_, *model_);
  wide_search_.reset();
  // The markers' edge blur for the sub-pixel fit, measured on them unless the model or the options give it.
  if (localiser_options_.blur_sigma <= 0.f && model_->blur_sigma <= 0.f && !marker_grey.empty()) {
    const float blur = localiser_.estimate_blur(marker_grey, set_.reference, marker_radius());
    if (blur > 0.f) localiser_.set_blur_sigma(blur);
  }
}

bool MarkerTracker::reacquire(const PaddedFrame& frame, std::span<const cv::Point2f> predicted, cv::Point2f& shift) {
  // A whole-frame detection voted against the predictions: the shift most detections agree on.
  const cv::Mat view = frame.image(cv::Rect(frame.pad, frame.pad, frame.size.width, frame.size.height));
  const auto dets = detect_markers(view, *model_, localiser_, options_.reference.detection);
  if (dets.size() < static_cast<size_t>(options_.reference.min_markers)) return false;
  const int range = static_cast<int>(std::ceil(1.5f * set_.median_spacing));
  const int side = 2 * range + 1;
  std::vector<int> hist(static_cast<size_t>(side * side), 0);
  for (const auto& p : predicted) {
    for (const auto& d : dets) {
      const int bx = static_cast<int>(std::lround(d.detection.position.x - p.x)) + range;
      const int by = static_cast<int>(std::lround(d.detection.position.y - p.y)) + range;
      if (bx >= 0 && by >= 0 && bx < side && by < side) ++hist[static_cast<size_t>(by * side + bx)];
    }
  }
  int best = 0, bx = range, by = range;
  for (int y = 1; y + 1 < side; ++y) {
    for (int x = 1; x + 1 < side; ++x) {
      int s = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) s += hist[static_cast<size_t>((y + dy) * side + x + dx)];
      if (s > best) best = s, bx = x, by = y;
    }
  }
  if (best < options_.reference.min_markers) return false;
  shift = {static_cast<float>(bx - range), static_cast<float>(by - range)};
  return std::hypot(shift.x, shift.y) > 1.f;
}

void MarkerTracker::track(const PaddedFrame& frame) {
  const size_t n = set_.size();
  const MarkerSet before = set_;
  std::vector<cv::Point2f> predicted = predict(set_);
  FrameTrackingCounts counts = track_markers(frame, set_, predicted, localiser_, options_.tracking);
  TrackingStatus status = TrackingStatus::Ok;
  std::string message;
  if (static_cast<float>(counts.found) < options_.reacquire_fraction * static_cast<float>(n)) {
    cv::Point2f shift;
    if (reacquire(frame, predicted, shift)) {
      MarkerSet alt = before;
      std::vector<cv::Point2f> shifted = predicted;
      for (auto& p : shifted) p += shift;
      const FrameTrackingCounts c2 = track_markers(frame, alt, shifted, localiser_, options_.tracking);
      if (c2.found > counts.found) {
        set_ = std::move(alt);
        counts = c2;
        status = TrackingStatus::Jump;
        char b[96];
        std::snprintf(b, sizeof b, "marker set jumped by (%.1f, %.1f) px", shift.x, shift.y);
        message = b;
      }
    }
  }
  const int beyond = drop_beyond_reach(set_, options_.consistency);
  const int found = counts.found - beyond;
  stats_ = TrackingStats{};
  stats_.expected = static_cast<int>(n);
  stats_.reference = quality_;
  if (static_cast<float>(found) < options_.covered_fraction * static_cast<float>(n)) {
    // Covered (or a scene that hides the markers): positions and the last field held, searched again next frame.
    set_.position = before.position;
    set_.previous = before.position;
    std::fill(set_.tracked.begin(), set_.tracked.end(), 0);
    set_.field_position = before.field_position;
    set_.checks.assign(n, {MarkerCheck::Filled, 0.f, 0.f});
    stats_.status = TrackingStatus::Covered;
    stats_.tracked = found;
    stats_.filled = static_cast<int>(n);
    stats_.message = "only " + std::to_string(found) + " of " + std::to_string(n) + " markers visible";
    return;
  }
  std::vector<float> steps;
  for (size_t i = 0; i < n; ++i) {
    if (set_.tracked[i]) steps.push_back(dist(set_.position[i], set_.previous[i]));
  }
  stats_.median_step = detail::median_of(steps);
  if (status == TrackingStatus::Ok && stats_.median_step > options_.jump_fraction * set_.median_spacing) {
    status = TrackingStatus::Jump;
    char b[64];
    std::snprintf(b, sizeof b, "median marker step %.1f px", stats_.median_step);
    message = b;
  }
  fill_missing(set_, options_.fill);
  if (status == TrackingStatus::Jump) set_.previous = set_.position;  // a jump is no velocity to extrapolate
  const ConsistencyCounts cc = check_consistency(set_, options_.consistency);
  verify_far_tracks(frame, set_, localiser_, options_.consistency);
  const int wide = status == TrackingStatus::Ok ? wide_search_.update(frame, set_, localiser_) : 0;
  const int tracked = found - cc.lost + wide;
  const int unlike = counts.gated + cc.lost + beyond;
  if (status == TrackingStatus::Ok &&
      static_cast<float>(unlike) > options_.implausible_fraction * static_cast<float>(counts.found)) {
    // Most finds disagree with their neighbours: not the motion of a gel (a frame torn by the camera, a flash).
    status = TrackingStatus::Implausible;
    message = std::to_string(unlike) + " of " + std::to_string(counts.found) + " markers moved unlike their neighbours";
  }
  if (status == TrackingStatus::Ok && adoption_.update(frame, set_, localiser_) > 0) {
    ++marker_set_version_;
    stats_.expected = static_cast<int>(set_.size());
    // The reference's quality as it stands now: a poor one completed by adoption is no longer poor.
    quality_.markers = static_cast<int>(set_.size());
    quality_.coverage = gel_coverage(set_.reference, *model_);
    const auto& ro = options_.reference;
    quality_.poor = (quality_.expected > 0 && static_cast<float>(quality_.markers) <
                                                  ro.min_share * static_cast<float>(quality_.expected)) ||
                    quality_.coverage < ro.min_coverage;
    stats_.reference = quality_;
  }
  stats_.status = status;
  stats_.message = std::move(message);
  if (stats_.message.empty() && quality_.poor) stats_.message = "reference " + quality_.summary();
  stats_.outliers = cc.outliers;
  stats_.tracked = tracked;
  stats_.filled = static_cast<int>(n) - tracked;
}

}  // namespace tactile::tracking
