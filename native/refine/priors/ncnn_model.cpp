// Reading an ncnn model (.param text + .bin weights), after ncnn's documented format
// (docs/developer-guide/param-and-model-file-structure.md and the layers' load_param /
// load_model): what ncnn itself would read, restricted to the Real-ESRGAN layers.
#include "refine/priors/ncnn_model.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <map>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "core/errors.hpp"
#include "core/regular_file.hpp"

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the .bin reader assumes a little-endian host, as ncnn's files are");

namespace arapgs {

namespace {

constexpr int kMagic = 7767517;
constexpr int kKeyCount = 32;  // ncnn's NCNN_MAX_PARAM_COUNT: keys 0..31, arrays -23300-k
constexpr int kArrayKeyBase = -23300;
// Bounds far above the Real-ESRGAN models (64 channels, 3x3 kernels, x4) that keep every
// product below int64 and every tensor the network builds of a sane size.
constexpr int kMaxCount = 1 << 20;    // layers, blobs
constexpr int kMaxChannels = 1 << 16;
constexpr int kMaxKernel = 31;
constexpr int kMaxFactor = 16;        // one PixelShuffle or Interp
constexpr int kMaxScale = 64;         // the whole model
constexpr uint32_t kTagFloat16 = 0x01306B47;
constexpr uint32_t kTagInt8 = 0x000D4B38;
constexpr uint32_t kTagFloat32Scaled = 0x0002C056;  // ncnn reads it as plain float32

std::string read_whole_file(const std::string& path, const std::string& what) {
  const std::string problem = regular_file_problem(path);  // a FIFO would block the read forever
  if (!problem.empty()) throw InputError(what + " '" + path + "' cannot be opened (" + problem + ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(what + " '" + path + "' cannot be opened");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool parse_int(std::string_view s, int& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size() && !s.empty();
}

// Locale-independent, like ncnn's own vstr_to_float; only finite values.
bool parse_float(std::string_view s, float& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size() && !s.empty() && std::isfinite(out);
}

// ncnn's rule (vstr_is_float): a value is a float when it has a '.' or an exponent.
bool written_as_float(std::string_view s) { return s.find_first_of(".eE") != std::string_view::npos; }

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> parts;
  size_t start = 0;
  while (true) {
    const size_t end = s.find(sep, start);
    parts.push_back(s.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
    if (end == std::string_view::npos) return parts;
    start = end + 1;
  }
}

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> w;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) w.push_back(line.substr(start, i - start));
  }
  return w;
}

// One key=value of a layer line. ncnn keeps an int and a float in one union and reads
// whichever the layer asks for, so a value written in the other type would be read as
// its bit pattern: such a value is refused rather than guessed.
struct ParamValue {
  enum class Type { Int, Float, IntArray, FloatArray };
  Type type = Type::Int;
  int i = 0;
  float f = 0.f;
  std::vector<float> floats;
  size_t array_size = 0;
};

const char* type_name(ParamValue::Type t) {
  switch (t) {
    case ParamValue::Type::Int: return "an integer";
    case ParamValue::Type::Float: return "a float";
    case ParamValue::Type::IntArray: return "an integer array";
    case ParamValue::Type::FloatArray: return "a float array";
  }
  return "?";
}

class LayerParams {
 public:
  explicit LayerParams(std::string where) : where_(std::move(where)) {}

  [[noreturn]] void fail(const std::string& why) const { throw InputError(where_ + ": " + why); }
  const std::string& where() const { return where_; }

