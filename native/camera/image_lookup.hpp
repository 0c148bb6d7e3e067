// Finding a dataset's image files from the names its camera file stores.
#pragma once

#include <functional>
#include <string>
#include <utility>

namespace arapgs {

// Reads (width, height) from an image file's header; supplied by the image area
// when it is built (the camera area does not depend on it).
using ImageSizeReader = std::function<std::pair<int, int>(const std::string& path)>;

// The existing file for `reference` inside `folder`: the reference as given, then
// (when it has no known image extension) with .png, .jpg, .jpeg, .JPG, .PNG, .exr
// appended, then its file name alone inside `folder`. "" when none exists.
std::string find_image_file(const std::string& folder, const std::string& reference);

}  // namespace arapgs
