#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "tactile/core/error.hpp"
#include "tactile/tracking/grid.hpp"
#include "tactile/tracking/visualize.hpp"

using namespace tactile;
using namespace tactile::tracking;

namespace {
Field uniform(float dx, float dy) {
  Field f(30, 30);
  f.bounds = GridSpec::inset({640, 480}).bounds;
  std::fill(f.dx.begin(), f.dx.end(), dx);
  std::fill(f.dy.begin(), f.dy.end(), dy);
  return f;
}
cv::Vec3b hsv_at(const cv::Mat& bgr, int y, int x) {
  cv::Mat px(1, 1, CV_8UC3, bgr.at<cv::Vec3b>(y, x)), hsv;
  cv::cvtColor(px, hsv, cv::COLOR_BGR2HSV);
  return hsv.at<cv::Vec3b>(0, 0);
}
}  // namespace

TEST(Hsv, HueIsDirectionValueIsMagnitude) {
  const cv::Mat right = field_to_hsv(uniform(2, 0), {4.f});
  EXPECT_EQ(right.size(), cv::Size(300, 300));
  EXPECT_EQ(right.type(), CV_8UC3);
  const auto r = right.at<cv::Vec3b>(150, 150);
  EXPECT_GT(r[2], 120);  // +x is red (BGR)
  EXPECT_LT(r[1], 10);
  EXPECT_NEAR(hsv_at(right, 150, 150)[2], 128, 2);  // value = 2/4
  const auto down = hsv_at(field_to_hsv(uniform(0, 3), {3.f}), 10, 10);
  EXPECT_NEAR(down[0], 45, 1);  // 90 deg -> OpenCV hue 45
  EXPECT_NEAR(down[1], 255, 1);
  EXPECT_NEAR(down[2], 255, 1);
  const auto left = hsv_at(field_to_hsv(uniform(-1, 0)), 10, 10);
  EXPECT_NEAR(left[0], 90, 1);  // 180 deg, auto-normalised to full value
  EXPECT_NEAR(left[2], 255, 1);
  float h = 0, v = 0;
  hsv_of(0, -1, 2, h, v);
  EXPECT_FLOAT_EQ(h, 270.f);
  EXPECT_FLOAT_EQ(v, 0.5f);
}

TEST(Hsv, ZeroAndNonFiniteAreBlackAndBadFieldsThrow) {
  const cv::Mat z = field_to_hsv(uniform(0, 0));
  EXPECT_EQ(cv::countNonZero(z.reshape(1)), 0);
  Field f = uniform(1, 1);
  f.dx[0] = NAN;
  const cv::Mat img = field_to_hsv(f, {1.f, {30, 30}, true});
  EXPECT_EQ(img.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
  f.dx.pop_back();
  EXPECT_THROW(field_to_hsv(f), InvalidInput);
  EXPECT_THROW(field_to_hsv(uniform(1, 1), {1.f, {-5, 10}}), InvalidInput);
}

TEST(Overlay, ArrowsAndMarkersDrawOnGreyAndBgr) {
  cv::Mat grey(480, 640, CV_8UC1, cv::Scalar(0));
  draw_field_arrows(grey, uniform(3, 0), {5.f, 3});
  EXPECT_EQ(grey.type(), CV_8UC3);
  EXPECT_GT(cv::countNonZero(grey.reshape(1)), 100);
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(0, 0, 0));
  std::vector<cv::Point2f> pts = {{50, 50}, {100, 100}};
  std::vector<uint8_t> ok = {1, 0};
  draw_markers(img, pts, ok, pts);
  EXPECT_GT(img.at<cv::Vec3b>(50, 53)[1], 0);    // green: tracked
  EXPECT_GT(img.at<cv::Vec3b>(100, 103)[2], 0);  // red: filled
  cv::Mat empty;
  EXPECT_THROW(draw_markers(empty, pts), InvalidInput);
}
