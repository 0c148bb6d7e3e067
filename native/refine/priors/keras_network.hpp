// A KerasModel turned into a libtorch network that reproduces TensorFlow.js's
// layer semantics exactly (NHWC concatenation order, "same" padding, nearest
// up-sampling, depth-to-space in DCR order). Include only from .cpp files that
// already pay for libtorch's headers.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "refine/priors/keras_model.hpp"

namespace arapgs {

class KerasNetwork {
 public:
  explicit KerasNetwork(const KerasModel& model);  // copies the weights into torch layout

  // x: (N, C, H, W) float32 in the model's own value range. Returns the output
  // layer's tensor (N, C', H', W'). Runs without autograd; intermediate tensors
  // are released after their last use.
  torch::Tensor forward(const torch::Tensor& x) const;

  int input_channels() const { return input_channels_; }

 private:
  enum class Op { Input, Conv, Relu, Identity, Concat, Add, Upsample, PixelShuffle, Scale };
  struct Node {
    Op op = Op::Identity;
    std::vector<int> inputs;  // indices of earlier nodes
    torch::Tensor weight;     // Conv: (out, in, kh, kw)
    torch::Tensor bias;       // Conv: (out,) or undefined
    int padding_h = 0, padding_w = 0;
    bool relu_after = false;  // Conv's fused activation
    int factor = 1;           // Upsample / PixelShuffle
    float scale = 1.f;        // Scale (MultiplyBeta)
    int last_use = -1;        // index of the last node that reads this one
  };

  static Node make_node(const KerasLayer& layer, const KerasModel& model);
  torch::Tensor apply(const Node& n, const std::vector<torch::Tensor>& values) const;

  std::vector<Node> nodes_;
  int output_ = -1;
  int input_channels_ = 3;
};

}  // namespace arapgs
