#include "camera/image_lookup.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <vector>

namespace arapgs {

namespace fs = std::filesystem;

namespace {

const char* const kExtensions[] = {".png", ".jpg", ".jpeg", ".JPG", ".JPEG", ".PNG", ".exr", ".EXR"};

bool has_image_extension(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".exr" || ext == ".tif" || ext == ".tiff";
}

std::string existing_variant(const fs::path& p) {
  std::error_code ec;
  if (fs::is_regular_file(p, ec)) return p.lexically_normal().string();
  if (has_image_extension(p)) return "";
  for (const char* ext : kExtensions) {
    fs::path q = p;
    q += ext;
    if (fs::is_regular_file(q, ec)) return q.lexically_normal().string();
  }
  return "";
}

}  // namespace

std::string find_image_file(const std::string& folder, const std::string& reference) {
  const fs::path ref(reference);
  const fs::path base = ref.is_absolute() ? ref : fs::path(folder) / ref;
  std::string found = existing_variant(base);
  if (found.empty() && ref.has_parent_path()) found = existing_variant(fs::path(folder) / ref.filename());
  return found.empty() ? found : fs::absolute(found).lexically_normal().string();
}

}  // namespace arapgs
