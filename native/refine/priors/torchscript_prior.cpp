// TorchScript prior: torch::jit::load and a probe run that fixes the scale.
#include "refine/priors/torchscript_prior.hpp"

#include <torch/script.h>

#include "core/errors.hpp"
#include "refine/image_tensor.hpp"

namespace arapgs {

struct TorchScriptPrior::Module {
  mutable torch::jit::script::Module module;
};

namespace {

// A libtorch error without its C++ backtrace: the first line, and the last one
// where the TorchScript interpreter puts the Python-level error ("RuntimeError: ...").
std::string short_message(const std::exception& e) {
  const auto* c10_error = dynamic_cast<const c10::Error*>(&e);
  std::string m = c10_error ? c10_error->what_without_backtrace() : e.what();
  while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
  const auto first_end = m.find('\n');
  if (first_end == std::string::npos) return m.substr(0, 400);
  const std::string last = m.substr(m.find_last_of('\n') + 1);
  return (m.substr(0, first_end) + " ... " + last).substr(0, 400);
}

// Runs the module on (1, 3, h, w); any failure becomes an InputError naming the prior.
torch::Tensor run_module(torch::jit::script::Module& m, const torch::Tensor& x, const std::string& what) {
  torch::NoGradGuard no_grad;
  torch::IValue out;
  try {
    out = m.forward({x});
  } catch (const std::exception& e) {
    throw InputError(what + ": the module failed on a " + std::to_string(x.size(3)) + "x" +
                     std::to_string(x.size(2)) + " image: " + short_message(e));
  }
  if (!out.isTensor()) throw InputError(what + ": forward() must return a tensor");
  torch::Tensor y = out.toTensor();
  if (y.dim() == 3) y = y.unsqueeze(0);
  if (y.dim() != 4 || y.size(0) != 1 || y.size(1) != 3)
    throw InputError(what + ": forward() must return a (1, 3, H, W) tensor, got " + std::to_string(y.dim()) +
                     " dimensions");
  return y.to(torch::kFloat32);
}

}  // namespace

TorchScriptPrior::TorchScriptPrior(const std::string& path) : module_(std::make_unique<Module>()), path_(path) {
  const std::string what = describe();
  try {
    module_->module = torch::jit::load(path, torch::kCPU);
  } catch (const std::exception& e) {
    throw InputError(what + ": cannot be loaded as a TorchScript module: " + short_message(e));
  }
  module_->module.eval();
  const int side = 16;
  torch::Tensor y = run_module(module_->module, torch::full({1, 3, side, side}, 0.5f), what);
  if (y.size(2) != y.size(3) || y.size(2) % side != 0 || y.size(2) == 0)
    throw InputError(what + ": a 16x16 input gave a " + std::to_string(y.size(3)) + "x" + std::to_string(y.size(2)) +
                     " output; the output must be the input scaled by one integer factor");
  scale_ = int(y.size(2) / side);
}

TorchScriptPrior::~TorchScriptPrior() = default;

std::vector<Image> TorchScriptPrior::enhance(const std::vector<Image>& images) const {
  std::vector<Image> out;
  for (const Image& img : images) {
    torch::Tensor y = run_module(module_->module, image_to_tensor(img), describe());
    Image result = tensor_to_image(y);
    check_enhanced(img, result, scale_, describe());
    for (float& v : result.data) v = std::min(1.f, std::max(0.f, v));
    out.push_back(std::move(result));
  }
  return out;
}

}  // namespace arapgs
