// Backward of the per-Gaussian preprocessing: from each splat's 2D gradients (summed over its tiles in a
// fixed order) to the gradients of the stored attributes.
#pragma once

#include "render/render_workspace.hpp"
#include "render/splat_source.hpp"

namespace arapgs {

// grads[s] receives the gradients of render source s (rows as in that source); a source whose
// SplatGradients has no pointer set is skipped. Rows that were culled get zeros.
void project_backward(const RenderWorkspace& ws, const SplatGradients* grads);

}  // namespace arapgs
