// The prior factory: parses the spec, finds the model, constructs the prior.
#include "refine/priors/make_prior.hpp"

#include <sys/stat.h>

#include "core/errors.hpp"
#include "refine/priors/esrgan_prior.hpp"
#include "refine/priors/identity_prior.hpp"
#if ARAPGS_WITH_IMAGES
#include "refine/priors/command_prior.hpp"
#endif
#include "refine/priors/torchscript_prior.hpp"

namespace arapgs {

namespace {

bool is_file(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::unique_ptr<ImagePrior> make_esrgan(const std::string& arg, const PriorOptions& o) {
  const std::string size = arg.empty() ? "slim" : arg;
  if (size == "slim" || size == "medium" || size == "thick") {
    const std::string path = o.model_cache + "/esrgan-" + size + "/models/x2/model.json";
    if (o.model_cache.empty() || !is_file(path))
      throw InputError("prior esrgan:" + size + ": model not found at '" + path +
                       "'. Fetch it with 'bash scripts/setup.sh' (runs npm pack @upscalerjs/esrgan-" + size +
                       " into the model cache), or set ARAPGS_MODEL_CACHE to a folder that holds esrgan-" + size +
                       "/models/x2/model.json");
    return std::make_unique<EsrganPrior>(path, 0.f, "esrgan:" + size);
  }
  if (!is_file(arg))
    throw InputError("prior esrgan:" + arg + ": no such model file (expected slim, medium, thick or a model.json path)");
  return std::make_unique<EsrganPrior>(arg, 0.f, "esrgan:" + arg);
}

}  // namespace

std::unique_ptr<ImagePrior> make_prior(const std::string& spec, const PriorOptions& options) {
  const auto colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (kind == "none" && arg.empty()) return std::make_unique<IdentityPrior>();
  if (kind == "esrgan") return make_esrgan(arg, options);
  if (kind == "torchscript") {
    if (arg.empty()) throw InputError("prior 'torchscript:PATH': the path is missing");
    if (!is_file(arg)) throw InputError("prior torchscript:" + arg + ": no such file");
    return std::make_unique<TorchScriptPrior>(arg);
  }
  if (kind == "command") {
#if ARAPGS_WITH_IMAGES
    return std::make_unique<CommandPrior>(arg, options.command_scale);
#else
    throw InputError("prior 'command:...': this build has no image I/O (CMake option ARAPGS_WITH_IMAGES is OFF)");
#endif
  }
  throw InputError("prior '" + spec + "': unknown kind; use esrgan[:slim|medium|thick|PATH], torchscript:PATH, "
                   "command:TEMPLATE or none");
}

}  // namespace arapgs
