// Input files are regular files: opening a FIFO without a writer blocks forever, and a
// device or socket is never a scene, a recipe or a camera file. Every reader checks
// this before it opens a path.
#pragma once

#include <string>

namespace arapgs {

// Why `path` cannot be read as a file ("not found", "a folder", "a FIFO (named pipe)", ...),
// or "" when it is a regular file.
std::string regular_file_problem(const std::string& path);

// Throws InputError "PATH: <what> not found" / "PATH: a folder, not a <what>" / "PATH: a FIFO
// (named pipe), not a <what> (only regular files are read)" unless `path` is a regular file.
void require_regular_file(const std::string& path, const char* what = "file");

}  // namespace arapgs
