#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>

namespace tactile::sim::detail {
namespace {

using Rng = std::mt19937_64;

double uni(Rng& r, double a, double b) { return std::uniform_real_distribution<double>(a, b)(r); }
int uni_int(Rng& r, int a, int b) { return std::uniform_int_distribution<int>(a, b)(r); }

cv::Scalar random_colour(Rng& r) {
  const double kind = uni(r, 0, 1);
  if (kind < 0.45) {  // greys: metal, plastic, walls
    const double g = uni(r, 15, 245);
    return {g + uni(r, -10, 10), g + uni(r, -10, 10), g + uni(r, -10, 10)};
  }
  if (kind < 0.8) {  // muted colours
    return {uni(r, 30, 220), uni(r, 30, 220), uni(r, 30, 220)};
  }
  // saturated: toys, labels, cables
  cv::Scalar c{uni(r, 0, 80), uni(r, 0, 80), uni(r, 0, 80)};
  c[uni_int(r, 0, 2)] = uni(r, 160, 255);
  return c;
}

void texture_fill(cv::Mat& img, const cv::Mat& mask, const ObjectProps& o, double ppm, Rng& rng) {
  const cv::Scalar base = o.colour;
  const cv::Scalar dark = base * 0.35;
  const cv::Scalar light = cv::Scalar(std::min(255.0, base[0] * 1.3 + 40), std::min(255.0, base[1] * 1.3 + 40),
                                      std::min(255.0, base[2] * 1.3 + 40));
  img.setTo(base, mask);
  cv::Mat pattern(img.size(), CV_8UC1, cv::Scalar(0));
  const int w = img.cols, h = img.rows;
  switch (o.texture) {
    case Texture::Plain: break;
    case Texture::Stripes: {
      const double period = 2.5 * ppm;
      for (double x = -h; x < w + h; x += period) {
        cv::line(pattern, {static_cast<int>(x), 0}, {static_cast<int>(x + h * 0.5), h}, cv::Scalar(255),
                 std::max(1, static_cast<int>(period * 0.4)), cv::LINE_AA);
      }
      break;
    }
    case Texture::Checker: {
      const int cell = std::max(2, static_cast<int>(3.0 * ppm));
      for (int y = 0; y < h; y += cell)
        for (int x = 0; x < w; x += cell)
          if (((x / cell) + (y / cell)) % 2 == 0) cv::rectangle(pattern, {x, y, cell, cell}, cv::Scalar(255), -1);
      break;
    }
    case Texture::Dots: {
      const double step = 3.0 * ppm;
      for (double y = step * 0.5; y < h; y += step)
        for (double x = step * 0.5; x < w; x += step)
          cv::circle(pattern, {static_cast<int>(x), static_cast<int>(y)}, std::max(1, static_cast<int>(0.7 * ppm)),
                     cv::Scalar(255), -1, cv::LINE_AA);
      break;
    }
    case Texture::Noise: {
      cv::Mat n(std::max(2, h / 8), std::max(2, w / 8), CV_8UC1);
      cv::RNG cvr(o.seed * 977 + 3);
      cvr.fill(n, cv::RNG::UNIFORM, 0, 255);
      cv::resize(n, pattern, img.size(), 0, 0, cv::INTER_CUBIC);
      break;
    }
    case Texture::Print: {
      for (int i = 0; i < 40; ++i) {
        const int x = uni_int(rng, 0, w), y = uni_int(rng, 0, h);
        const int ww = static_cast<int>(uni(rng, 0.3, 1.5) * ppm), hh = static_cast<int>(uni(rng, 0.5, 1.2) * ppm);
        cv::rectangle(pattern, {x, y, ww, hh}, cv::Scalar(255), -1);
      }
      break;
    }
  }
  if (o.texture == Texture::Plain) return;
  cv::Mat masked;
  cv::bitwise_and(pattern, mask, masked);
  const bool light_pattern = (o.seed % 2) == 0 || o.texture == Texture::Noise;
  if (o.texture == Texture::Noise) {
    // Blend continuously between dark and light.
    for (int y = 0; y < h; ++y) {
      auto* p = img.ptr<cv::Vec3b>(y);
      const auto* m = mask.ptr<uint8_t>(y);
      const auto* t = pattern.ptr<uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        if (!m[x]) continue;
        const double a = t[x] / 255.0;
        for (int c = 0; c < 3; ++c) p[x][c] = cv::saturate_cast<uint8_t>(dark[c] * (1 - a) + light[c] * a);
      }
    }
  } else {
    img.setTo(light_pattern ? light : dark, masked);
  }
}

// Shading of a curved surface: brighter in the middle, darker toward the silhouette.
void shade(cv::Mat& img, const cv::Mat& mask, double strength) {
  cv::Mat dist;
  cv::distanceTransform(mask, dist, cv::DIST_L2, 3);
  double mx = 0;
  cv::minMaxLoc(dist, nullptr, &mx);
  if (mx <= 0) return;
  for (int y = 0; y < img.rows; ++y) {
    auto* p = img.ptr<cv::Vec3b>(y);
    const auto* d = dist.ptr<float>(y);
    for (int x = 0; x < img.cols; ++x) {
      const double t = std::sqrt(std::min(1.0, d[x] / mx));
      const double g = 1.0 - strength + strength * (0.4 + 0.6 * t) * 1.25;
      for (int c = 0; c < 3; ++c) p[x][c] = cv::saturate_cast<uint8_t>(p[x][c] * g);
    }
  }
}

}  // namespace

