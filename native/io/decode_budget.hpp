// The readers' memory rule (docs/robustness.md, "The memory rule"): how many Gaussians a
// file may decode to, checked before anything that size is allocated.
//
// A compressed file (SPZ, SOG) may decode to at most kCompressedDecodeRatio times its
// bytes on disk, plus kDecodeAllowance: real captures reach 3.5x - 13.4x
// (bench/decode_ratios.py), decompression bombs thousands of times. The uncompressed
// formats (PLY, compressed PLY, .splat) store a fixed number of bytes per Gaussian, so
// their counts are backed by the file's own bytes and only max_gaussians limits them.
// `max_gaussians` >= 0 replaces the ratio by a count the caller accepts (the rare honest
// giant): at most that many Gaussians are read.
#pragma once

#include <cstdint>
#include <string>

namespace arapgs {

constexpr double kCompressedDecodeRatio = 64;
constexpr uint64_t kDecodeAllowance = uint64_t(4) << 20;

// Bytes of the scene's float arrays for `count` Gaussians of SH degree `sh_degree`
// (means, f_dc, opacity, log-scales, rotations, f_rest).
uint64_t decoded_scene_bytes(int64_t count, int sh_degree);

class DecodeBudget {
 public:
  // `format` names the format in messages ("SPZ", "SOG", ...); `ratio` is
  // kCompressedDecodeRatio for the compressed formats, 0 where the count is backed by
  // the file's bytes; `max_gaussians` < 0 means the ratio rule applies.
  DecodeBudget(std::string path, std::string format, double ratio, int64_t max_gaussians);

  // Throws InputError naming the file, the count and the rule when `count` Gaussians at
  // `sh_degree` are more than `bytes_on_disk` may decode to. Remembers the count.
  void admit(int64_t count, int sh_degree, uint64_t bytes_on_disk);

  // The line an allocation failure becomes: the file, what was being decoded, and
  // what to do (std::bad_alloc would reach the user without a file name).
  [[noreturn]] void out_of_memory() const;

  const std::string& path() const { return path_; }
  int64_t max_gaussians() const { return max_gaussians_; }

 private:
  std::string path_, format_;
  double ratio_ = 0;
  int64_t max_gaussians_ = -1;
  int64_t admitted_count_ = -1;
  int admitted_degree_ = 0;
};

}  // namespace arapgs
