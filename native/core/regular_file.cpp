#include "core/regular_file.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include "core/errors.hpp"

namespace arapgs {

std::string regular_file_problem(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return errno == ENOENT ? "not found" : std::strerror(errno);
  if (S_ISDIR(st.st_mode)) return "a folder";
  if (S_ISREG(st.st_mode)) return "";
  if (S_ISFIFO(st.st_mode)) return "a FIFO (named pipe)";
  if (S_ISSOCK(st.st_mode)) return "a socket";
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) return "a device";
  return "not a regular file";
}

void require_regular_file(const std::string& path, const char* what) {
  const std::string problem = regular_file_problem(path);
  if (problem.empty()) return;
  if (problem == "not found") throw InputError(path + ": " + what + " not found");
  if (problem == "a folder") throw InputError(path + ": a folder, not a " + what);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw InputError(path + ": cannot open the " + what + " (" + problem + ")");
  throw InputError(path + ": " + problem + ", not a " + what + " (only regular files are read)");
}

}  // namespace arapgs
