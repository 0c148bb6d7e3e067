// What a render computes and the constants of the standard 3DGS rasterizer it follows.
#pragma once

#include <cstdint>

namespace arapgs {

// A half-open pixel rectangle [x0, x1) x [y0, y1) of the camera image (pixel (i, j) is column i, row j).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  int64_t pixels() const { return int64_t(width()) * height(); }
};

struct RenderOptions {
  float background[3] = {0.f, 0.f, 0.f};  // linear RGB behind every splat
  bool use_rect = false;                  // false: the whole camera image
  PixelRect rect;                         // the pixels to render when use_rect (inside the image)
  bool depth = false;                     // also output the alpha-normalised expected camera z
  int max_sh_degree = 3;                  // SH bands above min(this, the source's degree) are ignored
  int threads = 0;                        // OpenMP threads; 0: the OpenMP default
};

// The conventions of the graphdeco-inria rasterizer (see docs/rendering.md).
namespace raster {
constexpr int kTile = 16;                    // tiles are kTile x kTile pixels, anchored at pixel (0, 0)
constexpr int kTilePixels = kTile * kTile;
constexpr double kNearZ = 0.2;               // cull camera z <= kNearZ
constexpr double kDilation = 0.3;            // added to both diagonal entries of the 2D covariance
constexpr double kFovClamp = 1.3;            // x/z, y/z clamped to 1.3 tan(fov/2) for the Jacobian
constexpr double kExtentSigmas = 3.0;        // radius = ceil(3 sqrt(lambda_max))
constexpr float kAlphaMin = 1.0f / 255.0f;   // contributions below are skipped
constexpr float kAlphaMax = 0.99f;           // alpha is clamped here
constexpr float kTransmittanceMin = 1e-4f;   // a pixel stops before T (1 - alpha) would drop below
constexpr int kMaxImageSide = 1 << 18;       // keeps tile indices in int16 and pixel counts in int64
}  // namespace raster

}  // namespace arapgs
