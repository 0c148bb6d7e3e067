// Reading and writing antimatter15 ".splat": no header, 32 bytes per splat —
// position 3×f32, linear scale 3×f32, RGBA 4×u8 (0.5 + C0·f_dc and
// sigmoid(opacity), ×255), rotation 4×u8 (q/|q|·128 + 128, w x y z). No SH.
//
// Decoding follows splat-transform 2.7.1's reader (readers/read-splat.ts) operation
// for operation: colour byte/255, alpha clamped to [1e-6, 1 − 1e-6] before the
// logit, rotation byte/255·2 − 1 normalised (a zero vector becomes the identity).
// Encoding follows the format's own writer (antimatter15's convert.py) but rounds
// where it truncates, halving the error: colour and alpha within 1/510 of the value
// (colours outside [0, 1] clamp to 0 or 1), each rotation component within 1/127.5
// of the reader's scaled quaternion.
#include <cmath>
#include <cstring>
#include <vector>

#include "core/errors.hpp"
#include "core/sh_basis.hpp"
#include "formats/format_io.hpp"
#include "io/atomic_file.hpp"
#include "io/mapped_file.hpp"

namespace arapgs {

namespace {

constexpr size_t kRecordBytes = 32;
constexpr size_t kColourOffset = 24, kRotationOffset = 28;
constexpr double kAlphaEpsilon = 1e-6;

// A byte from a value the byte scales to [0, 255], rounded and clamped (NaN → 0).
uint8_t clamped_byte(double scaled) {
  const double r = std::floor(scaled + 0.5);
  if (!(r > 0)) return 0;
  return static_cast<uint8_t>(r > 255 ? 255 : r);
}

void encode_rotation(const float* q, uint8_t out[4]) {
  const double len = std::sqrt(double(q[0]) * q[0] + double(q[1]) * q[1] + double(q[2]) * q[2] + double(q[3]) * q[3]);
  if (!(len > 0) || !std::isfinite(len)) {  // no rotation to keep: the identity
    out[0] = 255, out[1] = out[2] = out[3] = 128;
    return;
  }
  for (int c = 0; c < 4; ++c) out[c] = clamped_byte(q[c] / len * 128.0 + 128.0);
}

void encode_splat(const GaussianScene& s, size_t i, uint8_t* rec) {
  float v[6];
  for (int a = 0; a < 3; ++a) {
    v[a] = s.means[3 * i + a];
    v[3 + a] = static_cast<float>(std::exp(double(s.log_scales[3 * i + a])));
  }
  std::memcpy(rec, v, sizeof v);
  for (int c = 0; c < 3; ++c) rec[kColourOffset + c] = clamped_byte((0.5 + sh::kC0 * s.f_dc[3 * i + c]) * 255.0);
  rec[kColourOffset + 3] = clamped_byte(255.0 / (1.0 + std::exp(-double(s.opacity[i]))));
  encode_rotation(&s.rotations[4 * i], rec + kRotationOffset);
}

void decode_rotation(const uint8_t in[4], float* q) {
  double r[4], sum = 0;
  for (int c = 0; c < 4; ++c) r[c] = (in[c] / 255.0) * 2.0 - 1.0, sum += r[c] * r[c];
  const double len = std::sqrt(sum);
  if (len > 0) {
    for (int c = 0; c < 4; ++c) q[c] = static_cast<float>(r[c] / len);
  } else {
    q[0] = 1, q[1] = q[2] = q[3] = 0;
  }
}

void decode_splat(const uint8_t* rec, size_t i, GaussianScene& s) {
  float v[6];
  std::memcpy(v, rec, sizeof v);
  for (int a = 0; a < 3; ++a) {
    s.means[3 * i + a] = v[a];
    s.log_scales[3 * i + a] = static_cast<float>(std::log(double(v[3 + a])));  // 0 or negative: non-finite, refused later
    s.f_dc[3 * i + a] = static_cast<float>((rec[kColourOffset + a] / 255.0 - 0.5) / sh::kC0);
  }
  const double alpha = std::fmin(1.0 - kAlphaEpsilon, std::fmax(kAlphaEpsilon, rec[kColourOffset + 3] / 255.0));
  s.opacity[i] = static_cast<float>(std::log(alpha / (1.0 - alpha)));
  decode_rotation(rec + kRotationOffset, &s.rotations[4 * i]);
}

}  // namespace

GaussianScene read_splat(const std::string& path, SceneReadInfo& info, DecodeBudget& budget) {
  MappedFile file(path);
  if (file.size() == 0) throw InputError(path + ": the file is empty (a .splat file holds 32 bytes per splat)");
  if (file.size() % kRecordBytes != 0)
    throw InputError(path + ": a .splat file holds 32 bytes per splat, but this one has " +
                     std::to_string(file.size()) + " bytes (truncated or not a .splat file)");
  const int64_t n = static_cast<int64_t>(file.size() / kRecordBytes);
  budget.admit(n, 0, file.size());
  GaussianScene scene;
  scene.allocate(n, 0, false);
  const auto* data = reinterpret_cast<const uint8_t*>(file.data());
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < n; ++i) decode_splat(data + size_t(i) * kRecordBytes, size_t(i), scene);
  info.detail = "splat";
  return scene;
}

void write_splat(const GaussianScene& scene, const std::string& path) {
  const int64_t n = scene.count;
  // .splat has no header: a file of no splats is an empty file, which readers refuse (it
  // cannot be told from a failed download), so it is not written.
  if (n == 0)
    throw InputError(path + ": a .splat file of 0 splats would be an empty file, which no reader takes; "
                     "nothing written (choose another format for an empty scene)");
  std::vector<uint8_t> records(static_cast<size_t>(n) * kRecordBytes);
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < n; ++i) encode_splat(scene, size_t(i), records.data() + size_t(i) * kRecordBytes);
  AtomicFile out(path);
  out.write(records.data(), records.size());
  out.commit();
}

}  // namespace arapgs
