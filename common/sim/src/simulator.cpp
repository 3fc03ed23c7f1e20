#include "tactile/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "scene.hpp"
#include "tactile/core/error.hpp"
#include "tactile/sim/objects.hpp"

namespace tactile::sim {
namespace {

using Rng = std::mt19937_64;
// A marker pixel "has contrast" when the ink darkens it by at least this (grey levels, final image);
// a marker is visible when at least kMinSeenFraction of its footprint (ink-weighted) has contrast.
constexpr double kMinInkContrast = 18.0;
constexpr float kMinSeenFraction = 0.5f;
double uni(Rng& r, double a, double b) { return std::uniform_real_distribution<double>(a, b)(r); }

void check_range(double v, double lo, double hi, const char* what) {
  if (!(std::isfinite(v) && v >= lo && v <= hi)) {
    throw InvalidInput(std::string(what) + " = " + std::to_string(v) + " outside " + std::to_string(lo) + ".." +
                       std::to_string(hi));
  }
}

[[gnu::noinline]] void start_annotation(FrameTruth& t) {
  t.marker_contrast.assign(t.marker_px.size(), 0.f);
  t.marker_seen_fraction.assign(t.marker_px.size(), 0.f);
  t.marker_surround_dark.assign(t.marker_px.size(), 0.f);
}

// Truth annotation of marker m (the image is only read): how much its ink darkens the scene behind it in
// the final image before noise, c(x) = (scene(x) - ink) * gain with gain = ink opacity x vignetting x
// brightness, over the dot's footprint (mask >= 10 %), read from the frame before the dot is blended in.
// Out of line so that the renderer's own code is compiled exactly as before (the images stay bit-exact).
[[gnu::noinline]] void annotate_contrast(const cv::Mat& frame, const cv::Mat& mask, int x0, int y0, double gain,
                                         FrameTruth& t, size_t m) {
  // c(x) >= kMinInkContrast  <=>  the scene's B+G+R >= 56 (the ink's) + 3 kMinInkContrast / gain.
  const int thr_sum = static_cast<int>(std::ceil(56.0 + 3.0 * kMinInkContrast / std::max(gain, 1e-6)));
  double foot_w = 0, foot_c = 0, foot_seen = 0;
  int surround = 0, surround_dark = 0;
  for (int yy = std::max(0, -y0); yy < mask.rows && y0 + yy < frame.rows; ++yy) {
    const auto* d = frame.ptr<uint8_t>(y0 + yy);
    const auto* mk = mask.ptr<uint8_t>(yy);
    for (int xx = std::max(0, -x0); xx < mask.cols && x0 + xx < frame.cols; ++xx) {
      const uint8_t* px = d + 3 * (x0 + xx);
      const int sum = px[0] + px[1] + px[2];
      if (mk[xx] < 26) {  // the surround inside the sprite's patch
        ++surround;
        surround_dark += sum < thr_sum;
      } else {
        foot_w += mk[xx];
        foot_c += mk[xx] * static_cast<double>(sum - 56);
        if (sum >= thr_sum) foot_seen += mk[xx];
      }
    }
  }
  t.marker_contrast[m] = foot_w > 0 ? static_cast<float>(foot_c / foot_w / 3.0 * gain) : 0.f;
  t.marker_seen_fraction[m] = foot_w > 0 ? static_cast<float>(foot_seen / foot_w) : 0.f;
  t.marker_surround_dark[m] = surround > 0 ? static_cast<float>(surround_dark) / static_cast<float>(surround) : 0.f;
  // Visible: most of the dot has contrast against what is behind it. A dot over a scene as dark as its ink
  // (a hole, a black line, a shadow) shows nothing of itself there: no camera can see it.
  if (t.marker_seen_fraction[m] < kMinSeenFraction) t.marker_visible[m] = 0;
}

}  // namespace

RenderOptions RenderOptions::clean() {
  RenderOptions o;
  o.cluttered_background = false;
  o.background_speed_px = 0;
  o.show_object = false;
  o.finger_probability = 0;
  o.brightness_variation = 0;
  o.vignetting = 0;
  o.noise_sigma = 0;
  o.glare_probability = 0;
  o.missing_marker_rate = 0;
  o.shadow_probability = 0;
  return o;
}

RenderOptions RenderOptions::typical() { return RenderOptions{}; }

RenderOptions RenderOptions::preset(std::string_view name) {
  if (name == "clean") return clean();
  if (name == "typical") return typical();
  if (name == "worst") return worst();
  throw InvalidInput("render preset '" + std::string(name) + "' is not clean, typical or worst");
}

RenderOptions RenderOptions::worst() {
  RenderOptions o;
  o.background_speed_px = 3.0;
  o.finger_probability = 1.0;
  o.brightness_variation = 0.35;
  o.blur_sigma_px = 1.6;
  o.vignetting = 0.55;
  o.lens_k1 = -0.12;
  o.noise_sigma = 7.0;
  o.glare_probability = 0.6;
  o.missing_marker_rate = 0.02;
  o.shadow_probability = 0.6;
  return o;
}

void RenderOptions::validate() const {
  check_range(background_speed_px, 0, 50, "render.background_speed_px");
  check_range(finger_probability, 0, 1, "render.finger_probability");
  check_range(brightness_variation, 0, 0.8, "render.brightness_variation");
  check_range(blur_sigma_px, 0, 10, "render.blur_sigma_px");
  check_range(vignetting, 0, 0.95, "render.vignetting");
  check_range(lens_k1, -0.3, 0.3, "render.lens_k1");
  check_range(noise_sigma, 0, 50, "render.noise_sigma");
  check_range(glare_probability, 0, 1, "render.glare_probability");
  check_range(missing_marker_rate, 0, 0.5, "render.missing_marker_rate");
  check_range(shadow_probability, 0, 1, "render.shadow_probability");
  if (encoding != Encoding::Bgr8 && encoding != Encoding::Mono8)
    throw InvalidInput("render.encoding id " + std::to_string(static_cast<int>(encoding)) + " unknown");
}

void NoiseModel::validate() const {
  check_range(jitter_px, 0, 5, "noise.jitter_px");
  check_range(jitter_correlation, 0, 0.999, "noise.jitter_correlation");
  check_range(spike_rate, 0, 0.5, "noise.spike_rate");
  check_range(spike_px, 0, 20, "noise.spike_px");
}

void SimConfig::validate() const {
  sensor.validate();
  render.validate();
  noise.validate();
  gel.validate();
}

struct Simulator::Impl {
  SimConfig cfg;
  const SensorModel& sensor() const { return cfg.sensor; }
  double scale = 1.0;  // image width / 640
  double ppm = 20.0;