cv::Mat make_background(int width, int height, double scale, uint64_t seed, bool cluttered) {
  cv::Mat img(height, width, CV_8UC3);
  Rng rng(seed * 0x2545F4914F6CDD1Dull + 99);
  if (!cluttered) {
    for (int y = 0; y < height; ++y) img.row(y).setTo(cv::Scalar::all(120 + 20.0 * y / height));
    return img;
  }
  // Room: a vertical gradient between two colours.
  const cv::Scalar top = random_colour(rng), bottom = random_colour(rng);
  for (int y = 0; y < height; ++y) {
    const double t = static_cast<double>(y) / height;
    img.row(y).setTo(top * (1 - t) + bottom * t);
  }
  const double area = static_cast<double>(width) * height;
  const int n_big = static_cast<int>(area / (60000.0 * scale * scale)) + 6;
  for (int i = 0; i < n_big; ++i) {
    const cv::Scalar c = random_colour(rng);
    const int kind = uni_int(rng, 0, 5);
    const cv::Point p0(uni_int(rng, -width / 8, width), uni_int(rng, -height / 8, height));
    const int sx = static_cast<int>(uni(rng, 0.05, 0.35) * width), sy = static_cast<int>(uni(rng, 0.05, 0.35) * height);
    switch (kind) {
      case 0:
      case 1: {  // boxes, robot links (rotated rectangles)
        const cv::RotatedRect rr(p0, cv::Size2f(static_cast<float>(sx), static_cast<float>(sy)),
                                 static_cast<float>(uni(rng, 0, 180)));
        cv::Point2f pts[4];
        rr.points(pts);
        std::vector<cv::Point> poly(pts, pts + 4);
        cv::fillConvexPoly(img, poly, c, cv::LINE_AA);
        if (uni(rng, 0, 1) < 0.5) cv::polylines(img, poly, true, c * 0.4, std::max(1, static_cast<int>(3 * scale)), cv::LINE_AA);
        break;
      }
      case 2: cv::circle(img, p0, std::max(3, sx / 3), c, -1, cv::LINE_AA); break;
      case 3: {  // cables, table edges
        const cv::Point p1(uni_int(rng, 0, width), uni_int(rng, 0, height));
        cv::line(img, p0, p1, c, std::max(2, static_cast<int>(uni(rng, 3, 25) * scale)), cv::LINE_AA);
        break;
      }
      case 4: {  // shelves, books: stripes
        const int n = uni_int(rng, 3, 8);
        const int w = std::max(2, sx / n);
        for (int k = 0; k < n; ++k)
          cv::rectangle(img, {p0.x + k * w, p0.y, w - std::max(1, w / 5), sy}, random_colour(rng), -1);
        break;
      }
      default: {  // irregular blobs
        std::vector<cv::Point> poly;
        const int n = uni_int(rng, 5, 9);
        for (int k = 0; k < n; ++k) {
          const double a = 2 * std::numbers::pi * k / n;
          const double r = uni(rng, 0.4, 1.0) * sx * 0.5;
          poly.emplace_back(p0.x + static_cast<int>(r * std::cos(a)), p0.y + static_cast<int>(r * std::sin(a)));
        }
        cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, c, cv::LINE_AA);
      }
    }
  }
  // Dark holes, screws and shadows: marker-like distractors; bright highlights.
  const int n_small = static_cast<int>(area / (9000.0 * scale * scale));
  for (int i = 0; i < n_small; ++i) {
    const cv::Point p(uni_int(rng, 0, width), uni_int(rng, 0, height));
    if (uni(rng, 0, 1) < 0.6) {
      cv::circle(img, p, std::max(1, static_cast<int>(uni(rng, 2, 9) * scale)), cv::Scalar::all(uni(rng, 5, 60)), -1,
                 cv::LINE_AA);
    } else {
      cv::circle(img, p, std::max(1, static_cast<int>(uni(rng, 2, 12) * scale)), cv::Scalar::all(uni(rng, 200, 255)), -1,
                 cv::LINE_AA);
    }
  }
  // Surfaces are not flat colour: a multi-scale texture (grain, stains, uneven light) over everything.
  cv::Mat tex(height, width, CV_32F, cv::Scalar(0));
  for (int octave = 0; octave < 4; ++octave) {
    const int cell = std::max(2, static_cast<int>((64 >> octave) * scale));
    cv::Mat n(height / cell + 2, width / cell + 2, CV_32F);
    cv::RNG cvr(seed * 131 + static_cast<uint64_t>(octave) + 1);
    cvr.fill(n, cv::RNG::NORMAL, 0.0, 1.0);
    cv::Mat up;
    cv::resize(n, up, cv::Size((n.cols) * cell, (n.rows) * cell), 0, 0, cv::INTER_CUBIC);
    tex += up(cv::Rect(0, 0, width, height)) * (14.0 / (1 + octave));
  }
  cv::Mat tex3;
  cv::merge(std::vector<cv::Mat>{tex, tex, tex}, tex3);
  cv::Mat imgf;
  img.convertTo(imgf, CV_32FC3);
  imgf += tex3;
  imgf.convertTo(img, CV_8UC3);
  // Behind the gel the scene is out of focus.
  const double sigma = 2.2 * scale;
  cv::GaussianBlur(img, img, cv::Size(0, 0), sigma);
  // Statistics of real footage: mean grey about 125, standard deviation about 60.
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  cv::Scalar mean, sd;
  cv::meanStdDev(grey, mean, sd);
  const double target_sd = uni(rng, 45, 70), target_mean = uni(rng, 110, 140);
  const double alpha = sd[0] > 1 ? target_sd / sd[0] : 1.0;
  img.convertTo(img, CV_8UC3, alpha, target_mean - alpha * mean[0]);
  return img;
}

