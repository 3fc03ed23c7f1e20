#include "tactile/tracking/detection.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "tactile/core/error.hpp"

namespace tactile::tracking {

void DetectionOptions::validate() const {
  const auto bad = [](const std::string& w) { throw InvalidInput("detection options: " + w); };
  if (!(min_ncc > 0.f && min_ncc < 1.f)) bad("min_ncc " + std::to_string(min_ncc) + " must be in (0, 1)");
  if (!std::isfinite(min_contrast)) bad("min_contrast is not finite");
  if (!(scale_step > 1.01f && scale_step < 3.f)) bad("scale_step " + std::to_string(scale_step) + " must be 1.01..3");
  if (!(min_response >= 0.f && std::isfinite(min_response))) bad("min_response must be >= 0");
  if (!(separation > 0.f && separation < 10.f)) bad("separation " + std::to_string(separation) + " must be 0..10");
  if (!(radius_low > 0.f && radius_high > radius_low && radius_high < 10.f)) {
    bad("radius_low / radius_high " + std::to_string(radius_low) + " / " + std::to_string(radius_high) +
        " must satisfy 0 < low < high < 10");
  }
}

cv::Mat marker_image(const cv::Mat& grey, Polarity polarity) {
  if (polarity == Polarity::Dark) return grey;
  cv::Mat inv;
  cv::bitwise_not(grey, inv);
  return inv;
}

PaddedFrame::PaddedFrame(const cv::Mat& grey, float max_radius)
    // Far enough for the localiser's windows (1.6 radii of template, the fit's window, the hill-climb's steps).
    : pad(static_cast<int>(std::ceil(2.0f * std::max(1.f, max_radius))) + 4), size(grey.size()) {
  cv::copyMakeBorder(grey, image, pad, pad, pad, pad, cv::BORDER_REPLICATE);
}

std::optional<Detection> PaddedFrame::refine(const MarkerDetector& loc, cv::Point2f p, float search, float r,
                                             bool relaxed) const {
  const cv::Point2f off(static_cast<float>(pad), static_cast<float>(pad));
  auto d = loc.refine(image, p + off, search, r, relaxed);
  if (!d) return d;
  d->position -= off;
  const cv::Point2f q = d->position;
  if (!(q.x >= -0.5f && q.y >= -0.5f && q.x <= static_cast<float>(size.width) - 0.5f &&
        q.y <= static_cast<float>(size.height) - 0.5f)) {
    return std::nullopt;
  }
  return d;
}

namespace {

// Per-scale maxima of the scale-normalised Laplacian (positive on dark blobs), as (x, y, radius).
struct Blob {
  int x, y;
  float r;
};

// grey is padded by `pad` px on every side (blobs near the border are found too); blobs are returned in the padded
// image's coordinates, only those whose centre lies on the image itself (and inside gel, in image coordinates).
std::vector<Blob> laplacian_maxima(const cv::Mat& grey, int pad, const std::vector<float>& radii, float min_response,
                                   const GelRegion* gel) {
  cv::Mat f;
  grey.convertTo(f, CV_32F);
  std::vector<Blob> out;
  cv::Mat blur, lap, dil;
  for (float r : radii) {
    const double sigma = r / std::sqrt(2.0);
    cv::GaussianBlur(f, blur, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
    cv::Laplacian(blur, lap, CV_32F, 3, sigma * sigma, 0, cv::BORDER_REPLICATE);
    const int k = 2 * static_cast<int>(std::ceil(r)) + 1;
    cv::dilate(lap, dil, cv::getStructuringElement(cv::MORPH_RECT, {k, k}));
    for (int y = pad; y < grey.rows - pad; ++y) {
      const float* l = lap.ptr<float>(y);
      const float* d = dil.ptr<float>(y);
      for (int x = pad; x < grey.cols - pad; ++x) {
        if (l[x] < min_response || l[x] < d[x]) continue;
        if (gel && !gel->contains(cv::Point2f(static_cast<float>(x - pad), static_cast<float>(y - pad)))) continue;
        out.push_back({x, y, r});
      }
    }
  }
  return out;
}

// One candidate per blob: the better scored of any two closer than separation x the larger radius.
std::vector<Candidate> unique_blobs(std::vector<Candidate> c, float separation) {
  std::sort(c.begin(), c.end(), [](const Candidate& a, const Candidate& b) { return a.quality() > b.quality(); });
  std::vector<Candidate> kept;
  for (const auto& k : c) {
    bool dup = false;
    for (const auto& u : kept) {
      const float d = std::hypot(u.detection.position.x - k.detection.position.x,
                                 u.detection.position.y - k.detection.position.y);
      if (d < separation * std::max(u.scale, k.scale)) {
        dup = true;
        break;
      }
    }
    if (!dup) kept.push_back(k);
  }
  return kept;
}

void check_grey(const cv::Mat& grey, const char* who) {
  if (grey.empty() || grey.type() != CV_8UC1) {
    throw InvalidInput(std::string(who) + ": image " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
                       " of type " + std::to_string(grey.type()) + " is not a non-empty 8-bit grey image");
  }
}

MarkerDetector with_thresholds(const MarkerDetector& base, float min_ncc, float min_contrast) {
  DetectorOptions o = base.options();
  o.min_ncc = min_ncc;
  o.min_contrast = min_contrast;
  return MarkerDetector(o);
}

std::vector<float> radii_between(float r_min, float r_max, float step) {
  std::vector<float> radii;
  for (float r = r_min; r <= r_max * 1.0001f; r *= step) radii.push_back(r);
  return radii;
}

}  // namespace

std::vector<Candidate> find_blobs(const cv::Mat& grey, float r_min, float r_max, const MarkerDetector& localiser,
                                  const DetectionOptions& options, const GelRegion* gel) {
  check_grey(grey, "find_blobs");
  options.validate();
  if (!(r_min >= 1.f && r_max >= r_min && std::isfinite(r_max))) {
    throw InvalidInput("find_blobs: radius range " + std::to_string(r_min) + ".." + std::to_string(r_max) +
                       " must satisfy 1 <= min <= max");
  }
  const MarkerDetector loc =
      with_thresholds(localiser, options.min_ncc, options.min_contrast > 0.f ? options.min_contrast : 8.f);
  const PaddedFrame frame(grey, r_max);
  const cv::Point2f off(static_cast<float>(frame.pad), static_cast<float>(frame.pad));
  std::vector<Candidate> scored;
  for (const Blob& b : laplacian_maxima(frame.image, frame.pad, radii_between(r_min, r_max, options.scale_step),
                                        options.min_response, gel)) {
    const cv::Point2f p = cv::Point2f(static_cast<float>(b.x), static_cast<float>(b.y)) - off;
    if (auto d = frame.refine(loc, p, std::max(1.f, 0.5f * b.r), b.r)) {
      if (std::hypot(d->position.x - p.x, d->position.y - p.y) > b.r) continue;
      scored.push_back({*d, b.r});
    }
  }
  return unique_blobs(std::move(scored), options.separation);
}

std::vector<Candidate> detect_markers(const cv::Mat& grey, const MarkerModel& model, const MarkerDetector& localiser,
                                      const DetectionOptions& options) {
  check_grey(grey, "detect_markers");
  options.validate();
  if (model.empty()) throw InvalidInput("detect_markers: the marker model is empty (calibrate the sensor first)");
  if (grey.size() != model.image_size) {
    throw InvalidInput("detect_markers: image " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
                       " is not the model's " + std::to_string(model.image_size.width) + "x" +
                       std::to_string(model.image_size.height) + " (scale the model first)");
  }
  const float min_contrast = options.min_contrast > 0.f ? options.min_contrast : model.min_contrast;
  const MarkerDetector loc = with_thresholds(localiser, options.min_ncc, min_contrast);
  const float r0 = std::max(1.f, options.radius_low * model.radius_min);
  const float r1 = std::max(r0, options.radius_high * model.radius_max);
  const GelRegion* gel = model.gel.polygon.empty() ? nullptr : &model.gel;
  const PaddedFrame frame(grey, r1);
  const cv::Point2f off(static_cast<float>(frame.pad), static_cast<float>(frame.pad));
  std::vector<Candidate> scored;
  for (const Blob& b : laplacian_maxima(frame.image, frame.pad, radii_between(r0, r1, options.scale_step),
                                        options.min_response, gel)) {
    const cv::Point2f p = cv::Point2f(static_cast<float>(b.x), static_cast<float>(b.y)) - off;
    const float expected = model.radius_at(p);
    if (b.r < options.radius_low * expected || b.r > options.radius_high * expected) continue;
    if (auto d = frame.refine(loc, p, std::max(1.f, 0.5f * b.r), b.r)) {
      if (std::hypot(d->position.x - p.x, d->position.y - p.y) > b.r) continue;
      Candidate c{*d, b.r};
      // Its measured size within what the model expects there and within the sizes markers have (a marker merged
      // with a dark spot of the scene is a larger blob, located off the marker's centre).
      const float r = c.radius();
      if (r < options.radius_low * expected || r > options.radius_high * expected) continue;
      if (options.model_range && (r < model.radius_min || r > model.radius_max)) continue;
      scored.push_back(c);
    }
  }
  return unique_blobs(std::move(scored), options.separation);
}

}  // namespace tactile::tracking
