// What every harness shares: a scratch folder for the input files (the readers take
// paths), the splitting of one fuzz input into several files, and the rule for which
// exceptions are a reader's expected refusals.
//
// A refusal is InputError / std::invalid_argument whose message names the input (the
// file or folder it was given, as the engine's errors do) or std::runtime_error.
// Anything else escapes the harness on purpose: libFuzzer reports an uncaught
// exception as a crash, and a refusal that does not name its input aborts, so both
// are findings, like the crashes, leaks, UB, oversized allocations and hangs that the
// sanitizers and libFuzzer's limits catch.
#pragma once

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace arapgs::fuzz {

// A folder of this process's own (/dev/shm when there is one, so a run does not wear
// a disk), emptied before every input so no file of an earlier input survives into
// the next one; removed when the process ends normally.
class ScratchFolder {
 public:
  explicit ScratchFolder(const char* harness) {
    const char* base = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp";
    path_ = std::string(base) + "/arapgs-" + harness + "-" + std::to_string(::getpid());
    std::filesystem::create_directories(path_);
  }
  ~ScratchFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

  void clear() {
    for (const auto& entry : std::filesystem::directory_iterator(path_)) std::filesystem::remove_all(entry.path());
  }

  // Writes `bytes` to <folder>/<name> and returns that path.
  std::string write(const std::string& name, const void* bytes, size_t size) {
    const std::string file = path_ + "/" + name;
    std::FILE* f = std::fopen(file.c_str(), "wb");
    if (!f || (size && std::fwrite(bytes, 1, size, f) != size) || std::fclose(f) != 0) {
      std::perror(file.c_str());
      std::abort();  // the harness's own failure, not the reader's
    }
    return file;
  }
  std::string write(const std::string& name, const std::string& bytes) {
    return write(name, bytes.data(), bytes.size());
  }

 private:
  std::string path_;
};

// The separator between the files packed into one input (fuzz/dictionaries/*.dict
// hold it, so the fuzzer can add and remove files).
inline constexpr char kFileSeparator[] = "\n%%arapgs-next-file%%\n";

// Splits an input into at most `max_files` parts at kFileSeparator; the last part
// keeps any further separators.
inline std::vector<std::string> split_files(const uint8_t* data, size_t size, size_t max_files) {
  const std::string all(reinterpret_cast<const char*>(data), size);
  const std::string sep(kFileSeparator);
  std::vector<std::string> parts;
  size_t begin = 0;
  while (parts.size() + 1 < max_files) {
    const size_t at = all.find(sep, begin);
    if (at == std::string::npos) break;
    parts.push_back(all.substr(begin, at - begin));
    begin = at + sep.size();
  }
  parts.push_back(all.substr(begin));
  return parts;
}

// Runs `read`, accepting the refusals described above. `input` is the path (or
// source name) every InputError / std::invalid_argument message must contain.
template <class Read>
void expect_clean_refusal(const std::string& input, Read&& read) {
  try {
    read();
  } catch (const std::invalid_argument& e) {  // InputError is one
    if (std::strstr(e.what(), input.c_str()) == nullptr) {
      std::fprintf(stderr, "refusal does not name the input '%s': %s\n", input.c_str(), e.what());
      std::abort();
    }
  } catch (const std::runtime_error&) {
  }
}

}  // namespace arapgs::fuzz