  // Geometry.
  std::vector<cv::Point2d> ref_mm;
  std::vector<cv::Point2f> ref_px;
  std::vector<cv::Point2d> grid_px;
  std::vector<cv::Point2d> grid_ref_mm;
  std::vector<std::vector<std::pair<int, float>>> grid_w;  // noise interpolation: marker, weight
  double lens_r = 1.0;

  // Gel and noise state.
  std::vector<cv::Point2d> u_mark, u_grid;  // current (relaxed) displacement, mm
  std::vector<cv::Point2d> jitter;           // px
  Rng rng;
  int index = 0;
  double time = 0;

  // Object.
  ObjectProps object;
  bool object_set = false;
  cv::Mat sprite_sharp, sprite_blur;
  double angle = 0;  // integrated rotation of the object, rad
  cv::Point2d obj_centre_mm{0, 0};
  bool ever_contact = false;
  double since_release = 1e9;

  // Scene.
  std::map<int, cv::Mat> bg_pool;
  const cv::Mat* bg = nullptr;
  cv::Point2d bg_off{0, 0}, bg_vel{0, 0};
  double bright_base = 1, bright_amp = 0, bright_period = 2, bright_phase = 0, bright_step_t = -1,
         bright_step = 0;
  bool glare = false;
  cv::Mat glare_sprite;
  cv::Point glare_tl;
  double glare_gain = 0;
  bool shadow = false;
  cv::Mat shadow_sprite;
  cv::Point2d shadow_pos, shadow_vel;
  double shadow_t0 = 0, shadow_t1 = 0;
  std::vector<uint8_t> missing;
  std::vector<uint8_t> size_class;
  std::vector<float> darkness;
  int n_fingers = 0;
  std::vector<cv::Mat> finger_sprites;
  std::vector<double> finger_angle;
  detail::MarkerSprites dots;
  cv::Mat vignette;  // CV_8UC3, 255 = no darkening
  cv::Mat noise_pos, noise_neg;
  cv::Mat contact_glow;  // CV_8UC1 unit blob
  cv::Mat frame, scratch;

