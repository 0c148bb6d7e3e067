// Reading a TensorFlow.js layers-model (model.json + weight shards).
#include "refine/priors/keras_model.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/errors.hpp"
#include "core/json_document.hpp"
#include "core/regular_file.hpp"
#include "core/quoted.hpp"

namespace arapgs {

namespace {

using nlohmann::json;

std::string folder_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

std::string read_whole_file(const std::string& path, const std::string& what) {
  const std::string problem = regular_file_problem(path);  // a FIFO would block the read forever
  if (!problem.empty()) throw InputError(what + " '" + path + "' cannot be opened (" + problem + ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(what + " '" + path + "' cannot be opened");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

[[noreturn]] void fail(const std::string& path, const std::string& layer, const std::string& why) {
  throw InputError(path + ": layer " + quote_bytes(layer) + ": " + why);
}

// An integer of the file, checked before conversion: nlohmann's get<int>() of a
// fraction or of a number beyond int is undefined behaviour.
// `where` names the file and the layer or weight.
int int_value(const json& v, const std::string& where, const std::string& key) {
  if (!v.is_number_integer() || v.get<int64_t>() < INT32_MIN || v.get<int64_t>() > INT32_MAX)
    throw InputError(where + ": " + key + " must be an integer, got " + excerpt(v.dump(), kMaxQuotedBytes));
  return static_cast<int>(v.get<int64_t>());
}

std::string layer_where(const std::string& path, const std::string& layer) { return path + ": layer " + quote_bytes(layer); }

int int_config(const json& config, const char* key, int fallback, const std::string& path, const std::string& layer) {
  return config.contains(key) ? int_value(config.at(key), layer_where(path, layer), key) : fallback;
}

// A config entry that must be the pair [v, v] (kernel_size, size, strides, ...).
std::pair<int, int> int_pair(const json& config, const char* key, const std::string& path,
                             const std::string& layer) {
  const json& v = config.at(key);
  if (!v.is_array() || v.size() != 2) fail(path, layer, std::string(key) + " must be a pair");
  return {int_value(v[0], layer_where(path, layer), key), int_value(v[1], layer_where(path, layer), key)};
}

void parse_conv2d(const json& c, KerasLayer& l, const std::string& path) {
  l.filters = int_value(c.at("filters"), layer_where(path, l.name), "filters");
  std::tie(l.kernel_h, l.kernel_w) = int_pair(c, "kernel_size", path, l.name);
  if (l.filters < 1 || l.kernel_h < 1 || l.kernel_w < 1) fail(path, l.name, "filters and kernel_size must be positive");
  if (int_pair(c, "strides", path, l.name) != std::pair<int, int>{1, 1})
    fail(path, l.name, "only strides [1, 1] are supported");
  if (c.contains("dilation_rate") && int_pair(c, "dilation_rate", path, l.name) != std::pair<int, int>{1, 1})
    fail(path, l.name, "only dilation_rate [1, 1] is supported");
  if (int_config(c, "groups", 1, path, l.name) != 1) fail(path, l.name, "only groups = 1 is supported");
  if (c.value("data_format", std::string("channels_last")) != "channels_last")
    fail(path, l.name, "only data_format 'channels_last' is supported");
  const std::string padding = c.at("padding").get<std::string>();
  if (padding != "same" && padding != "valid") fail(path, l.name, "unsupported padding " + quote_bytes(padding));
  l.same_padding = padding == "same";
  if (l.same_padding && (l.kernel_h % 2 == 0 || l.kernel_w % 2 == 0))
    fail(path, l.name, "'same' padding with an even kernel size is not supported");
  l.use_bias = c.value("use_bias", true);
  l.activation = c.value("activation", std::string("linear"));
}

void parse_config(const json& c, KerasLayer& l, const std::string& path) {
  const std::string& k = l.class_name;
  if (k == "InputLayer" || k == "Add") return;
  if (k == "Conv2D") {
    parse_conv2d(c, l, path);
  } else if (k == "Activation") {
    l.activation = c.at("activation").get<std::string>();
  } else if (k == "Concatenate") {
    l.axis = int_config(c, "axis", -1, path, l.name);
    if (l.axis != 3 && l.axis != -1) fail(path, l.name, "only concatenation along channels (axis 3/-1) is supported");
  } else if (k == "UpSampling2D") {
    const auto size = int_pair(c, "size", path, l.name);
    if (size.first != size.second || size.first < 1) fail(path, l.name, "size must be [k, k]");
    if (c.value("interpolation", std::string("nearest")) != "nearest")
      fail(path, l.name, "only 'nearest' interpolation is supported");
    l.factor = size.first;
  } else if (k == "MultiplyBeta") {
    // UpscalerJS's MultiplyBeta multiplies by a constant 0.2 whatever the config says.
    if (c.contains("beta") && c.at("beta").get<double>() != 0.2)
      fail(path, l.name, "MultiplyBeta with beta != 0.2 differs from UpscalerJS's layer");
  } else if (k.rfind("PixelShuffle", 0) == 0 && k.size() > 13 && k.back() == 'x') {
    const std::string digits = k.substr(12, k.size() - 13);
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), l.factor);
    if (ec != std::errc() || end != digits.data() + digits.size() || l.factor < 1 || l.factor > 16)
      fail(path, l.name, "unsupported layer class " + quote_bytes(k) + " (PixelShuffle<k>x with k from 1 to 16)");
    if (int_config(c, "scale", l.factor, path, l.name) != l.factor)
      fail(path, l.name, "config scale disagrees with the class name " + k);
    l.class_name = "PixelShuffle";
  } else {
    fail(path, l.name, "unsupported layer class " + quote_bytes(k));
  }
  if (l.activation != "relu" && l.activation != "linear")
    fail(path, l.name, "unsupported activation " + quote_bytes(l.activation));
}

// inbound_nodes: [[[name, node_index, tensor_index, kwargs], ...]] for a layer called once.
std::vector<std::string> parse_inbound(const json& nodes, const std::string& path, const std::string& layer) {
  std::vector<std::string> inputs;
  if (nodes.empty()) return inputs;
  if (nodes.size() != 1) fail(path, layer, "layers called more than once (shared layers) are not supported");
  for (const json& ref : nodes[0]) {
    if (int_value(ref.at(1), layer_where(path, layer), "node_index") != 0 ||
        int_value(ref.at(2), layer_where(path, layer), "tensor_index") != 0)
      fail(path, layer, "references to secondary outputs are not supported");
    inputs.push_back(ref.at(0).get<std::string>());
  }
  return inputs;
}

void check_arity(const KerasLayer& l, const std::string& path) {
  const size_t n = l.inputs.size();
  const bool many = l.class_name == "Add" || l.class_name == "Concatenate";
  if (l.class_name == "InputLayer" ? n != 0 : many ? n < 2 : n != 1)
    fail(path, l.name, "unexpected number of inputs (" + std::to_string(n) + ")");
}

const json& model_config(const json& root, const std::string& path) {
  if (root.value("format", std::string()) != "layers-model")
    throw InputError(path + ": not a TensorFlow.js layers-model (format '" + root.value("format", std::string()) + "')");
  const json& topo = root.at("modelTopology");
  const json& mc = topo.contains("model_config") ? topo.at("model_config") : topo;
  const std::string cls = mc.value("class_name", std::string());
  if (cls != "Functional" && cls != "Model")
    throw InputError(path + ": model class " + quote_bytes(cls) + " is not supported (expected a functional model)");
  return mc.at("config");
}

void parse_topology(const json& config, KerasModel& m) {
  std::set<std::string> defined;
  for (const json& jl : config.at("layers")) {
    KerasLayer l;
    l.class_name = jl.at("class_name").get<std::string>();
    l.name = jl.at("config").at("name").get<std::string>();
    parse_config(jl.at("config"), l, m.path);
    l.inputs = parse_inbound(jl.at("inbound_nodes"), m.path, l.name);
    check_arity(l, m.path);
    for (const auto& in : l.inputs)
      if (!defined.count(in)) fail(m.path, l.name, "input " + quote_bytes(in) + " is not defined before it");
    if (!defined.insert(l.name).second) fail(m.path, l.name, "duplicate layer name");
    m.layers.push_back(std::move(l));
  }
  const json& ins = config.at("input_layers");
  const json& outs = config.at("output_layers");
  if (ins.size() != 1 || outs.size() != 1)
    throw InputError(m.path + ": only models with one input and one output are supported");
  m.input = ins[0].at(0).get<std::string>();
  m.output = outs[0].at(0).get<std::string>();
  if (!defined.count(m.output)) throw InputError(m.path + ": output layer " + quote_bytes(m.output) + " does not exist");
  if (m.layers.empty() || m.layers.front().name != m.input || m.layers.front().class_name != "InputLayer")
    throw InputError(m.path + ": the first layer must be the input layer " + quote_bytes(m.input));
}

void read_weights(const json& manifest, KerasModel& m) {
  const std::string dir = folder_of(m.path);
  for (const json& group : manifest) {
    std::string bytes;
    for (const json& p : group.at("paths"))
      bytes += read_whole_file(dir + "/" + p.get<std::string>(), m.path + ": weight shard");
    size_t offset = 0;
    for (const json& w : group.at("weights")) {
      const std::string name = w.at("name").get<std::string>();
      if (w.contains("quantization") || w.value("dtype", std::string("float32")) != "float32")
        throw InputError(m.path + ": weight " + quote_bytes(name) + " is not plain float32 (quantised models are not supported)");
      KerasWeight kw;
      size_t count = 1;
      for (const json& d : w.at("shape")) {
        kw.shape.push_back(int_value(d, m.path + ": weight " + quote_bytes(name), "shape"));
        if (kw.shape.back() < 0) throw InputError(m.path + ": weight " + quote_bytes(name) + ": shape has a negative dimension");
        // Bounded by the shards at every step, so the product cannot overflow.
        count = kw.shape.back() == 0 ? 0 : std::min(count, bytes.size() / 4 + 1) * size_t(kw.shape.back());
      }
      if (count > (bytes.size() - offset) / 4)
        throw InputError(m.path + ": weight shards are shorter than the manifest says (truncated download?)");
      kw.values.resize(count);
      if (count > 0)  // an empty weight's data() may be null, which memcpy must not get
        std::memcpy(kw.values.data(), bytes.data() + offset, 4 * count);
      offset += 4 * count;
      m.weights[name] = std::move(kw);
    }
    if (offset != bytes.size())
      throw InputError(m.path + ": weight shards hold " + std::to_string(bytes.size()) + " bytes, the manifest lists " +
                       std::to_string(offset));
  }
}

void check_conv_weights(const KerasModel& m) {
  for (const auto& l : m.layers) {
    if (l.class_name != "Conv2D") continue;
    const auto& k = m.weight(l.name + "/kernel").shape;
    if (k.size() != 4 || k[0] != l.kernel_h || k[1] != l.kernel_w || k[3] != l.filters)
      fail(m.path, l.name, "kernel shape does not match kernel_size and filters");
    if (l.use_bias) {
      const auto& b = m.weight(l.name + "/bias").shape;
      if (b.size() != 1 || b[0] != l.filters) fail(m.path, l.name, "bias shape does not match filters");
    }
  }
}

}  // namespace

const KerasWeight& KerasModel::weight(const std::string& name) const {
  auto it = weights.find(name);
  if (it == weights.end()) throw InputError(path + ": weight " + quote_bytes(name) + " is missing from the manifest");
  return it->second;
}

KerasModel read_keras_model(const std::string& model_json_path) {
  KerasModel m;
  m.path = model_json_path;
  const std::string text = read_whole_file(model_json_path, "model file");
  const json root = parse_json_document(text, m.path);
  try {
    parse_topology(model_config(root, m.path), m);
    read_weights(root.at("weightsManifest"), m);
  } catch (const json::exception& e) {  // a key missing or of the wrong type: at() and get<>() throw
    throw InputError(m.path + ": malformed model.json (" + json_error_text(e.what()) + ")");
  }
  check_conv_weights(m);
  return m;
}

}  // namespace arapgs
