#include "io/decode_budget.hpp"

#include <cstdio>

#include "core/errors.hpp"

namespace arapgs {
namespace {

// "3.0 GB", "88 KB": sizes a user reads at a glance.
std::string human_bytes(double bytes) {
  const char* units[] = {"bytes", "KB", "MB", "GB", "TB"};
  int u = 0;
  while (bytes >= 1000 && u < 4) bytes /= 1000, ++u;
  char text[32];
  std::snprintf(text, sizeof text, u == 0 ? "%.0f %s" : "%.1f %s", bytes, units[u]);
  return text;
}

std::string override_hint(int64_t count) {
  return "if the file is genuine, read it with max_gaussians=" + std::to_string(count) +
         " (CLI: --max-gaussians " + std::to_string(count) + ")";
}

}  // namespace

uint64_t decoded_scene_bytes(int64_t count, int sh_degree) {
  const int rest = 3 * ((sh_degree + 1) * (sh_degree + 1) - 1);
  return static_cast<uint64_t>(count < 0 ? 0 : count) * uint64_t(14 + rest) * sizeof(float);
}

DecodeBudget::DecodeBudget(std::string path, std::string format, double ratio, int64_t max_gaussians)
    : path_(std::move(path)), format_(std::move(format)), ratio_(ratio), max_gaussians_(max_gaussians) {}

void DecodeBudget::admit(int64_t count, int sh_degree, uint64_t bytes_on_disk) {
  const uint64_t decoded = decoded_scene_bytes(count, sh_degree);
  if (max_gaussians_ >= 0) {
    if (count > max_gaussians_)
      throw InputError(path_ + ": holds " + std::to_string(count) + " Gaussians (" + human_bytes(double(decoded)) +
                       " decoded), more than max_gaussians=" + std::to_string(max_gaussians_));
  } else if (ratio_ > 0 && double(decoded) > ratio_ * double(bytes_on_disk) + double(kDecodeAllowance)) {
    throw InputError(path_ + ": declares " + std::to_string(count) + " Gaussians (SH degree " +
                     std::to_string(sh_degree) + ", " + human_bytes(double(decoded)) + " decoded) in " +
                     human_bytes(double(bytes_on_disk)) + " on disk, more than the " +
                     std::to_string(int(ratio_)) + "x its size a " + format_ +
                     " file may decode to (real captures reach under 14x; a decompression bomb or a "
                     "corrupt file); " + override_hint(count));
  }
  admitted_count_ = count;
  admitted_degree_ = sh_degree;
}

void DecodeBudget::out_of_memory() const {
  if (admitted_count_ < 0) throw InputError(path_ + ": not enough memory to read the file");
  throw InputError(path_ + ": not enough memory to decode its " + std::to_string(admitted_count_) + " Gaussians (" +
                   human_bytes(double(decoded_scene_bytes(admitted_count_, admitted_degree_))) +
                   " decoded); free memory, or read fewer with max_gaussians");
}

}  // namespace arapgs