  explicit Impl(SimConfig c) : cfg(std::move(c)) {
    cfg.validate();
    const auto& s = cfg.sensor;
    scale = s.width / 640.0;
    ppm = s.px_per_mm;
    lens_r = std::hypot(s.width * 0.5, s.height * 0.5);
    ref_mm = s.marker_reference_mm(1);
    ref_px.reserve(ref_mm.size());
    for (const auto& p : ref_mm) ref_px.push_back(to_image(p));
    grid_px = s.grid_points_px();
    for (const auto& g : grid_px) grid_ref_mm.push_back(s.px_to_mm(undistort(g)));
    // Noise reaches the grid the way a tracker's interpolation carries it: a Gaussian-weighted average
    // of the nearby markers' jitter.
    const double sig = 0.45 * std::min(s.marker_pitch_x_mm, s.marker_pitch_y_mm) * ppm;
    grid_w.resize(grid_px.size());
    for (size_t g = 0; g < grid_px.size(); ++g) {
      double total = 0;
      for (size_t m = 0; m < ref_px.size(); ++m) {
        const double dx = ref_px[m].x - grid_px[g].x, dy = ref_px[m].y - grid_px[g].y;
        const double d2 = dx * dx + dy * dy;
        if (d2 > 9 * sig * sig) continue;
        const double w = std::exp(-d2 / (2 * sig * sig));
        grid_w[g].push_back({static_cast<int>(m), static_cast<float>(w)});
        total += w;
      }
      for (auto& [m, w] : grid_w[g]) w = static_cast<float>(w / total);
    }
    if (cfg.render_images) {
      const double blur = cfg.render.blur_sigma_px * scale;
      dots = detail::make_marker_sprites(s.marker_radius_px, blur, {0.88, 1.0, 1.12});
      vignette.create(s.height, s.width, CV_8UC3);
      for (int y = 0; y < s.height; ++y) {
        auto* p = vignette.ptr<cv::Vec3b>(y);
        for (int x = 0; x < s.width; ++x) {
          const double r = std::hypot(x - (s.width - 1) * 0.5, y - (s.height - 1) * 0.5) / lens_r;
          const double g = 1.0 - cfg.render.vignetting * std::pow(r, 2.2);
          const auto v = cv::saturate_cast<uint8_t>(255.0 * g);
          p[x] = {v, v, v};
        }
      }
      Rng nr(cfg.seed * 977 + 11);
      std::normal_distribution<float> nd(0.f, static_cast<float>(cfg.render.noise_sigma));
      noise_pos.create(s.height + 64, s.width + 64, CV_8UC3);
      noise_neg.create(s.height + 64, s.width + 64, CV_8UC3);
      for (int y = 0; y < noise_pos.rows; ++y) {
        auto* pp = noise_pos.ptr<uint8_t>(y);
        auto* pn = noise_neg.ptr<uint8_t>(y);
        for (int x = 0; x < noise_pos.cols * 3; ++x) {
          const float v = nd(nr);
          pp[x] = cv::saturate_cast<uint8_t>(std::max(v, 0.f));
          pn[x] = cv::saturate_cast<uint8_t>(std::max(-v, 0.f));
        }
      }
      contact_glow.create(65, 65, CV_8UC1);
      for (int y = 0; y < 65; ++y)
        for (int x = 0; x < 65; ++x) {
          const double r2 = ((x - 32) * (x - 32) + (y - 32) * (y - 32)) / (16.0 * 16.0);
          contact_glow.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(255 * std::exp(-r2 * 0.5));
        }
    }
    set_object(objects(ObjectSet::Training).front());
    reset(cfg.seed);
  }

  cv::Point2d distort(cv::Point2d p) const {
    const double k = cfg.render.lens_k1;
    if (k == 0) return p;
    const cv::Point2d c((sensor().width - 1) * 0.5, (sensor().height - 1) * 0.5);
    const cv::Point2d q = (p - c) / lens_r;
    const double r2 = q.dot(q);
    return c + q * (1 + k * r2) * lens_r;
  }
  cv::Point2d undistort(cv::Point2d p) const {
    const double k = cfg.render.lens_k1;
    if (k == 0) return p;
    const cv::Point2d c((sensor().width - 1) * 0.5, (sensor().height - 1) * 0.5);
    const cv::Point2d qd = (p - c) / lens_r;
    cv::Point2d q = qd;
    for (int i = 0; i < 20; ++i) q = qd / (1 + k * q.dot(q));
    return c + q * lens_r;
  }
  cv::Point2f to_image(cv::Point2d mm) const {
    const cv::Point2d p = distort(sensor().mm_to_px(mm));
    return {static_cast<float>(p.x), static_cast<float>(p.y)};
  }

