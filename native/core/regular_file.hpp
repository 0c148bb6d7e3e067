// Input files are regular files: opening a FIFO without a writer blocks forever, and a
// device or socket is never a scene, a recipe or a camera file. Every reader checks
// this before it opens a path.
#pragma once

#include <string>

namespace arapgs {

// Throws InputError naming `path` when it does not exist, is a folder, or is not a
// regular file (FIFO, socket, device). `what` names the kind of file expected in the
// message ("splat file", "camera file", ...).
void require_regular_file(const std::string& path, const char* what = "file");

}  // namespace arapgs
