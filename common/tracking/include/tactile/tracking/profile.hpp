#pragma once
// Sensor profiles: what one kind of sensor (or one sensor) looks like to the tracker, in a YAML file that
// `tactile calibrate` writes and the camera service, the displacement service and `tactile track` read.
//
//   # tactile sensor profile
//   name: gelsight-mini
//   description: GelSight Mini, 320x240 at 25 fps
//   camera: {width: 320, height: 240, fps: 25}
//   markers:
//     polarity: dark
//     radius: 4.4
//     radius_range: [3.1, 5.6]
//     radius_field: [4.4, 0, 0, 0, 0, 0]   # c0..c5 of c0 + c1 u + c2 v + c3 u^2 + c4 u v + c5 v^2, u = x/width
//     contrast: 60
//     min_contrast: 12
//     blur_sigma: 0.9
//   lattice:
//     kind: square
//     spacing: 31.5
//     basis: [[31.5, 0.4], [-0.3, 31.2]]
//     sites: [[12.1, 9.8], [43.7, 10.2], ...]
//   gel:
//     polygon: [[0, 0], [319, 0], [319, 239], [0, 239]]
//   lighting: {background: 140, spread: 12}
//   grid: {x_min: 23, x_max: 297, y_min: 37, y_max: 203}   # optional: the 30x30 field's bounds (default: inset)
//
// Every length is in pixels of the camera size; a profile applies to another size of the same aspect ratio scaled
// (MarkerModel::scaled_to). Profiles are found by path or by name (profile_search_path()).
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "tactile/core/field.hpp"
#include "tactile/tracking/marker_model.hpp"

namespace tactile::tracking {

struct SensorProfile {
  std::string name;
  std::string description;
  MarkerModel model;
  /// The camera's frame rate, frames per second (0: not known).
  double fps = 0.0;
  /// Bounds of the 30x30 field grid in camera pixels; nullopt: GridSpec::inset of the image.
  std::optional<GridBounds> grid;
  /// Where the profile was read from (for messages); empty for one made in memory.
  std::string origin;
  /// The profile for images of another size (model and grid scaled). Throws InvalidInput for another aspect ratio.
  SensorProfile scaled_to(cv::Size size) const;
  /// Throws InvalidInput naming the bad value and the origin.
  void validate() const;
};

/// Parses a profile; throws InvalidInput naming the key, the bad value and `origin` (a file name, "inline", ...).
SensorProfile parse_profile(std::istream& in, const std::string& origin);
SensorProfile parse_profile(const std::string& yaml, const std::string& origin);
/// The profile as YAML (parse_profile reads it back to the same values, to float precision).
std::string profile_yaml(const SensorProfile& profile);

/// Reads a profile file. Throws IoError if it cannot be read, InvalidInput if it is not a valid profile.
SensorProfile read_profile_file(const std::string& path);
/// Writes it (atomically: a temporary file renamed). Throws IoError on failure.
void write_profile_file(const SensorProfile& profile, const std::string& path);

/// Where profiles given by name are looked for, in order: the folders in $TACTILE_PROFILE_PATH (colon-separated),
/// then the installed share/tactile/profiles beside the program, then the source tree's deploy/profiles.
std::vector<std::string> profile_search_path();
/// A profile by file path (anything with a '/' or ending in .yaml) or by name (NAME.yaml in the search path). Throws
/// InvalidInput naming the folders searched when a name is not found.
SensorProfile load_profile(const std::string& path_or_name);

}  // namespace tactile::tracking