  void set_object(const ObjectProps& o) {
    o.validate();
    object = o;
    object_set = true;
    angle = 0;
    obj_cache = SpriteCache{};
    if (cfg.render_images && cfg.render.show_object) {
      sprite_sharp = detail::make_object_sprite(o, ppm, 0.8 * scale);
      sprite_blur = detail::make_object_sprite(o, ppm, 6.0 * scale);
    }
  }

  const cv::Mat& background(int idx) {
    auto it = bg_pool.find(idx);
    if (it != bg_pool.end()) return it->second;
    const auto& s = sensor();
    return bg_pool[idx] = detail::make_background(s.width * 2, s.height * 2, scale, static_cast<uint64_t>(idx) + 1000,
                                                  cfg.render.cluttered_background);
  }

  void reset(uint64_t seed) {
    rng.seed(seed * 0x9E3779B97F4A7C15ull + 0x1234567);
    index = 0;
    time = 0;
    u_mark.assign(ref_mm.size(), {0, 0});
    u_grid.assign(grid_px.size(), {0, 0});
    jitter.assign(ref_mm.size(), {0, 0});
    std::normal_distribution<double> nd(0, 1);
    const double js = cfg.noise.jitter_px * scale;
    for (auto& j : jitter) j = {js * nd(rng), js * nd(rng)};
    angle = 0;
    ever_contact = false;
    since_release = 1e9;
    obj_centre_mm = {0, 0};
    const auto& ro = cfg.render;
    missing.assign(ref_mm.size(), 0);
    size_class.assign(ref_mm.size(), 1);
    darkness.assign(ref_mm.size(), 0.85f);
    for (size_t m = 0; m < ref_mm.size(); ++m) {
      missing[m] = uni(rng, 0, 1) < ro.missing_marker_rate;
      const double u = uni(rng, 0, 1);
      size_class[m] = u < 0.25 ? 0 : u < 0.8 ? 1 : 2;
      darkness[m] = static_cast<float>(uni(rng, 0.78, 0.93));
    }
    // Scene behind the gel.
    const int pool = static_cast<int>(seed % 8);
    const auto& s = sensor();
    const double speed = ro.background_speed_px * scale;
    const double va = uni(rng, 0, 2 * std::numbers::pi), vm = speed * uni(rng, 0.0, 2.0);
    bg_vel = {vm * std::cos(va), vm * std::sin(va)};
    bright_base = uni(rng, 0.85, 1.1);
    bright_amp = ro.brightness_variation * uni(rng, 0.2, 1.0);
    bright_period = uni(rng, 0.7, 4.0);
    bright_phase = uni(rng, 0, 2 * std::numbers::pi);
    bright_step_t = uni(rng, 0, 1) < 0.2 ? uni(rng, 0.2, 2.0) : -1;
    bright_step = ro.brightness_variation * uni(rng, -1.0, 1.0);
    glare = cfg.render_images && uni(rng, 0, 1) < ro.glare_probability;
    shadow = cfg.render_images && uni(rng, 0, 1) < ro.shadow_probability;
    n_fingers = (ro.show_object && uni(rng, 0, 1) < ro.finger_probability) ? 1 + (uni(rng, 0, 1) < 0.5) : 0;
    if (cfg.render_images) {
      bg = &background(pool);
      bg_off = {uni(rng, 0, s.width), uni(rng, 0, s.height)};
      if (glare) {
        const int r = static_cast<int>(uni(rng, 18, 45) * scale);
        glare_sprite.create(4 * r + 1, 4 * r + 1, CV_8UC1);
        const double ax = uni(rng, 0.6, 1.0), ay = uni(rng, 0.6, 1.0);
        for (int y = 0; y < glare_sprite.rows; ++y)
          for (int x = 0; x < glare_sprite.cols; ++x) {
            const double dx = (x - 2 * r) / (r * ax), dy = (y - 2 * r) / (r * ay);
            glare_sprite.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(255 * std::exp(-0.5 * (dx * dx + dy * dy) * 1.5));
          }
        glare_tl = {static_cast<int>(uni(rng, 0, s.width)) - 2 * r, static_cast<int>(uni(rng, 0, s.height)) - 2 * r};
        glare_gain = uni(rng, 0.6, 1.0);
      }
      if (shadow) {
        const int r = static_cast<int>(uni(rng, 40, 110) * scale);
        shadow_sprite.create(2 * r + 1, 2 * r + 1, CV_8UC1);
        for (int y = 0; y < shadow_sprite.rows; ++y)
          for (int x = 0; x < shadow_sprite.cols; ++x) {
            const double d = std::hypot(x - r, y - r) / r;
            shadow_sprite.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(255 * std::clamp(1.4 - 1.4 * d * d, 0.0, 1.0));
          }
        shadow_pos = {uni(rng, 0, s.width), uni(rng, 0, s.height)};
        const double a = uni(rng, 0, 2 * std::numbers::pi), m = uni(rng, 2, 8) * scale;
        shadow_vel = {m * std::cos(a), m * std::sin(a)};
        shadow_t0 = uni(rng, 0, 1.5);
        shadow_t1 = shadow_t0 + uni(rng, 0.2, 1.0);
      }
      finger_sprites.clear();
      finger_cache.clear();
      finger_angle.clear();
      const double base = uni(rng, 0, 2 * std::numbers::pi);
      for (int f = 0; f < n_fingers; ++f) {
        const double a = base + f * std::numbers::pi + uni(rng, -0.4, 0.4);
        finger_angle.push_back(a);
        finger_sprites.push_back(detail::make_finger_sprite(ppm, seed * 3 + static_cast<uint64_t>(f)));
      }
    }
  }