cv::Mat make_object_sprite(const ObjectProps& o, double ppm, double blur_px) {
  Rng rng(o.seed * 31 + 5);
  const double r_vis = std::clamp(o.size_mm, 2.5, 9.0) * ppm;
  double half_w = r_vis, half_h = r_vis;
  switch (o.shape) {
    case ObjectShape::Cylinder:
      half_w = std::min(o.length_mm * 0.5, 17.0) * ppm;
      half_h = std::clamp(o.size_mm, 2.0, 8.0) * ppm;
      break;
    case ObjectShape::Edge:
      half_w = std::min(o.length_mm * 0.5, 17.0) * ppm;
      half_h = 7.0 * ppm;
      break;
    case ObjectShape::Cone: half_w = half_h = 5.0 * ppm; break;
    default: break;
  }
  const int pad = static_cast<int>(std::ceil(3 * blur_px)) + 2;
  const int side = 2 * (static_cast<int>(std::ceil(std::max(half_w, half_h))) + pad) + 1;
  const cv::Point c(side / 2, side / 2);
  cv::Mat mask(side, side, CV_8UC1, cv::Scalar(0));
  switch (o.shape) {
    case ObjectShape::Sphere: cv::circle(mask, c, static_cast<int>(r_vis), cv::Scalar(255), -1, cv::LINE_AA); break;
    case ObjectShape::Cylinder:
      cv::rectangle(mask, cv::Point(c.x - static_cast<int>(half_w), c.y - static_cast<int>(half_h)),
                    cv::Point(c.x + static_cast<int>(half_w), c.y + static_cast<int>(half_h)), cv::Scalar(255), -1);
      break;
    case ObjectShape::Edge:  // a face of the box on one side of the edge line (the line is y = 0)
      cv::rectangle(mask, cv::Point(c.x - static_cast<int>(half_w), c.y - static_cast<int>(0.15 * ppm)),
                    cv::Point(c.x + static_cast<int>(half_w), c.y + static_cast<int>(half_h)), cv::Scalar(255), -1);
      break;
    case ObjectShape::Flat: {
      const int r = static_cast<int>(r_vis);
      cv::rectangle(mask, cv::Point(c.x - r, c.y - r), cv::Point(c.x + r, c.y + r), cv::Scalar(255), -1);
      break;
    }
    case ObjectShape::Cone: cv::circle(mask, c, static_cast<int>(half_w), cv::Scalar(255), -1, cv::LINE_AA); break;
    case ObjectShape::Irregular: {
      std::vector<cv::Point> poly;
      const int n = 11;
      for (int k = 0; k < n; ++k) {
        const double a = 2 * std::numbers::pi * k / n;
        const double r = uni(rng, 0.65, 1.0) * r_vis;
        poly.emplace_back(c.x + static_cast<int>(r * std::cos(a)), c.y + static_cast<int>(r * std::sin(a)));
      }
      cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255), cv::LINE_AA);
      break;
    }
  }
  cv::Mat colour(side, side, CV_8UC3, cv::Scalar::all(0));
  texture_fill(colour, mask, o, ppm, rng);
  if (o.shape == ObjectShape::Sphere || o.shape == ObjectShape::Cylinder || o.shape == ObjectShape::Cone) {
    shade(colour, mask, 0.45);
  }
  if (o.shape == ObjectShape::Edge) {  // the edge itself catches the light
    cv::line(colour, cv::Point(c.x - static_cast<int>(half_w), c.y), cv::Point(c.x + static_cast<int>(half_w), c.y),
             cv::Scalar::all(235), std::max(1, static_cast<int>(0.4 * ppm)), cv::LINE_AA);
  }
  if (o.shape == ObjectShape::Cone) {
    cv::circle(colour, c, std::max(1, static_cast<int>(0.8 * ppm)), cv::Scalar::all(220), -1, cv::LINE_AA);
  }
  if (blur_px > 0.3) {
    cv::GaussianBlur(colour, colour, cv::Size(0, 0), blur_px);
    cv::GaussianBlur(mask, mask, cv::Size(0, 0), blur_px);
  }
  cv::Mat out;
  cv::Mat ch[4];
  cv::split(colour, ch);
  ch[3] = mask;
  cv::merge(ch, 4, out);
  return out;
}

