// Local fits of the gel's motion about one marker from its neighbours' (affine, or quadratic where they surround it),
// shared by the tracking, consistency and fill stages. Private to tactile::tracking.
#pragma once

#include <opencv2/core/types.hpp>
#include <span>
#include <vector>

namespace tactile::tracking::detail {

/// Least-squares affine fit u(p) = a + B (p - centre) of vectors u_j given at points p_j; writes a (the fit at
/// centre). Fewer than 3 points or a degenerate (collinear) set: the mean. false if there is no point.
bool affine_at(cv::Point2f centre, std::span<const cv::Point2f> pts, std::span<const cv::Point2f> vals,
               cv::Point2f& out);

/// Like affine_at, with a quadratic model when there are at least 9 points that surround the centre and determine it
/// well (its variance gain at the centre at most 10): the gel's deformation around a contact is smooth but not affine
/// over two spacings. scale: the points' typical spacing (conditioning).
bool local_fit_at(cv::Point2f centre, std::span<const cv::Point2f> pts, std::span<const cv::Point2f> vals, float scale,
                  cv::Point2f& out);

/// The markers of nb marked in ok (empty: all): their reference positions in pts and a[j] - b[j] in vals.
void gather(const std::vector<int>& nb, std::span<const uint8_t> ok, std::span<const cv::Point2f> ref,
            std::span<const cv::Point2f> a, std::span<const cv::Point2f> b, std::vector<cv::Point2f>& pts,
            std::vector<cv::Point2f>& vals);

/// The median of v (0 for none); reorders v.
float median_of(std::vector<float>& v);

inline float dist(cv::Point2f a, cv::Point2f b) { return std::hypot(a.x - b.x, a.y - b.y); }

}  // namespace tactile::tracking::detail
