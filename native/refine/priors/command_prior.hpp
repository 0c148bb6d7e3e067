// An external program as image prior, for a user's own enhancement install (a diffusion model,
// Real-ESRGAN's command-line tool, ...).
//
// The template is run by /bin/sh with {in} and {out} replaced by (shell-quoted) folder paths:
// {in} holds the renders as 8-bit PNG files view_000.png, view_001.png, ...; the program must
// write an image of the same name (any of .png, .jpg, .jpeg, .exr) per input into {out}, `scale`
// times the input size. Its standard output and error are kept and quoted when it fails.
#pragma once

#include <string>

#include "refine/priors/image_prior.hpp"

namespace arapgs {

class CommandPrior : public ImagePrior {
 public:
  // Throws InputError when the template lacks {in} or {out}, or scale < 1.
  CommandPrior(std::string command_template, int scale);

  std::string describe() const override { return "command:" + template_; }
  int scale() const override { return scale_; }
  // Throws InputError naming the prior when the program cannot start, exits with a non-zero
  // status, or leaves an output missing, unreadable or of the wrong size.
  std::vector<Image> enhance(const std::vector<Image>& images) const override;

 private:
  std::string template_;
  int scale_;
};

// `s` quoted for /bin/sh: in single quotes, with embedded single quotes escaped.
std::string shell_quote(const std::string& s);

}  // namespace arapgs