cv::Mat make_finger_sprite(double ppm, uint64_t seed) {
  Rng rng(seed * 13 + 1);
  const double len = uni(rng, 16, 22) * ppm, wid = uni(rng, 12, 16) * ppm;
  // Pointing along +x, the tip 4 px from the right edge, the finger running off the left edge.
  const int w = static_cast<int>(len) + 8, h = static_cast<int>(wid) + 8;
  cv::Mat colour(h, w, CV_8UC3, cv::Scalar::all(0));
  cv::Mat mask(h, w, CV_8UC1, cv::Scalar(0));
  const cv::Point c(w - 4 - static_cast<int>(wid * 0.5), h / 2);
  const cv::Scalar skin{uni(rng, 95, 140), uni(rng, 130, 170), uni(rng, 185, 230)};
  cv::ellipse(mask, c, cv::Size(static_cast<int>(wid * 0.5), static_cast<int>(wid * 0.5)), 0, -90, 90, cv::Scalar(255),
              -1, cv::LINE_AA);
  cv::rectangle(mask, cv::Point(0, c.y - static_cast<int>(wid * 0.5)), cv::Point(c.x, c.y + static_cast<int>(wid * 0.5)),
                cv::Scalar(255), -1);
  colour.setTo(skin, mask);
  shade(colour, mask, 0.5);
  // Nail near the tip.
  cv::ellipse(colour, cv::Point(c.x - static_cast<int>(wid * 0.1), c.y),
              cv::Size(static_cast<int>(wid * 0.35), static_cast<int>(wid * 0.28)), 0, 0, 360,
              cv::Scalar(skin[0] + 30, skin[1] + 35, skin[2] + 20), -1, cv::LINE_AA);
  const double blur = 2.5 * ppm / 20.0 + 0.5;
  cv::GaussianBlur(colour, colour, cv::Size(0, 0), blur);
  cv::GaussianBlur(mask, mask, cv::Size(0, 0), blur);
  cv::Mat ch[4];
  cv::split(colour, ch);
  ch[3] = mask;
  cv::Mat out;
  cv::merge(ch, 4, out);
  return out;
}