  double brightness(double t) const {
    double b = bright_base * (1.0 + bright_amp * std::sin(2 * std::numbers::pi * t / bright_period + bright_phase));
    if (bright_step_t >= 0 && t >= bright_step_t) b *= 1.0 + bright_step;
    return std::clamp(b, 0.3, 1.6);
  }

  Frame step(const ContactState& st, double dt, const SceneCue& cue) {
    st.validate();
    if (!(std::isfinite(dt) && dt > 0 && dt <= 10)) {
      throw InvalidInput("Simulator::step: dt " + std::to_string(dt) + " s outside (0, 10]");
    }
    if (!st.object_name.empty() && st.object_name != object.name) set_object(object_from_state(st));
    time += dt;
    const bool contact = st.in_contact && st.normal_force_n > 0;
    if (contact) {
      angle += st.slip_angular_velocity_radps * dt;
      ever_contact = true;
      since_release = 0;
    } else {
      since_release += dt;
    }
    obj_centre_mm = {st.center_x_mm, st.center_y_mm};

    // Mechanics: target displacement from the closed forms, followed with the gel's relaxation lag.
    ObjectProps posed = object;
    posed.orientation_rad = object.orientation_rad + angle;
    const ContactField field(st, posed, cfg.gel);
    const double tau = cfg.gel.relaxation_s;
    const double k = tau > 0 ? 1.0 - std::exp(-dt / tau) : 1.0;
    for (size_t m = 0; m < ref_mm.size(); ++m) u_mark[m] += (field.displacement_mm(ref_mm[m]) - u_mark[m]) * k;
    for (size_t g = 0; g < grid_px.size(); ++g)
      u_grid[g] += (field.displacement_mm(grid_ref_mm[g]) - u_grid[g]) * k;

    // Marker jitter: AR(1) plus rare one-frame outliers.
    std::normal_distribution<double> nd(0, 1);
    const double rho = cfg.noise.jitter_correlation, js = cfg.noise.jitter_px * scale;
    const double innov = js * std::sqrt(1 - rho * rho);
    std::vector<cv::Point2d> jit(ref_mm.size());
    for (size_t m = 0; m < ref_mm.size(); ++m) {
      jitter[m] = jitter[m] * rho + cv::Point2d(innov * nd(rng), innov * nd(rng));
      jit[m] = jitter[m];
      if (cfg.noise.spike_rate > 0 && uni(rng, 0, 1) < cfg.noise.spike_rate) {
        const double a = uni(rng, 0, 2 * std::numbers::pi);
        jit[m] += cv::Point2d(std::cos(a), std::sin(a)) * (cfg.noise.spike_px * scale);
      }
    }

    Frame out;
    FrameTruth& t = out.truth;
    t.index = index++;
    t.time_s = time;
    t.state = st;
    if (t.state.object_name.empty()) t.state.object_name = object.name;
    if (contact && t.state.radius_mm <= 0) t.state.radius_mm = static_cast<float>(field.contact_radius_mm());
    t.marker_ref_px = ref_px;
    t.marker_px.resize(ref_mm.size());
    t.marker_visible.assign(ref_mm.size(), 1);
    for (size_t m = 0; m < ref_mm.size(); ++m) {
      const cv::Point2f p = to_image(ref_mm[m] + u_mark[m]);
      t.marker_px[m] = {static_cast<float>(p.x + jit[m].x), static_cast<float>(p.y + jit[m].y)};
      const auto& q = t.marker_px[m];
      const double margin = sensor().marker_radius_px;
      if (missing[m] || q.x < margin || q.y < margin || q.x > sensor().width - 1 - margin ||
          q.y > sensor().height - 1 - margin)
        t.marker_visible[m] = 0;
    }
    const GridBounds gb = sensor().grid();
    t.field = Field(kFieldRows, kFieldCols);
    t.field.bounds = gb;
    t.field_clean = t.field;
    for (size_t g = 0; g < grid_px.size(); ++g) {
      const cv::Point2f p = to_image(grid_ref_mm[g] + u_grid[g]);
      const double dx = p.x - grid_px[g].x, dy = p.y - grid_px[g].y;
      double nx = 0, ny = 0;
      for (const auto& [m, w] : grid_w[g]) {
        nx += w * jit[static_cast<size_t>(m)].x;
        ny += w * jit[static_cast<size_t>(m)].y;
      }
      t.field_clean.dx[g] = static_cast<float>(dx);
      t.field_clean.dy[g] = static_cast<float>(dy);
      t.field.dx[g] = static_cast<float>(dx + nx);
      t.field.dy[g] = static_cast<float>(dy + ny);
    }
    if (cfg.render_images) render(out, st, contact, field, cue, dt);
    return out;
  }

