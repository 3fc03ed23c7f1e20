#pragma once
// Contact mechanics of the gel: the displacement u(p; state) of any gel surface point p for a contact
// described by a ContactState and the object's properties. Closed forms (see docs/simulation.md):
//   - normal press: Hertz contact radius a = (3 P R / 4 E*)^(1/3) (shape-dependent variants), radial
//     dilation around the contact core with a Gaussian fall-off, amplitude ~ P^(2/3);
//   - tangential load (Cattaneo-Mindlin): stick core radius c = a (1 - Q/muP)^(1/3), tangential
//     displacement delta = 3 mu P / (16 G a) (1 - (1 - Q/muP)^(2/3)), uniform on the stick core and
//     decaying outside it (the rim slips first); gross slip saturates at Q = mu P;
//   - torsion: rotation angle theta = 3 T / (16 G_t a^3) on the core, decaying outside, saturating at
//     T_max = 3 pi mu P a / 16 (rotational gross slip);
//   - rolling: the same fields about a travelling centre, with little shear.
// Everything here is in gel millimetres; see SensorModel for pixels.
#include <opencv2/core/types.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "tactile/core/time.hpp"

namespace tactile::sim {

/// Object geometry near the contact. Values are the ContactState.object_shape ids on the wire.
enum class ObjectShape : uint8_t { Sphere = 0, Cylinder = 1, Edge = 2, Flat = 3, Cone = 4, Irregular = 5 };
constexpr int kNumObjectShapes = 6;
/// "sphere", "cylinder", "edge", "flat", "cone", "irregular".
const char* shape_name(ObjectShape s);

/// Surface pattern of the object as seen through the clear gel.
enum class Texture : uint8_t { Plain = 0, Stripes = 1, Checker = 2, Dots = 3, Noise = 4, Print = 5 };

/// An object the gel touches.
struct ObjectProps {
  std::string name = "object";
  ObjectShape shape = ObjectShape::Sphere;
  /// Radius of curvature at the contact (sphere, cylinder, cone tip, edge rounding) or the half-size of
  /// a flat face / irregular object, mm.
  double size_mm = 10.0;
  /// Length of a cylinder or an edge (mm); ignored for the others.
  double length_mm = 40.0;
  /// 0 (very soft, sponge) .. 1 (rigid, metal).
  double hardness = 0.8;
  /// Coefficient of friction against the gel (0.1 .. 2).
  double friction = 0.8;
  Texture texture = Texture::Plain;
  /// Colour of the object, BGR 0..255.
  cv::Scalar colour{60, 120, 200};
  /// Orientation of the cylinder axis / edge line on the gel, radians from +x toward +y.
  double orientation_rad = 0.0;
  /// Seed of the object's fixed details (asperities of an irregular object, texture).
  uint64_t seed = 1;

  /// Throws InvalidInput naming the bad field and the object.
  void validate() const;
};

/// ContactState.slip_state values.
enum class SlipState : uint8_t { None = 0, Stick = 1, PartialSlip = 2, GrossSlip = 3, Rolling = 4 };

/// Simulation truth of one finger's contact, field by field the IDL tactile_msgs/msg/ContactState
/// (lengths mm on the gel, origin at the gel centre, x right, y down; forces N; torque N m about the gel
/// normal, positive turning +x toward +y, i.e. clockwise on screen; slip velocities are the object's
/// motion relative to the gel).
struct ContactState {
  /// header.stamp and header.frame_id of the IDL message.
  Stamp stamp;
  std::string frame_id;
  std::string sensor;
  bool in_contact = false;
  float center_x_mm = 0.f;
  float center_y_mm = 0.f;
  /// Contact radius (semi-width of a line contact). 0 with in_contact: computed from the object (Hertz).
  float radius_mm = 0.f;
  float normal_force_n = 0.f;
  /// Tangential load the object applies to the gel.
  float shear_x_n = 0.f;
  float shear_y_n = 0.f;
  float torque_nm = 0.f;
  uint8_t slip_state = 0;
  float slip_velocity_x_mmps = 0.f;
  float slip_velocity_y_mmps = 0.f;
  float slip_angular_velocity_radps = 0.f;
  /// tactile::EventClass id of the simulated event, 255 when not defined.
  uint8_t event_class = 255;
  std::string object_name;
  uint8_t object_shape = 0;
  float object_hardness = 0.f;
  float friction = 0.f;

  SlipState slip() const { return static_cast<SlipState>(slip_state); }
  /// Throws InvalidInput for non-finite values, negative force or radius, unknown slip_state/shape.
  void validate() const;
};

/// Gel material and fall-off constants (defaults fitted to the magnitudes in prior-art.md).
struct GelParams {
  /// Young's modulus of the gel, MPa (N/mm^2); Poisson 0.5.
  double young_mpa = 0.5;
  /// Effective tangential and torsional shear moduli of the gel layer, MPa.
  double shear_mpa = 0.35;
  double torsion_mpa = 0.12;
  /// Peak radial dilation at 10 N on a rigid object, mm.
  double dilation_mm_at_10n = 0.8;
  /// Fall-off lengths added to the contact size, mm.
  double dilation_falloff_mm = 1.2;
  double shear_falloff_mm = 3.0;
  double twist_falloff_mm = 2.0;
  /// Largest displacement the gel allows, mm (real gels: about 2 mm).
  double max_displacement_mm = 2.2;
  /// Viscoelastic relaxation time of the gel, s: its displacement follows the contact with this lag.
  double relaxation_s = 0.025;
  void validate() const;
};

/// The closed-form field for one contact state, evaluated at any point.
class ContactField {
 public:
  ContactField() = default;  // no contact: zero everywhere
  /// Builds the field of state on object (state.radius_mm == 0: Hertz radius from the object).
  /// Throws InvalidInput on invalid state, object or gel parameters.
  ContactField(const ContactState& state, const ObjectProps& object, const GelParams& gel = {});

  /// Displacement (mm) of the gel point whose rest position is p (mm).
  cv::Point2d displacement_mm(cv::Point2d p) const;
  bool active() const { return active_; }
  /// Derived quantities, for tests and documentation.
  double contact_radius_mm() const { return a_; }
  double stick_radius_mm() const { return c_; }
  cv::Point2d tangential_displacement_mm() const { return delta_; }
  double twist_rad() const { return theta_; }
  double dilation_mm() const { return amp_n_; }

 private:
  struct Patch {  // one contact patch: a core segment of half-length l along dir, radius r0
    cv::Point2d c;
    cv::Point2d dir{1, 0};
    double half_length = 0;
    double weight = 1;
  };
  bool active_ = false;
  std::vector<Patch> patches_;
  double a_ = 0, core_ = 0, c_ = 0, amp_n_ = 0, s_n_ = 1, s_s_ = 1, s_t_ = 1, theta_ = 0, c_t_ = 0;
  double max_mm_ = 2.2;
  cv::Point2d delta_{0, 0};
  cv::Point2d centre_{0, 0};
};

/// Contact radius (mm) of object pressed with normal force P (N) into the gel: Hertz for spheres, line
/// contact half-width for cylinders and edges, face size for flat faces, a small tip for cones.
double contact_radius_mm(const ObjectProps& object, double normal_force_n, const GelParams& gel = {});
/// Largest tangential force before gross slip: mu P.
inline double max_shear_n(const ObjectProps& object, double normal_force_n) { return object.friction * normal_force_n; }
/// Largest torque before rotational gross slip, N m: 3 pi mu P a / 16.
double max_torque_nm(const ObjectProps& object, double normal_force_n, const GelParams& gel = {});

}  // namespace tactile::sim