MarkerSprites make_marker_sprites(double radius_px, double blur_px, const std::vector<double>& size_factors) {
  MarkerSprites s;
  s.size_classes = static_cast<int>(size_factors.size());
  double rmax = 0;
  for (double f : size_factors) rmax = std::max(rmax, f * radius_px);
  s.half = static_cast<int>(std::ceil(rmax + 3 * blur_px + 1));
  const int side = 2 * s.half + 1;
  constexpr int kSuper = 4;
  for (double f : size_factors) {
    const double r = f * radius_px;
    for (int fy = 0; fy < s.phases; ++fy) {
      for (int fx = 0; fx < s.phases; ++fx) {
        const double cx = s.half + static_cast<double>(fx) / s.phases, cy = s.half + static_cast<double>(fy) / s.phases;
        cv::Mat m(side, side, CV_32F, cv::Scalar(0));
        for (int y = 0; y < side; ++y) {
          for (int x = 0; x < side; ++x) {
            int in = 0;
            for (int sy = 0; sy < kSuper; ++sy)
              for (int sx = 0; sx < kSuper; ++sx) {
                const double px = x - 0.5 + (sx + 0.5) / kSuper - cx, py = y - 0.5 + (sy + 0.5) / kSuper - cy;
                in += px * px + py * py <= r * r;
              }
            // A painted dot: opaque core, a little thinner toward its rim.
            const double dd = std::hypot(x - cx, y - cy) / std::max(r, 1e-6);
            m.at<float>(y, x) = static_cast<float>(in) / (kSuper * kSuper) * static_cast<float>(1.0 - 0.15 * dd * dd);
          }
        }
        if (blur_px > 0.2) cv::GaussianBlur(m, m, cv::Size(0, 0), blur_px);
        cv::Mat u8;
        m.convertTo(u8, CV_8U, 255.0);
        s.masks.push_back(u8);
      }
    }
  }
  return s;
}

void blend_bgra(cv::Mat& dst, const cv::Mat& src, cv::Point tl, double opacity) {
  const cv::Rect r = cv::Rect(tl, src.size()) & cv::Rect(0, 0, dst.cols, dst.rows);
  if (r.empty() || opacity <= 0) return;
  const int op = static_cast<int>(std::lround(std::clamp(opacity, 0.0, 1.0) * 256));
  for (int y = r.y; y < r.y + r.height; ++y) {
    auto* d = dst.ptr<uint8_t>(y) + 3 * r.x;
    const auto* s = src.ptr<uint8_t>(y - tl.y) + 4 * (r.x - tl.x);
    for (int x = 0; x < r.width; ++x, d += 3, s += 4) {
      const int a = (s[3] * op) >> 8;
      if (a == 0) continue;
      d[0] = static_cast<uint8_t>(d[0] + (((s[0] - d[0]) * a) >> 8));
      d[1] = static_cast<uint8_t>(d[1] + (((s[1] - d[1]) * a) >> 8));
      d[2] = static_cast<uint8_t>(d[2] + (((s[2] - d[2]) * a) >> 8));
    }
  }
}

void add_light(cv::Mat& dst, const cv::Mat& src, cv::Point tl, double gain) {
  const cv::Rect r = cv::Rect(tl, src.size()) & cv::Rect(0, 0, dst.cols, dst.rows);
  if (r.empty() || gain == 0) return;
  const int g = static_cast<int>(std::lround(gain * 256));
  for (int y = r.y; y < r.y + r.height; ++y) {
    auto* d = dst.ptr<uint8_t>(y) + 3 * r.x;
    const auto* s = src.ptr<uint8_t>(y - tl.y) + (r.x - tl.x);
    for (int x = 0; x < r.width; ++x, d += 3, ++s) {
      if (*s == 0) continue;
      if (g > 0) {
        const int add = (*s * g) >> 8;
        for (int c = 0; c < 3; ++c) d[c] = static_cast<uint8_t>(std::min(255, d[c] + add));
      } else {
        const int f = 256 + ((*s * g) >> 8);  // 256 * (1 + gain * s/255) approx.
        for (int c = 0; c < 3; ++c) d[c] = static_cast<uint8_t>((d[c] * std::max(f, 0)) >> 8);
      }
    }
  }
}

}  // namespace tactile::sim::detail