  // A sprite warped for its current rotation and scale, re-warped only when either changes; translation
  // is an integer blit (sub-pixel object motion is invisible behind the gel's blur).
  struct SpriteCache {
    const cv::Mat* src = nullptr;
    double rot = 1e9, sc = -1;
    cv::Point2d anchor_src;
    cv::Mat warped;
    cv::Point2d anchor;  // where the source anchor lands in warped
  };
  SpriteCache obj_cache;
  std::vector<SpriteCache> finger_cache;

  // Draws a CV_8UC4 sprite rotated by rot (rad, +x toward +y) and scaled by sc about its anchor, with the
  // anchor at c (px).
  void draw_sprite(SpriteCache& cache, const cv::Mat& spr, cv::Point2d anchor_src, cv::Point2d c, double rot, double sc,
                   double opacity) {
    if (cache.src != &spr || std::abs(cache.rot - rot) > 0.003 || std::abs(cache.sc - sc) > 0.004 ||
        cache.anchor_src != anchor_src) {
      cache.src = &spr;
      cache.rot = rot;
      cache.sc = sc;
      cache.anchor_src = anchor_src;
      const double ca = std::cos(rot) * sc, sa = std::sin(rot) * sc;
      // Rotated corners relative to the anchor give the canvas.
      double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
      for (const cv::Point2d q : {cv::Point2d(0, 0), cv::Point2d(spr.cols, 0), cv::Point2d(0, spr.rows),
                                  cv::Point2d(spr.cols, spr.rows)}) {
        const cv::Point2d d = q - anchor_src;
        const double rx = ca * d.x - sa * d.y, ry = sa * d.x + ca * d.y;
        x0 = std::min(x0, rx);
        y0 = std::min(y0, ry);
        x1 = std::max(x1, rx);
        y1 = std::max(y1, ry);
      }
      const cv::Size size(static_cast<int>(std::ceil(x1 - x0)) + 2, static_cast<int>(std::ceil(y1 - y0)) + 2);
      cache.anchor = {-x0 + 1, -y0 + 1};
      cv::Mat m = (cv::Mat_<double>(2, 3) << ca, -sa, cache.anchor.x - (ca * anchor_src.x - sa * anchor_src.y), sa, ca,
                   cache.anchor.y - (sa * anchor_src.x + ca * anchor_src.y));
      cv::warpAffine(spr, cache.warped, m, size, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
    }
    detail::blend_bgra(frame, cache.warped,
                       {static_cast<int>(std::lround(c.x - cache.anchor.x)), static_cast<int>(std::lround(c.y - cache.anchor.y))},
                       opacity);
  }

  void render(Frame& out, const ContactState& st, bool contact, const ContactField& field, const SceneCue& cue,
              double dt) {
    const auto& s = sensor();
    const auto& ro = cfg.render;
    // Background: a window onto the big scene texture, moving (bg_vel is px per frame at 30 Hz) and
    // bouncing at its borders.
    bg_off += bg_vel * (dt * 30.0);
    const double maxx = bg->cols - s.width - 1, maxy = bg->rows - s.height - 1;
    if (bg_off.x < 0 || bg_off.x > maxx) {
      bg_vel.x = -bg_vel.x;
      bg_off.x = std::clamp(bg_off.x, 0.0, maxx);
    }
    if (bg_off.y < 0 || bg_off.y > maxy) {
      bg_vel.y = -bg_vel.y;
      bg_off.y = std::clamp(bg_off.y, 0.0, maxy);
    }
    (*bg)(cv::Rect(static_cast<int>(bg_off.x), static_cast<int>(bg_off.y), s.width, s.height)).copyTo(frame);

    // The object (and the fingers holding it) seen through the clear gel.
    double dist = -1;
    if (contact) {
      dist = 0;
    } else if (cue.object_distance_mm >= 0) {
      dist = cue.object_distance_mm;
    } else if (ever_contact) {
      dist = since_release * 25.0;
    }
    if (ro.show_object && dist >= 0 && dist < 45) {
      const double sc = 1.0 / (1.0 + dist / 30.0);
      const double op = std::clamp(1.15 - dist / 40.0, 0.0, 1.0);
      const cv::Point2d c = distort(s.mm_to_px(obj_centre_mm));
      const double r_obj = 0.5 * sprite_sharp.cols * sc;
      finger_cache.resize(finger_sprites.size());
      for (size_t f = 0; f < finger_sprites.size(); ++f) {
        const double a = finger_angle[f] + angle;
        const cv::Point2d fc = c + cv::Point2d(std::cos(a), std::sin(a)) * (r_obj * 0.85);
        // The finger sprite points along +x with its tip at the anchor; turn it to point at the object.
        const cv::Mat& fs = finger_sprites[f];
        draw_sprite(finger_cache[f], fs, {fs.cols - 4.0, fs.rows * 0.5}, fc, a + std::numbers::pi, sc, op);
      }
      const cv::Mat& os = dist < 4 ? sprite_sharp : sprite_blur;
      draw_sprite(obj_cache, os, {os.cols * 0.5, os.rows * 0.5}, c, object.orientation_rad + angle, sc, op);
      if (contact) {  // optical coupling: the touching patch is brighter
        const double a_px = std::clamp(field.contact_radius_mm() * ppm * 1.3, 4.0, 0.5 * lens_r);
        cv::Mat glow;
        cv::resize(contact_glow, glow, cv::Size(), a_px / 16.0, a_px / 16.0, cv::INTER_LINEAR);
        detail::add_light(frame, glow, {static_cast<int>(c.x - glow.cols * 0.5), static_cast<int>(c.y - glow.rows * 0.5)},
                          0.12 * std::min(1.0, st.normal_force_n / 5.0));
      }
    }
    // Glare and a passing shadow.
    if (glare) detail::add_light(frame, glare_sprite, glare_tl, glare_gain);
    const bool shadow_now = shadow && time >= shadow_t0 && time <= shadow_t1;
    cv::Point shadow_tl;
    if (shadow_now) {
      const cv::Point2d p = shadow_pos + shadow_vel * ((time - shadow_t0) * 30.0);
      shadow_tl = {static_cast<int>(p.x) - shadow_sprite.cols / 2, static_cast<int>(p.y) - shadow_sprite.rows / 2};
      detail::add_light(frame, shadow_sprite, shadow_tl, -0.75);
    }
    // Markers: dark dots at sub-pixel positions.
    auto& t = out.truth;
    start_annotation(t);
    const double bright_now = brightness(time);
    const int ph = dots.phases, half = dots.half;
    for (size_t m = 0; m < t.marker_px.size(); ++m) {
      if (missing[m]) continue;
      const cv::Point2f q = t.marker_px[m];
      double alpha = darkness[m];
      if (glare) {
        const int gx = static_cast<int>(q.x) - glare_tl.x, gy = static_cast<int>(q.y) - glare_tl.y;
        if (gx >= 0 && gy >= 0 && gx < glare_sprite.cols && gy < glare_sprite.rows) {
          const double gv = glare_sprite.at<uint8_t>(gy, gx) / 255.0 * glare_gain;
          alpha *= 1.0 - 0.85 * gv;
          if (gv > 0.55) t.marker_visible[m] = 0;
        }
      }
      if (shadow_now) {
        const int sx = static_cast<int>(q.x) - shadow_tl.x, sy = static_cast<int>(q.y) - shadow_tl.y;
        if (sx >= 0 && sy >= 0 && sx < shadow_sprite.cols && sy < shadow_sprite.rows &&
            shadow_sprite.at<uint8_t>(sy, sx) > 190)
          t.marker_visible[m] = 0;
      }
      const double fxp = q.x - std::floor(q.x), fyp = q.y - std::floor(q.y);
      int fx = static_cast<int>(std::lround(fxp * ph)), fy = static_cast<int>(std::lround(fyp * ph));
      int ix = static_cast<int>(std::floor(q.x)), iy = static_cast<int>(std::floor(q.y));
      if (fx == ph) { fx = 0; ++ix; }
      if (fy == ph) { fy = 0; ++iy; }
      const cv::Mat& mask = dots.mask(size_class[m], fx, fy);
      const int a8 = static_cast<int>(alpha * 256);
      const int x0 = ix - half, y0 = iy - half;
      annotate_contrast(frame, mask, x0, y0, alpha * vignette.at<cv::Vec3b>(std::clamp(static_cast<int>(q.y), 0, frame.rows - 1), std::clamp(static_cast<int>(q.x), 0, frame.cols - 1))[0] / 255.0 * bright_now, t, m);
      for (int yy = std::max(0, -y0); yy < mask.rows && y0 + yy < frame.rows; ++yy) {
        auto* d = frame.ptr<uint8_t>(y0 + yy);
        const auto* mk = mask.ptr<uint8_t>(yy);
        for (int xx = std::max(0, -x0); xx < mask.cols && x0 + xx < frame.cols; ++xx) {
          const int a = (mk[xx] * a8) >> 8;
          if (a == 0) continue;
          uint8_t* px = d + 3 * (x0 + xx);
          // Marker ink: nearly black, a little blue.
          px[0] = static_cast<uint8_t>(px[0] + (((22 - px[0]) * a) >> 8));
          px[1] = static_cast<uint8_t>(px[1] + (((18 - px[1]) * a) >> 8));
          px[2] = static_cast<uint8_t>(px[2] + (((16 - px[2]) * a) >> 8));
        }
      }
    }
    // Vignetting and lighting in one pass, then sensor noise from a pre-drawn tile at a random offset.
    cv::multiply(frame, vignette, frame, bright_now / 255.0);
    if (ro.noise_sigma > 0) {
      std::uniform_int_distribution<int> ox(0, 63);
      const cv::Rect r1(ox(rng), ox(rng), s.width, s.height), r2(ox(rng), ox(rng), s.width, s.height);
      cv::add(frame, noise_pos(r1), frame);
      cv::subtract(frame, noise_neg(r2), frame);
    }
    if (ro.encoding == Encoding::Mono8) {
      cv::cvtColor(frame, out.image, cv::COLOR_BGR2GRAY);
    } else {
      out.image = frame.clone();
    }
  }
};

Simulator::Simulator(SimConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}
Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;
void Simulator::reset(uint64_t seed) { impl_->reset(seed); }
void Simulator::set_object(const ObjectProps& object) { impl_->set_object(object); }
const ObjectProps& Simulator::object() const { return impl_->object; }
Frame Simulator::step(const ContactState& state, double dt, const SceneCue& cue) { return impl_->step(state, dt, cue); }
const SimConfig& Simulator::config() const { return impl_->cfg; }
const SensorModel& Simulator::sensor() const { return impl_->cfg.sensor; }
int Simulator::frame_index() const { return impl_->index; }

}  // namespace tactile::sim
