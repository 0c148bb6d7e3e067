// Dragging Accuracy Index (DAI), the drag-editing metric of the ARAP-GS paper:
//
//   DAI_gamma = (1/n) sum_views sum_handles |Omega(I_o, p, gamma) - Omega(I_e, q, gamma)|^2 / (1 + 2 gamma)^2
//   DAI       = mean of DAI_gamma over gamma in {1, 5, 10, 20}
//
// Omega(I, p, gamma) is the (2 gamma + 1)^2 square patch of RGB values around
// the pixel holding p; p is the handle projected into the render of the
// original scene, q the target projected into the render of the edited scene;
// |.|^2 sums the squared differences over the patch and all channels.
//
// Options make every choice explicit:
//  - normalisation: Paper (the equation above) or Reference: the public
//    implementation (GoodDrag evaluation/compute_DAI.py) divides each view's sum
//    by the number of handles twice (sum / n_h / (1+2 gamma)^2 / n_h).
//  - border, for patches that reach past the image edge:
//      Clip:      both patches use the same offsets, the ones that stay inside
//                 both images; the sum is divided by that crop's pixel count
//                 instead of (1+2 gamma)^2 (identical away from the border);
//      Reflect:   mirrored indices, edge pixel not repeated (-1 -> 1);
//      Wrap:      periodic indices (-1 -> W-1);
//      Reference: NumPy slicing as the reference does, image[y-g : y+g+1, x-g : x+g+1]:
//                 a negative start counts from the far end (usually giving an empty
//                 slice), an end past the edge is cut, patches of different shapes
//                 broadcast or fail as NumPy would (InputError).
//  - outside: a handle or target whose pixel lies outside its image (or behind
//    the camera) is an InputError, or skipped and reported.
// Pixel coordinates are continuous (pixel i covers [i, i+1)); the pixel holding
// (u, v) is (floor u, floor v), so integer pixel indices can be passed directly.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "camera/camera.hpp"
#include "core/image.hpp"

namespace arapgs {

enum class DaiNormalisation { Paper, Reference };
enum class DaiBorder { Clip, Reflect, Wrap, Reference };
enum class DaiOutside { Error, Skip };

struct DaiOptions {
  std::vector<int> gammas{1, 5, 10, 20};
  DaiNormalisation normalisation = DaiNormalisation::Paper;
  DaiBorder border = DaiBorder::Clip;
  DaiOutside outside = DaiOutside::Error;
};

// One view: the two renders (same size; RGB or any channel count) and, per
// handle, its pixel position p in `original` and its target q in `edited`.
struct DaiView {
  const Image* original = nullptr;
  const Image* edited = nullptr;
  std::vector<Eigen::Vector2d> handles;  // (n_h) p = (u, v) in pixels
  std::vector<Eigen::Vector2d> targets;  // (n_h) q = (u, v) in pixels
};

struct DaiSkipped {
  int view, handle;
  std::string reason;
};

struct DaiResult {
  double dai = 0;                           // mean over gammas
  std::vector<double> per_gamma;            // (n_gamma)
  std::vector<std::vector<double>> per_view;  // (n_gamma, n_views) each view's term (before 1/n)
  std::vector<int> handles_used;            // (n_views)
  int views_used = 0;                       // views with at least one handle used (the n above)
  std::vector<DaiSkipped> skipped;
};

DaiResult dai(const std::vector<DaiView>& views, const DaiOptions& options = {});

// Projects world-space handles and targets (the same for every view) through
// each view's camera, pinhole or orthographic: p from `handles_world`, q from
// `targets_world`. A point with camera depth z <= 0 gets NaN coordinates, which
// dai() reports as not in front of the camera. One camera, original and edited
// render per view (InputError otherwise).
std::vector<DaiView> project_dai_views(const std::vector<Camera>& cameras, const std::vector<Image>& originals,
                                       const std::vector<Image>& edited,
                                       const std::vector<Eigen::Vector3d>& handles_world,
                                       const std::vector<Eigen::Vector3d>& targets_world);

}  // namespace arapgs
