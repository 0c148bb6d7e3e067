// Running an external enhancement program on a folder of renders (needs the image I/O area).
#include "refine/priors/command_prior.hpp"

#if ARAPGS_WITH_IMAGES

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/errors.hpp"
#include "image/image_io.hpp"

extern char** environ;

namespace arapgs {

namespace fs = std::filesystem;

namespace {

// A fresh folder under $TMPDIR (or /tmp), removed with its contents on destruction.
struct TempFolder {
  fs::path path;
  TempFolder() {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/arapgs-prior-XXXXXX";
    if (!::mkdtemp(pattern.data())) throw OutputError("command prior: cannot create a temporary folder: " + std::string(std::strerror(errno)));
    path = pattern;
  }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string replace_all(std::string s, const std::string& key, const std::string& value) {
  for (size_t at = s.find(key); at != std::string::npos; at = s.find(key, at + value.size()))
    s.replace(at, key.size(), value);
  return s;
}

std::string last_lines(const fs::path& log, int lines) {
  std::ifstream in(log);
  std::vector<std::string> all;
  for (std::string line; std::getline(in, line);) all.push_back(line);
  std::string out;
  for (size_t i = all.size() > size_t(lines) ? all.size() - lines : 0; i < all.size(); ++i)
    out += (out.empty() ? "" : " | ") + all[i];
  return out.empty() ? "(no output)" : out;
}

// Runs `command` with /bin/sh, stdout and stderr into `log`; returns the wait status.
int run_shell(const std::string& command, const fs::path& log, const std::string& what) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, "/bin/sh", &actions, nullptr, const_cast<char* const*>(argv), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw InputError(what + ": cannot start /bin/sh: " + std::strerror(rc));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw InputError(what + ": waiting for the program failed: " + std::strerror(errno));
  return status;
}

std::string view_name(size_t i) {
  char name[32];
  std::snprintf(name, sizeof(name), "view_%03zu", i);
  return name;
}

fs::path find_output(const fs::path& out, const std::string& stem, const std::string& what) {
  for (const char* ext : {".png", ".jpg", ".jpeg", ".exr"})
    if (fs::exists(out / (stem + ext))) return out / (stem + ext);
  std::string found;
  for (const auto& e : fs::directory_iterator(out)) found += (found.empty() ? "" : ", ") + e.path().filename().string();
  throw InputError(what + ": wrote no " + stem + ".png (or .jpg/.exr) into {out}; found: " +
                   (found.empty() ? "nothing" : found));
}

}  // namespace

std::string shell_quote(const std::string& s) { return "'" + replace_all(s, "'", "'\\''") + "'"; }

CommandPrior::CommandPrior(std::string command_template, int scale) : template_(std::move(command_template)), scale_(scale) {
  if (template_.find("{in}") == std::string::npos || template_.find("{out}") == std::string::npos)
    throw InputError("prior command:" + template_ + ": the template must contain both {in} and {out}");
  if (scale_ < 1) throw InputError("prior command: the output scale must be >= 1, got " + std::to_string(scale_));
}

std::vector<Image> CommandPrior::enhance(const std::vector<Image>& images) const {
  const std::string what = describe();
  TempFolder tmp;
  const fs::path in = tmp.path / "in", out = tmp.path / "out", log = tmp.path / "log.txt";
  fs::create_directory(in);
  fs::create_directory(out);
  for (size_t i = 0; i < images.size(); ++i) write_image(images[i], (in / (view_name(i) + ".png")).string());
  const std::string command =
      replace_all(replace_all(template_, "{in}", shell_quote(in.string())), "{out}", shell_quote(out.string()));
  const int status = run_shell(command, log, what);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw InputError(what + ": " +
                     (WIFEXITED(status) ? "exited with status " + std::to_string(WEXITSTATUS(status))
                                        : "was killed by signal " + std::to_string(WTERMSIG(status))) +
                     ": " + last_lines(log, 3));
  std::vector<Image> result;
  for (size_t i = 0; i < images.size(); ++i) {
    Image img = read_image(find_output(out, view_name(i), what).string());
    check_enhanced(images[i], img, scale_, what);
    for (float& v : img.data) v = std::min(1.f, std::max(0.f, v));
    result.push_back(std::move(img));
  }
  return result;
}

}  // namespace arapgs

#endif  // ARAPGS_WITH_IMAGES
