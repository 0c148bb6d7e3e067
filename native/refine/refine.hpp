// Appearance refinement after a deformation (paper, sec. 3.3): the moved Gaussians are fine-tuned
// with the 3DGS loss and Adam against supervision images that the iterative dataset update
// replaces, view by view, with I_merge = M . I_sr + (1 - M) . I_gt. Gaussians that did not move
// are never written. See docs/refinement.md for the data flow.
#pragma once

#include <vector>

#include "camera/camera.hpp"
#include "core/gaussian_scene.hpp"
#include "core/image.hpp"
#include "refine/dataset_update.hpp"
#include "refine/priors/image_prior.hpp"
#include "refine/refine_settings.hpp"

namespace arapgs {

// scene     the deformed scene; on return (also when cancelled) its moved rows hold the refined
//           attributes, every other row is untouched. On an exception it is unchanged.
// original  the scene the deformation started from (same count, row-aligned): it decides which
//           Gaussians moved, where M lies, and (without images) what I_gt is.
// cameras   the supervising views, at the supervision resolution.
// images    I_gt per camera (h x w x 3, [0, 1]); empty: renders of `original` from the cameras.
// prior     enhances renders at 1/prior.scale() of the supervision resolution.
// progress  called after every iteration; returning true stops there (report.cancelled).
// views_out when not null, receives every view's camera, I_gt, final supervision, mask and rect.
// Throws InputError for bad inputs or settings, when nothing moved, when no camera sees the moved
// Gaussians, and when the prior fails.
// Sets libtorch's intra-op threads (which also become the OpenMP default of the calling thread)
// to `requested`, or when 0 to $OMP_NUM_THREADS if set, else to the CPUs this process may run on;
// returns the count. libtorch's own default (physical cores as it counts them) is 1 on some
// virtual machines, which would also leave the renderer on one thread.
int set_refine_threads(int requested);

RefineReport refine_appearance(GaussianScene& scene, const GaussianScene& original, const std::vector<Camera>& cameras,
                               const std::vector<Image>& images, const ImagePrior& prior,
                               const RefineSettings& settings, const RefineProgressFn& progress,
                               std::vector<RefineView>* views_out = nullptr);

}  // namespace arapgs