  void add(std::string_view token) {
    const size_t eq = token.find('=');
    int key = 0;
    if (eq == std::string_view::npos || !parse_int(token.substr(0, eq), key))
      fail("'" + std::string(token) + "' is not a key=value pair");
    const std::string_view text = token.substr(eq + 1);
    ParamValue v;
    const bool old_array = key <= kArrayKeyBase;
    if (old_array) key = kArrayKeyBase - key;
    if (key < 0 || key >= kKeyCount) fail("key " + std::string(token.substr(0, eq)) + " is out of ncnn's range");
    if (values_.count(key)) fail("key " + std::to_string(key) + " is given twice");
    std::vector<std::string_view> items = split(text, ',');
    if (old_array) {  // -23300-k=N,v1,...,vN
      int n = 0;
      if (!parse_int(items[0], n) || n < 0 || size_t(n) != items.size() - 1)
        fail("array key " + std::to_string(kArrayKeyBase - key) + ": the count does not match the values");
      items.erase(items.begin());
    }
    if (old_array || items.size() > 1) {
      bool any_float = false, any_int = false;
      for (auto item : items) (written_as_float(item) ? any_float : any_int) = true;
      if (any_float && any_int) fail("key " + std::to_string(key) + " mixes integers and floats");
      v.type = any_int ? ParamValue::Type::IntArray : ParamValue::Type::FloatArray;
      v.array_size = items.size();
      for (auto item : items) {
        float f = 0.f;
        int i = 0;
        if (any_int ? !parse_int(item, i) : !parse_float(item, f))
          fail("key " + std::to_string(key) + ": '" + std::string(item) + "' is not a number");
        v.floats.push_back(any_int ? float(i) : f);
      }
    } else if (written_as_float(text)) {
      v.type = ParamValue::Type::Float;
      if (!parse_float(text, v.f)) fail("key " + std::to_string(key) + ": '" + std::string(text) + "' is not a finite float");
    } else {
      v.type = ParamValue::Type::Int;
      if (!parse_int(text, v.i)) fail("key " + std::to_string(key) + ": '" + std::string(text) + "' is not an integer");
    }
    values_[key] = std::move(v);
  }

  // Every key the layer has must be one it knows: an unknown key may change what ncnn computes.
  void allow_only(std::initializer_list<int> keys) const {
    for (const auto& [key, v] : values_)
      if (std::find(keys.begin(), keys.end(), key) == keys.end())
        fail("key " + std::to_string(key) + " is not supported for this layer type");
  }

  int get_int(int key, int fallback) const { return has(key, ParamValue::Type::Int) ? values_.at(key).i : fallback; }
  float get_float(int key, float fallback) const {
    return has(key, ParamValue::Type::Float) ? values_.at(key).f : fallback;
  }
  std::vector<float> get_floats(int key) const {
    return has(key, ParamValue::Type::FloatArray) ? values_.at(key).floats : std::vector<float>();
  }
  // A key that must hold `want` (or be absent).
  void require_int(int key, int want, const std::string& why) const {
    if (get_int(key, want) != want) fail(why);
  }

 private:
  bool has(int key, ParamValue::Type want) const {
    auto it = values_.find(key);
    if (it == values_.end()) return false;
    // An empty old-style array has no element type; it stands for either.
    const bool empty_array = it->second.array_size == 0 && (it->second.type == ParamValue::Type::IntArray ||
                                                            it->second.type == ParamValue::Type::FloatArray);
    if (it->second.type != want && !(empty_array && want == ParamValue::Type::FloatArray))
      fail("key " + std::to_string(key) + " must be " + type_name(want) + ", the file gives " +
           type_name(it->second.type));
    return true;
  }

