// Cameras on circles around a point, for scenes that come without cameras.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "camera/camera.hpp"

namespace arapgs {

struct OrbitOptions {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // the point every camera looks at (world)
  double radius = 1;                                 // distance of every camera from `center`
  int count = 8;                                     // cameras per elevation ring
  std::vector<double> elevations_deg{15.0};          // angle above the plane normal to `up`; one ring each
  int width = 512, height = 512;
  double fov_x_deg = 50;                             // horizontal field of view; fx = fy
  // The scene's up direction (world). 3DGS captures from COLMAP are usually
  // y-down, i.e. up = (0, -1, 0); Blender and many others are z-up.
  Eigen::Vector3d up{0, -1, 0};
  double start_azimuth_deg = 0;
};

// Ring-major: the `count` cameras of the first elevation, then the next ring.
// Azimuth 0 lies along the world axis least aligned with `up` (made orthogonal
// to it); azimuth grows counter-clockwise seen from above (right hand about `up`).
// Each camera looks at `center` with no roll: its x axis is horizontal and the
// image's upward direction points along `up`. The principal point is the image
// centre, so `center` projects to (width/2, height/2). Names are "orbit_<ring>_<index>".
// Throws InputError for a non-positive radius, count or size, a field of view
// outside (0, 180), or a zero or non-finite up vector.
std::vector<Camera> orbit_cameras(const OrbitOptions& options);

// A camera looking from `eye` at `target` with the image's up along `up`
// (OpenCV axes); at a view straight along `up`, `fallback_up` orients the image.
Camera look_at_camera(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up,
                      const Eigen::Vector3d& fallback_up, int width, int height, double fov_x_deg);

// The same camera for an image of another size: focal lengths and principal
// point scale by width'/width and height'/height (pixel edges map to edges).
Camera resized_camera(const Camera& camera, int width, int height);

}  // namespace arapgs
