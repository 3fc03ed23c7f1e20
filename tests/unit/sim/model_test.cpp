// Sensor geometry, closed-form contact mechanics, object sets and configuration errors.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

#include "tactile/core/error.hpp"
#include "tactile/sim/episode.hpp"

namespace tactile::sim {
namespace {

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "(no InvalidInput thrown)";
}

TEST(SimSensor, ModelsMatchThePaperSensor) {
  const auto s = SensorModel::fv640();
  EXPECT_EQ(s.width, 640);
  EXPECT_EQ(s.height, 480);
  EXPECT_EQ(s.marker_count(), 180);
  const auto ref = s.marker_reference_mm();
  ASSERT_EQ(ref.size(), 180u);
  for (const auto& p : ref) {
    const auto px = s.mm_to_px(p);
    EXPECT_GT(px.x, 10);
    EXPECT_LT(px.x, 630);
    EXPECT_GT(px.y, 10);
    EXPECT_LT(px.y, 470);
  }
  const auto t = SensorModel::fv320();
  EXPECT_EQ(t.marker_count(), 180);
  EXPECT_DOUBLE_EQ(t.gel_width_mm(), s.gel_width_mm());
  EXPECT_NO_THROW(s.validate());
  EXPECT_NO_THROW(t.validate());
}

TEST(SimSensor, DefaultGridIsTheAuthorsInsetGrid) {
  EXPECT_EQ(default_grid(640, 480), (GridBounds{46.f, 594.f, 74.f, 406.f}));
  EXPECT_EQ(default_grid(320, 240), (GridBounds{23.f, 297.f, 37.f, 203.f}));
  EXPECT_EQ(SensorModel::fv320().grid(), default_grid(320, 240));
  EXPECT_NE(error_of([] { default_grid(0, 480); }).find("0x480"), std::string::npos);
  const auto pts = SensorModel::fv640().grid_points_px();
  ASSERT_EQ(pts.size(), 900u);
  EXPECT_DOUBLE_EQ(pts.front().x, 46);
  EXPECT_DOUBLE_EQ(pts.front().y, 74);
  EXPECT_DOUBLE_EQ(pts.back().x, 594);
  EXPECT_DOUBLE_EQ(pts.back().y, 406);
}

TEST(SimSensor, MillimetresAndPixelsRoundTrip) {
  const auto s = SensorModel::fv640();
  const cv::Point2d p{3.25, -7.5};
  const auto q = s.px_to_mm(s.mm_to_px(p));
  EXPECT_NEAR(q.x, p.x, 1e-12);
  EXPECT_NEAR(q.y, p.y, 1e-12);
  EXPECT_NEAR(s.mm_to_px({0, 0}).x, 319.5, 1e-12);
  EXPECT_NEAR(s.mm_to_px({1, 0}).x - s.mm_to_px({0, 0}).x, 20.0, 1e-12);
}

TEST(SimSensor, BadSensorsAreRejectedByName) {
  EXPECT_NE(error_of([] { SensorModel::for_size(100, 100); }).find("100x100"), std::string::npos);
  EXPECT_NE(error_of([] { SensorModel::for_size(640, 200); }).find("4:3"), std::string::npos);
  auto s = SensorModel::fv640();
  s.marker_radius_px = 30;
  EXPECT_NE(error_of([&] { s.validate(); }).find("marker_radius_px"), std::string::npos);
  s = SensorModel::fv640();
  s.marker_cols = 40;
  EXPECT_NE(error_of([&] { s.validate(); }).find("does not fit"), std::string::npos);
  EXPECT_EQ(SensorModel::for_size(800, 600).grid(), default_grid(800, 600));
}

ContactState pressed(const ObjectProps& o, double f) {
  ContactState s;
  s.in_contact = true;
  s.normal_force_n = static_cast<float>(f);
  s.object_name = o.name;
  return s;
}

TEST(SimContact, HertzRadiusGrowsAsTheCubeRootOfForce) {
  const auto o = *find_object("plastic_ball");
  const double a1 = contact_radius_mm(o, 1), a8 = contact_radius_mm(o, 8);
  EXPECT_NEAR(a8 / a1, 2.0, 1e-9);
  EXPECT_GT(contact_radius_mm(o, 20), a8);
  ObjectProps soft = o;
  soft.hardness = 0.1;
  EXPECT_GT(contact_radius_mm(soft, 8), a8) << "a soft object spreads the contact";
  EXPECT_EQ(contact_radius_mm(o, 0), 0.0);
}

TEST(SimContact, PressDilatesRadiallyAndMoreWithForce) {
  const auto o = *find_object("steel_ball");
  const ContactField weak(pressed(o, 2), o), strong(pressed(o, 15), o);
  ASSERT_TRUE(strong.active());
  for (const cv::Point2d p : {cv::Point2d{2, 0}, cv::Point2d{0, -3}, cv::Point2d{-2.5, 2.5}}) {
    const auto u = strong.displacement_mm(p);
    EXPECT_GT(u.dot(p), 0) << "outward from the centre";
    EXPECT_NEAR(u.cross(p), 0, 1e-9) << "radial";
    EXPECT_GT(std::hypot(u.x, u.y), std::hypot(weak.displacement_mm(p).x, weak.displacement_mm(p).y));
  }
  const auto far = strong.displacement_mm({15, 11});
  EXPECT_LT(std::hypot(far.x, far.y), 0.02) << "the press is local";
  EXPECT_FALSE(ContactField().active());
  EXPECT_EQ(ContactField().displacement_mm({1, 1}), cv::Point2d(0, 0));
}

TEST(SimContact, ShearFollowsMindlinAndTheRimSlipsFirst) {
  const auto o = *find_object("plastic_ball");
  auto s = pressed(o, 10);
  const double mu_p = o.friction * 10;
  double last_delta = 0, last_c = 1e9;
  for (double ratio : {0.2, 0.5, 0.8, 0.99}) {
    s.shear_x_n = static_cast<float>(ratio * mu_p);
    const ContactField f(s, o);
    EXPECT_GT(f.tangential_displacement_mm().x, last_delta);
    EXPECT_NEAR(f.tangential_displacement_mm().y, 0, 1e-12);
    EXPECT_LT(f.stick_radius_mm(), last_c) << "the stick core shrinks as the load grows";
    EXPECT_NEAR(f.stick_radius_mm(), f.contact_radius_mm() * std::cbrt(1 - ratio), 1e-5);
    last_delta = f.tangential_displacement_mm().x;
    last_c = f.stick_radius_mm();
  }
  s.shear_x_n = static_cast<float>(0.5 * mu_p);
  s.slip_state = static_cast<uint8_t>(SlipState::GrossSlip);
  s.slip_velocity_x_mmps = 10;  // the object slides: the load sits at mu P
  const ContactField gross(s, o);
  EXPECT_EQ(gross.stick_radius_mm(), 0.0) << "gross slip: the whole patch slides";
  EXPECT_GE(gross.tangential_displacement_mm().x, last_delta) << "saturated at mu P";
  // Shear decays away from the patch.
  s.slip_state = static_cast<uint8_t>(SlipState::Stick);
  s.slip_velocity_x_mmps = 0;
  const ContactField f(s, o);
  EXPECT_GT(f.displacement_mm({0, -0.01}).x, f.displacement_mm({0, -8}).x);
  EXPECT_GT(f.displacement_mm({0, -8}).x, f.displacement_mm({0, -14}).x);
}

TEST(SimContact, TorqueTwistsWithItsSignAndSaturates) {
  const auto o = *find_object("rubber_ball");
  auto s = pressed(o, 8);
  const double tmax = max_torque_nm(o, 8);
  s.torque_nm = static_cast<float>(0.5 * tmax);
  const ContactField pos(s, o);
  s.torque_nm = static_cast<float>(-0.5 * tmax);
  const ContactField neg(s, o);
  EXPECT_GT(pos.twist_rad(), 0);
  EXPECT_NEAR(neg.twist_rad(), -pos.twist_rad(), 1e-12);
  // Positive torque turns +x toward +y: a point on +x moves toward +y.
  EXPECT_GT(pos.displacement_mm({2, 0}).y, 0);
  EXPECT_LT(pos.displacement_mm({0, 2}).x, 0);
  s.torque_nm = static_cast<float>(5 * tmax);
  const ContactField sat(s, o);
  s.torque_nm = static_cast<float>(tmax);
  EXPECT_NEAR(sat.twist_rad(), ContactField(s, o).twist_rad(), 1e-6);
}

TEST(SimContact, EveryShapeGivesABoundedField) {
  for (const auto& o : objects(ObjectSet::All)) {
    for (double f : {0.5, 5.0, 20.0}) {
      auto s = pressed(o, f);
      s.shear_x_n = static_cast<float>(0.7 * o.friction * f);
      s.torque_nm = static_cast<float>(0.5 * max_torque_nm(o, f));
      const ContactField field(s, o);
      double peak = 0;
      for (double x = -16; x <= 16; x += 0.5)
        for (double y = -12; y <= 12; y += 0.5) {
          const auto u = field.displacement_mm({x, y});
          ASSERT_TRUE(std::isfinite(u.x) && std::isfinite(u.y)) << o.name;
          peak = std::max(peak, std::hypot(u.x, u.y));
        }
      EXPECT_GT(peak, 0.01) << o.name << " at " << f << " N";
      EXPECT_LE(peak, GelParams{}.max_displacement_mm + 1e-9) << o.name;
    }
  }
}

TEST(SimContact, InvalidStatesNameTheField) {
  const auto o = *find_object("pen");
  auto s = pressed(o, 5);
  s.normal_force_n = std::nanf("");
  EXPECT_NE(error_of([&] { ContactField f(s, o); }).find("normal_force_n"), std::string::npos);
  s = pressed(o, -1);
  EXPECT_NE(error_of([&] { ContactField f(s, o); }).find("negative"), std::string::npos);
  s = pressed(o, 5);
  s.slip_state = 9;
  EXPECT_NE(error_of([&] { ContactField f(s, o); }).find("slip_state 9"), std::string::npos);
  ObjectProps bad = o;
  bad.friction = 0;
  EXPECT_NE(error_of([&] { ContactField f(pressed(o, 5), bad); }).find("friction"), std::string::npos);
  GelParams g;
  g.shear_mpa = -1;
  EXPECT_NE(error_of([&] { ContactField f(pressed(o, 5), o, g); }).find("shear_mpa"), std::string::npos);
}

TEST(SimObjects, TrainingAndHeldOutSetsAreDisjoint) {
  const auto& tr = objects(ObjectSet::Training);
  const auto& ho = objects(ObjectSet::HeldOut);
  EXPECT_GE(tr.size(), 12u);
  EXPECT_GE(ho.size(), 5u);
  std::set<std::string> names;
  std::set<std::tuple<int, double, double, double>> params;
  for (const auto& o : tr) {
    EXPECT_NO_THROW(o.validate());
    names.insert(o.name);
    params.insert({static_cast<int>(o.shape), o.size_mm, o.hardness, o.friction});
  }
  std::set<int> shapes;
  for (const auto& o : ho) {
    EXPECT_NO_THROW(o.validate());
    EXPECT_EQ(names.count(o.name), 0u) << o.name;
    EXPECT_EQ(params.count({static_cast<int>(o.shape), o.size_mm, o.hardness, o.friction}), 0u) << o.name;
    shapes.insert(static_cast<int>(o.shape));
  }
  EXPECT_EQ(shapes.size(), static_cast<size_t>(kNumObjectShapes)) << "every shape is held out once";
  EXPECT_EQ(objects(ObjectSet::All).size(), tr.size() + ho.size());
  EXPECT_EQ(parse_object_set("held_out"), ObjectSet::HeldOut);
  EXPECT_NE(error_of([] { parse_object_set("test"); }).find("'test'"), std::string::npos);
}

TEST(SimConfigErrors, BadConfigsGiveClearErrors) {
  SimConfig c;
  c.render.noise_sigma = -1;
  EXPECT_NE(error_of([&] { Simulator s(c); }).find("render.noise_sigma"), std::string::npos);
  c = SimConfig{};
  c.noise.jitter_correlation = 1.5;
  EXPECT_NE(error_of([&] { Simulator s(c); }).find("noise.jitter_correlation"), std::string::npos);
  c = SimConfig{};
  c.sensor.width = 10;
  EXPECT_NE(error_of([&] { Simulator s(c); }).find("sensor model"), std::string::npos);
  EpisodeOptions o;
  o.window_frames = 1;
  EXPECT_NE(error_of([&] { EpisodeGenerator g(SimConfig{}, o); }).find("window_frames"), std::string::npos);
  o = EpisodeOptions{};
  o.max_force_n = 0.5;
  EXPECT_NE(error_of([&] { make_script(EventClass::Stable, objects(ObjectSet::Training)[0], o, 1); }).find("force"),
            std::string::npos);
  EXPECT_NE(error_of([&] { make_script(static_cast<EventClass>(9), objects(ObjectSet::Training)[0], {}, 1); })
                .find("event class id 9"),
            std::string::npos);
  SimConfig gt;
  gt.render_images = false;
  Simulator sim(gt);
  EXPECT_NE(error_of([&] { sim.step(ContactState{}, 0.0); }).find("dt"), std::string::npos);
  EXPECT_NE(error_of([&] { sim.step(ContactState{}, std::nan("")); }).find("dt"), std::string::npos);
  ContactState bad;
  bad.torque_nm = INFINITY;
  EXPECT_NE(error_of([&] { sim.step(bad); }).find("torque_nm"), std::string::npos);
}

}  // namespace
}  // namespace tactile::sim