  std::string where_;
  std::map<int, ParamValue> values_;
};

// The blobs seen so far: who writes and who reads each.
struct BlobTable {
  std::unordered_map<std::string, int> index;
  std::vector<std::string> names;
  std::vector<int> readers;  // how many layers read each blob
  std::vector<int> channels, scale;
};

bool is_odd_in(int v, int lo, int hi) { return v >= lo && v <= hi && v % 2 == 1; }

// Channel count and size of the outputs, from the layer's inputs and parameters.
void infer_shapes(NcnnLayer& l, const LayerParams& p, BlobTable& blobs) {
  using Kind = NcnnLayer::Kind;
  const int c0 = l.inputs.empty() ? 3 : blobs.channels[l.inputs[0]];
  const int s0 = l.inputs.empty() ? 1 : blobs.scale[l.inputs[0]];
  int64_t c = c0, s = s0;  // a Concat of many inputs could pass int
  for (int in : l.inputs)
    if ((l.kind == Kind::BinaryOpAdd || l.kind == Kind::EltwiseSum || l.kind == Kind::Concat) &&
        blobs.scale[in] != s0)
      p.fail("its inputs differ in size ('" + blobs.names[in] + "' is " + std::to_string(blobs.scale[in]) +
             "x the input image, '" + blobs.names[l.inputs[0]] + "' " + std::to_string(s0) + "x)");
  switch (l.kind) {
    case Kind::Input:
    case Kind::Split:
    case Kind::PReLU:
      break;
    case Kind::Convolution:
      l.in_channels = c0;
      c = l.num_output;
      break;
    case Kind::PixelShuffle:
      if (c0 % (l.factor * l.factor) != 0)
        p.fail(std::to_string(c0) + " channels cannot be shuffled into blocks of " + std::to_string(l.factor) + "x" +
               std::to_string(l.factor));
      c = c0 / (l.factor * l.factor);
      s = s0 * l.factor;
      break;
    case Kind::Interp:
      s = s0 * l.factor;
      break;
    case Kind::BinaryOpAdd:
    case Kind::EltwiseSum:
      for (int in : l.inputs)
        if (blobs.channels[in] != c0)
          p.fail("its inputs differ in channel count (" + std::to_string(blobs.channels[in]) + " and " +
                 std::to_string(c0) + ")");
      break;
    case Kind::Concat:
      c = 0;
      for (int in : l.inputs) c += blobs.channels[in];  // each <= kMaxChannels, checked below
      break;
  }
  if (c > kMaxChannels) p.fail("more than " + std::to_string(kMaxChannels) + " channels");
  if (s > kMaxScale) p.fail("the model would scale the image by more than " + std::to_string(kMaxScale));
  if (l.kind == Kind::PReLU && l.num_output != 1 && l.num_output != c0)
    p.fail("num_slope " + std::to_string(l.num_output) + " is neither 1 nor the channel count " + std::to_string(c0));
  for (int out : l.outputs) {
    blobs.channels[out] = int(c);
    blobs.scale[out] = int(s);
  }
}

void parse_convolution(NcnnLayer& l, const LayerParams& p) {
  p.allow_only({0, 1, 11, 2, 12, 3, 13, 4, 14, 15, 16, 18, 5, 6, 8, 9, 10, 19});
  l.num_output = p.get_int(0, 0);
  l.kernel_w = p.get_int(1, 0);
  l.kernel_h = p.get_int(11, l.kernel_w);
  if (l.num_output < 1 || l.num_output > kMaxChannels) p.fail("num_output (key 0) must be from 1 to 65536");
  if (!is_odd_in(l.kernel_w, 1, kMaxKernel) || !is_odd_in(l.kernel_h, 1, kMaxKernel))
    p.fail("only odd kernel sizes from 1 to 31 are supported");
  const int dilation_w = p.get_int(2, 1);
  if (dilation_w != 1 || p.get_int(12, dilation_w) != 1) p.fail("only dilation 1 is supported");
  const int stride_w = p.get_int(3, 1);
  if (stride_w != 1 || p.get_int(13, stride_w) != 1) p.fail("only stride 1 is supported");
  const int pad_left = p.get_int(4, 0);
  const int pad_right = p.get_int(15, pad_left);
  const int pad_top = p.get_int(14, pad_left);
  const int pad_bottom = p.get_int(16, pad_top);
  const int same_w = (l.kernel_w - 1) / 2, same_h = (l.kernel_h - 1) / 2;
  if (pad_left != same_w || pad_right != same_w || pad_top != same_h || pad_bottom != same_h)
    p.fail("only 'same' padding ((kernel - 1) / 2 on each side) is supported");
  if (p.get_float(18, 0.f) != 0.f) p.fail("only zero padding (pad_value 0) is supported");
  const int bias_term = p.get_int(5, 0);
  if (bias_term != 0 && bias_term != 1) p.fail("bias_term (key 5) must be 0 or 1");
  l.bias.resize(bias_term ? size_t(l.num_output) : 0);  // sized now, read from the .bin later
  p.require_int(8, 0, "int8 models (int8_scale_term) are not supported");
  p.require_int(19, 0, "dynamic weights are not supported");
  const int activation = p.get_int(9, 0);
  const std::vector<float> activation_params = p.get_floats(10);
  if (activation == 0) {
    l.activation = NcnnLayer::Activation::None;
  } else if (activation == 1) {
    l.activation = NcnnLayer::Activation::ReLU;
  } else if (activation == 2) {
    // ncnn reads the slope as activation_params[0] without checking that it is there.
    if (activation_params.empty()) p.fail("leaky ReLU activation without its slope (key 10)");
    l.activation = NcnnLayer::Activation::LeakyReLU;
    l.activation_slope = activation_params[0];
  } else {
    p.fail("activation_type " + std::to_string(activation) + " is not supported (0 none, 1 ReLU, 2 leaky ReLU)");
  }
}

void parse_params(NcnnLayer& l, const LayerParams& p) {
  using Kind = NcnnLayer::Kind;
  switch (l.kind) {
    case Kind::Input: {
      p.allow_only({0, 1, 2, 11});
      if (p.get_int(2, 3) != 3) p.fail("the input must have 3 channels (an RGB image)");
      break;
    }
    case Kind::Split:
      p.allow_only({});
      break;
    case Kind::Convolution:
      parse_convolution(l, p);
      break;
    case Kind::PReLU:
      p.allow_only({0});
      l.num_output = p.get_int(0, 0);  // num_slope, checked against the channels in infer_shapes
      if (l.num_output < 1 || l.num_output > kMaxChannels) p.fail("num_slope (key 0) must be from 1 to 65536");
      break;
    case Kind::PixelShuffle:
      p.allow_only({0, 1});
      l.factor = p.get_int(0, 1);
      l.mode = p.get_int(1, 0);
      if (l.factor < 1 || l.factor > kMaxFactor) p.fail("upscale_factor must be from 1 to 16");
      if (l.mode != 0 && l.mode != 1) p.fail("mode must be 0 or 1");
      break;
    case Kind::Interp: {
      p.allow_only({0, 1, 2, 3, 4, 5, 6});
      if (p.get_int(0, 0) != 1) p.fail("only nearest interpolation (resize_type 1) is supported");
      const float h = p.get_float(1, 1.f), w = p.get_float(2, 1.f);
      if (h != w || h < 1.f || h > float(kMaxFactor) || h != std::floor(h))
        p.fail("only one integer scale from 1 to 16 for height and width is supported");
      if (p.get_int(3, 0) != 0 || p.get_int(4, 0) != 0 || p.get_int(5, 0) != 0)
        p.fail("fixed or dynamic output sizes are not supported, only scale factors");
      (void)p.get_int(6, 0);  // align_corner: nearest interpolation does not use it
      l.factor = int(h);
      break;
    }
    case Kind::BinaryOpAdd:
      p.allow_only({0, 1, 2});
      p.require_int(0, 0, "only the add operation (op_type 0) is supported");
      p.require_int(1, 0, "operations with a scalar are not supported");
      (void)p.get_float(2, 0.f);  // the scalar, unused without with_scalar
      break;
    case Kind::EltwiseSum: {
      p.allow_only({0, 1});
      p.require_int(0, 1, "only the sum operation (op_type 1) is supported");
      l.coeffs = p.get_floats(1);
      if (l.coeffs.empty()) l.coeffs.assign(l.inputs.size(), 1.f);
      // ncnn indexes the coefficients by input without checking their count.
      if (l.coeffs.size() != l.inputs.size()) p.fail("needs one coefficient per input");
      break;
    }
    case Kind::Concat: {
      p.allow_only({0});
      const int axis = p.get_int(0, 0);
      if (axis != 0 && axis != -3) p.fail("only concatenation along channels (axis 0) is supported");
      break;
    }
  }
}

struct KindInfo {
  const char* type;
  NcnnLayer::Kind kind;
  int min_inputs, max_inputs, min_outputs, max_outputs;
};

constexpr KindInfo kKinds[] = {
    {"Input", NcnnLayer::Kind::Input, 0, 0, 1, 1},
    {"Split", NcnnLayer::Kind::Split, 1, 1, 1, kMaxCount},
    {"Convolution", NcnnLayer::Kind::Convolution, 1, 1, 1, 1},
    {"PReLU", NcnnLayer::Kind::PReLU, 1, 1, 1, 1},
    {"PixelShuffle", NcnnLayer::Kind::PixelShuffle, 1, 1, 1, 1},
    {"Interp", NcnnLayer::Kind::Interp, 1, 1, 1, 1},
    {"BinaryOp", NcnnLayer::Kind::BinaryOpAdd, 2, 2, 1, 1},
    {"Eltwise", NcnnLayer::Kind::EltwiseSum, 2, kMaxCount, 1, 1},
    {"Concat", NcnnLayer::Kind::Concat, 1, kMaxCount, 1, 1},
};

// One layer line: "Type name n_in n_out in... out... key=value...".
NcnnLayer parse_layer(const std::vector<std::string_view>& w, const std::string& line_where, BlobTable& blobs) {
  if (w.size() < 4) throw InputError(line_where + ": a layer line needs a type, a name and two counts");
  NcnnLayer l;
  l.type = std::string(w[0]);
  l.name = std::string(w[1]);
  const std::string where = line_where + ": layer '" + l.name + "' (" + l.type + ")";
  const KindInfo* info = nullptr;
  for (const auto& k : kKinds)
    if (l.type == k.type) info = &k;
  if (!info)
    throw InputError(where + ": unsupported layer type '" + l.type +
                     "' (supported: Input, Split, Convolution, PReLU, PixelShuffle, Interp, BinaryOp, Eltwise, Concat)");
  l.kind = info->kind;
  int n_in = 0, n_out = 0;
  if (!parse_int(w[2], n_in) || !parse_int(w[3], n_out) || n_in < 0 || n_out < 0 ||
      size_t(n_in) + size_t(n_out) > w.size() - 4)
    throw InputError(where + ": the blob counts do not match the names on the line");
  if (n_in < info->min_inputs || n_in > info->max_inputs || n_out < info->min_outputs || n_out > info->max_outputs)
    throw InputError(where + ": unexpected number of inputs or outputs (" + std::to_string(n_in) + ", " +
                     std::to_string(n_out) + ")");
  for (int i = 0; i < n_in; ++i) {
    const std::string name(w[4 + i]);
    auto it = blobs.index.find(name);
    if (it == blobs.index.end())
      throw InputError(where + ": reads blob '" + name + "', which no earlier layer writes");
    if (blobs.readers[it->second]++ > 0)
      throw InputError(where + ": blob '" + name + "' is read by a second layer (ncnn fans a blob out with Split)");
    l.inputs.push_back(it->second);
  }
  for (int i = 0; i < n_out; ++i) {
    const std::string name(w[4 + n_in + i]);
    if (blobs.index.count(name)) throw InputError(where + ": writes blob '" + name + "', which is already written");
    if (blobs.names.size() >= size_t(kMaxCount)) throw InputError(where + ": too many blobs");
    blobs.index[name] = int(blobs.names.size());
    l.outputs.push_back(int(blobs.names.size()));
    blobs.names.push_back(name);
    blobs.readers.push_back(0);
    blobs.channels.push_back(0);
    blobs.scale.push_back(0);
  }
  LayerParams params(where);
  for (size_t i = 4 + size_t(n_in) + size_t(n_out); i < w.size(); ++i) params.add(w[i]);
  parse_params(l, params);
  infer_shapes(l, params, blobs);
  if (l.kind == NcnnLayer::Kind::Convolution) {
    const int64_t want = int64_t(l.num_output) * l.in_channels * l.kernel_h * l.kernel_w;
    if (params.get_int(6, 0) != want)
      params.fail("weight_data_size (key 6) is " + std::to_string(params.get_int(6, 0)) + ", the shapes need " +
                  std::to_string(want));
  }
  return l;
}

void parse_param_file(const std::string& text, NcnnModel& m) {
  std::vector<std::string_view> lines;
  for (auto line : split(text, '\n'))
    if (!words(line).empty()) lines.push_back(line);
  const std::string& path = m.param_path;
  int magic = 0;
  const auto first = lines.empty() ? std::vector<std::string_view>() : words(lines[0]);
  if (first.size() != 1 || !parse_int(first[0], magic) || magic != kMagic)
    throw InputError(path + ": not an ncnn .param file (the first line must be the magic number 7767517)");
  int layer_count = 0, blob_count = 0;
  const auto counts = lines.size() > 1 ? words(lines[1]) : std::vector<std::string_view>();
  if (counts.size() != 2 || !parse_int(counts[0], layer_count) || !parse_int(counts[1], blob_count) ||
      layer_count < 1 || blob_count < 1 || layer_count > kMaxCount || blob_count > kMaxCount)
    throw InputError(path + ": line 2 must hold the layer count and the blob count");
  if (lines.size() - 2 != size_t(layer_count))
    throw InputError(path + ": declares " + std::to_string(layer_count) + " layers but has " +
                     std::to_string(lines.size() - 2) + " layer lines");
  BlobTable blobs;
  std::unordered_map<std::string, int> layer_names;
  for (size_t i = 2; i < lines.size(); ++i) {
    const std::string where = path + ": line " + std::to_string(i + 1);
    NcnnLayer l = parse_layer(words(lines[i]), where, blobs);
    if (!layer_names.emplace(l.name, int(i)).second) throw InputError(where + ": duplicate layer name '" + l.name + "'");
    if (l.kind == NcnnLayer::Kind::Input) {
      if (m.input_blob >= 0) throw InputError(where + ": a second Input layer (only one input is supported)");
      m.input_blob = l.outputs[0];
    }
    m.layers.push_back(std::move(l));
  }
  if (int(blobs.names.size()) != blob_count)
    throw InputError(path + ": declares " + std::to_string(blob_count) + " blobs but its layers write " +
                     std::to_string(blobs.names.size()));
  if (m.input_blob < 0) throw InputError(path + ": has no Input layer");
  for (size_t b = 0; b < blobs.names.size(); ++b) {
    if (blobs.readers[b] > 0) continue;
    if (m.output_blob >= 0)
      throw InputError(path + ": blobs '" + blobs.names[m.output_blob] + "' and '" + blobs.names[b] +
                       "' are both read by no layer (only one output is supported)");
    m.output_blob = int(b);
  }
  if (m.output_blob < 0) throw InputError(path + ": every blob is read by some layer, so there is no output");
  m.blobs = std::move(blobs.names);
  m.blob_channels = std::move(blobs.channels);
  m.blob_scale = std::move(blobs.scale);
}

float half_to_float(uint16_t h) {
  const uint32_t sign = uint32_t(h & 0x8000u) << 16;
  const uint32_t exponent = (h >> 10) & 0x1fu;
  uint32_t mantissa = h & 0x3ffu;
  uint32_t bits;
  if (exponent == 0 && mantissa == 0) {
    bits = sign;
  } else if (exponent == 0) {  // subnormal: normalise it for float's wider exponent
    int shifts = 0;
    while ((mantissa & 0x400u) == 0) {
      mantissa <<= 1;
      ++shifts;
    }
    bits = sign | uint32_t(113 - shifts) << 23 | (mantissa & 0x3ffu) << 13;
  } else if (exponent == 31) {
    bits = sign | 0x7f800000u | mantissa << 13;
  } else {
    bits = sign | (exponent + 112) << 23 | mantissa << 13;
  }
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

// The .bin as ncnn's ModelBin reads it: every layer's arrays one after the other.
class BinReader {
 public:
  BinReader(std::string bytes, const std::string& path) : bytes_(std::move(bytes)), path_(path) {}

  // ncnn's load(count, 0): a 4-byte storage tag, then float16 (padded to 4 bytes) or float32.
  std::vector<float> tagged(size_t count, const NcnnLayer& l) {
    uint32_t tag = 0;
    std::memcpy(&tag, take(4, l), 4);
    std::vector<float> v(count);
    if (tag == kTagFloat16) {
      const char* p = take((2 * count + 3) / 4 * 4, l);
      for (size_t i = 0; i < count; ++i) {
        uint16_t h;
        std::memcpy(&h, p + 2 * i, 2);
        v[i] = half_to_float(h);
      }
    } else if (tag == 0 || tag == kTagFloat32Scaled) {
      v = raw(count, l);
    } else if (tag == kTagInt8) {
      fail(l, "int8 weights are not supported");
    } else {
      char hex[11];
      std::snprintf(hex, sizeof hex, "0x%08X", tag);
      fail(l, std::string("weights with storage tag ") + hex + " (quantised) are not supported");
    }
    check_finite(v, l);
    return v;
  }

  // ncnn's load(count, 1): plain float32.
  std::vector<float> raw(size_t count, const NcnnLayer& l) {
    std::vector<float> v(count);
    if (count > 0) std::memcpy(v.data(), take(4 * count, l), 4 * count);
    check_finite(v, l);
    return v;
  }

  void expect_end() const {
    if (offset_ != bytes_.size())
      throw InputError(path_ + ": " + std::to_string(bytes_.size() - offset_) +
                       " bytes follow the last layer's weights (the .bin does not belong to this .param?)");
  }

 private:
  [[noreturn]] void fail(const NcnnLayer& l, const std::string& why) const {
    throw InputError(path_ + ": layer '" + l.name + "' (" + l.type + "): " + why);
  }
  const char* take(size_t n, const NcnnLayer& l) {
    if (n > bytes_.size() - offset_)
      fail(l, "the file ends inside this layer's weights (truncated download, or a .bin of another model?)");
    const char* p = bytes_.data() + offset_;
    offset_ += n;
    return p;
  }
  void check_finite(const std::vector<float>& v, const NcnnLayer& l) const {
    for (float x : v)
      if (!std::isfinite(x)) fail(l, "a weight is NaN or infinite");
  }

  std::string bytes_;
  const std::string& path_;
  size_t offset_ = 0;
};

void read_weights(NcnnModel& m) {
  BinReader bin(read_whole_file(m.bin_path, "ncnn weight file"), m.bin_path);
  for (NcnnLayer& l : m.layers) {
    if (l.kind == NcnnLayer::Kind::Convolution) {
      l.weight = bin.tagged(size_t(l.num_output) * l.in_channels * l.kernel_h * l.kernel_w, l);
      if (!l.bias.empty()) l.bias = bin.raw(l.bias.size(), l);
      m.parameter_count += int64_t(l.weight.size() + l.bias.size());
    } else if (l.kind == NcnnLayer::Kind::PReLU) {
      l.weight = bin.raw(size_t(l.num_output), l);
      m.parameter_count += int64_t(l.weight.size());
    }
  }
  bin.expect_end();
}

}  // namespace

NcnnModel read_ncnn_model(const std::string& param_path, const std::string& bin_path) {
  NcnnModel m;
  m.param_path = param_path;
  m.bin_path = bin_path;
  parse_param_file(read_whole_file(param_path, "ncnn model file"), m);
  read_weights(m);
  return m;
}

}  // namespace arapgs
