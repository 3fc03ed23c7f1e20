// The simulator's ground-truth field and the tracking library agree on the field definition: the
// Lagrangian field interpolated from the ground-truth marker positions matches truth.field_clean.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tactile/sim/episode.hpp"
#include "tactile/tracking/grid.hpp"
#include "tactile/tracking/interpolate.hpp"

namespace tactile::sim {
namespace {

TEST(SimTrackingAgreement, SameGridBounds) {
  for (const cv::Size s : {cv::Size(640, 480), cv::Size(320, 240)}) {
    EXPECT_EQ(tracking::GridSpec::inset(s).bounds, default_grid(s.width, s.height));
  }
}

TEST(SimTrackingAgreement, InterpolatedMarkersMatchTheGroundTruthField) {
  SimConfig c;
  c.render_images = false;
  c.noise = NoiseModel::none();
  c.gel.relaxation_s = 0;
  Simulator sim(c);
  const auto grid = tracking::GridSpec::inset({c.sensor.width, c.sensor.height});
  struct Case {
    const char* object;
    float force, shear_x, torque;
  };
  for (const Case k : {Case{"plastic_ball", 6, 0, 0}, Case{"plastic_ball", 6, 2.5f, 0}, Case{"rubber_ball", 8, 0, 0.008f},
                       Case{"bottle", 10, 1, 0}}) {
    ContactState s;
    s.in_contact = true;
    s.object_name = k.object;
    s.normal_force_n = k.force;
    s.shear_x_n = k.shear_x;
    s.torque_nm = k.torque;
    s.center_x_mm = 1.5f;
    s.center_y_mm = -1.0f;
    const Frame f = sim.step(s);
    const Field interp = tracking::interpolate_field(f.truth.marker_ref_px, f.truth.marker_px, {}, grid);
    const Field& truth = f.truth.field_clean;
    double se = 0, peak = 0;
    for (size_t i = 0; i < truth.size(); ++i) {
      se += std::pow(interp.dx[i] - truth.dx[i], 2) + std::pow(interp.dy[i] - truth.dy[i], 2);
      peak = std::max(peak, static_cast<double>(std::hypot(truth.dx[i], truth.dy[i])));
    }
    const double rmse = std::sqrt(se / truth.size());
    std::printf("%-13s rmse %.3f px, peak %.2f px\n", k.object, rmse, peak);
    EXPECT_GT(peak, 2.0) << k.object;
    // Marker spacing (about 40 px) limits how well a field can be resolved; the definitions agree when
    // the difference is small against the field itself.
    EXPECT_LT(rmse, 0.05 * peak) << k.object << ": rmse " << rmse << " px, peak " << peak << " px";
  }
}

}  // namespace
}  // namespace tactile::sim
