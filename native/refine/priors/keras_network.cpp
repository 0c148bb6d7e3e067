// Building and running a TensorFlow.js layers-model in libtorch.
#include "refine/priors/keras_network.hpp"

#include <map>

#include "core/errors.hpp"

namespace arapgs {

namespace {

// Keras kernel (kh, kw, in, out) -> torch (out, in, kh, kw).
torch::Tensor conv_kernel(const KerasWeight& w) {
  auto t = torch::from_blob(const_cast<float*>(w.values.data()), {w.shape[0], w.shape[1], w.shape[2], w.shape[3]},
                            torch::kFloat32);
  return t.permute({3, 2, 0, 1}).contiguous();
}

torch::Tensor vector_tensor(const KerasWeight& w) {
  return torch::from_blob(const_cast<float*>(w.values.data()), {int64_t(w.values.size())}, torch::kFloat32).clone();
}

// TensorFlow depth_to_space, NHWC, DCR order:
//   out[n, h*b + i, w*b + j, c] = in[n, h, w, (i*b + j)*C + c]
// written for NCHW tensors.
torch::Tensor depth_to_space(const torch::Tensor& x, int b) {
  const int64_t n = x.size(0), depth = x.size(1), h = x.size(2), w = x.size(3);
  if (depth % (b * b) != 0) throw InputError("PixelShuffle: channel count is not a multiple of block_size^2");
  const int64_t c = depth / (b * b);
  return x.view({n, b, b, c, h, w}).permute({0, 3, 4, 1, 5, 2}).reshape({n, c, h * b, w * b});
}

}  // namespace

KerasNetwork::Node KerasNetwork::make_node(const KerasLayer& l, const KerasModel& m) {
  Node n;
  const std::string& k = l.class_name;
  if (k == "InputLayer") {
    n.op = Op::Input;
  } else if (k == "Conv2D") {
    n.op = Op::Conv;
    n.weight = conv_kernel(m.weight(l.name + "/kernel"));
    if (l.use_bias) n.bias = vector_tensor(m.weight(l.name + "/bias"));
    n.padding_h = l.same_padding ? (l.kernel_h - 1) / 2 : 0;
    n.padding_w = l.same_padding ? (l.kernel_w - 1) / 2 : 0;
    n.relu_after = l.activation == "relu";
  } else if (k == "Activation") {
    n.op = l.activation == "relu" ? Op::Relu : Op::Identity;
  } else if (k == "Concatenate") {
    n.op = Op::Concat;
  } else if (k == "Add") {
    n.op = Op::Add;
  } else if (k == "UpSampling2D") {
    n.op = Op::Upsample;
    n.factor = l.factor;
  } else if (k == "PixelShuffle") {
    n.op = Op::PixelShuffle;
    n.factor = l.factor;
  } else if (k == "MultiplyBeta") {
    n.op = Op::Scale;
    n.scale = 0.2f;  // UpscalerJS: tf.mul(x, 0.2)
  } else {
    throw InputError(m.path + ": layer '" + l.name + "': unsupported class '" + k + "'");
  }
  return n;
}

KerasNetwork::KerasNetwork(const KerasModel& model) {
  std::map<std::string, int> index;
  for (const auto& layer : model.layers) {
    Node n = make_node(layer, model);
    for (const auto& in : layer.inputs) n.inputs.push_back(index.at(in));
    index[layer.name] = int(nodes_.size());
    nodes_.push_back(std::move(n));
  }
  output_ = index.at(model.output);
  for (int i = 0; i < int(nodes_.size()); ++i)
    for (int in : nodes_[i].inputs) nodes_[in].last_use = i;
  nodes_[output_].last_use = int(nodes_.size());
  for (const auto& n : nodes_)
    if (n.op == Op::Conv && n.inputs[0] == 0) input_channels_ = int(n.weight.size(1));
}

torch::Tensor KerasNetwork::apply(const Node& n, const std::vector<torch::Tensor>& v) const {
  switch (n.op) {
    case Op::Conv: {
      auto y = torch::conv2d(v[n.inputs[0]], n.weight, n.bias, 1, {n.padding_h, n.padding_w});
      return n.relu_after ? torch::relu(y) : y;
    }
    case Op::Relu: return torch::relu(v[n.inputs[0]]);
    case Op::Identity: return v[n.inputs[0]];
    case Op::Concat: {
      std::vector<torch::Tensor> parts;
      for (int i : n.inputs) parts.push_back(v[i]);
      return torch::cat(parts, 1);
    }
    case Op::Add: {  // tfjs sums left to right
      torch::Tensor s = v[n.inputs[0]] + v[n.inputs[1]];
      for (size_t i = 2; i < n.inputs.size(); ++i) s = s + v[n.inputs[i]];
      return s;
    }
    case Op::Upsample:
      return v[n.inputs[0]].repeat_interleave(n.factor, 2).repeat_interleave(n.factor, 3);
    case Op::PixelShuffle: return depth_to_space(v[n.inputs[0]], n.factor);
    case Op::Scale: return v[n.inputs[0]] * n.scale;
    case Op::Input: break;
  }
  throw std::logic_error("KerasNetwork: input node applied");
}

torch::Tensor KerasNetwork::forward(const torch::Tensor& x) const {
  torch::NoGradGuard no_grad;
  if (x.dim() != 4 || x.size(1) != input_channels_)
    throw InputError("KerasNetwork: expected an (N, " + std::to_string(input_channels_) + ", H, W) tensor");
  std::vector<torch::Tensor> values(nodes_.size());
  values[0] = x.to(torch::kFloat32).contiguous();
  for (size_t i = 1; i < nodes_.size(); ++i) {
    values[i] = apply(nodes_[i], values);
    for (int in : nodes_[i].inputs)
      if (nodes_[in].last_use == int(i)) values[in] = torch::Tensor();
  }
  return values[output_];
}

}  // namespace arapgs
