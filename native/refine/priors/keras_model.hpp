// A Keras functional model as TensorFlow.js stores it ("layers-model"): the
// topology from model.json and the float32 weights from its binary shards.
//
// Only what the UpscalerJS ESRGAN models use is accepted (InputLayer, Conv2D,
// Activation relu/linear, Concatenate, Add, UpSampling2D nearest, and the custom
// MultiplyBeta and PixelShuffle<k>x layers); anything else is an InputError that
// names the file and the layer. Reading needs no libtorch: building the network
// from this description is keras_network.hpp's job.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace arapgs {

// One weight array, in Keras's own layout (Conv2D kernel: kh x kw x in x out).
struct KerasWeight {
  std::vector<int> shape;
  std::vector<float> values;  // product(shape) values, row-major
};

struct KerasLayer {
  std::string name;
  std::string class_name;          // "Conv2D", "Add", "PixelShuffle2x", ...
  std::vector<std::string> inputs;  // names of the layers whose output it takes, in order

  // Conv2D
  int filters = 0;
  int kernel_h = 0, kernel_w = 0;
  bool same_padding = false;  // "same" (else "valid")
  bool use_bias = false;
  std::string activation = "linear";  // Conv2D's fused activation, or an Activation layer's
  // Concatenate: the axis in the NHWC layout (3 or -1 for channels)
  int axis = -1;
  // UpSampling2D size / PixelShuffle block size
  int factor = 1;
  // MultiplyBeta
  float beta = 0.2f;
};

struct KerasModel {
  std::string path;                // model.json, for error messages
  std::vector<KerasLayer> layers;  // in file order, which Keras writes topologically
  std::string input;               // name of the input layer
  std::string output;              // name of the layer whose output is the model's
  std::map<std::string, KerasWeight> weights;  // "layer/kernel", "layer/bias"

  const KerasWeight& weight(const std::string& name) const;  // throws InputError if absent
};

// Reads model.json and the weight shards it lists (same folder). Throws
// InputError naming the file for a missing or truncated shard, an unsupported
// layer or configuration, a non-float32 weight, or a graph that is not a directed
// acyclic graph of single-call layers (chains, Add and Concatenate joins) ending at
// one output.
KerasModel read_keras_model(const std::string& model_json_path);

}  // namespace arapgs
