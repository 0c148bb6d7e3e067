// Line-by-line reading of whitespace-separated text files, with line numbers
// for error messages. Numbers are parsed with std::from_chars (locale-independent).
#pragma once

#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace arapgs {

class TextLines {
 public:
  explicit TextLines(const std::string& path);  // throws InputError when it cannot be opened

  // Next line (trimmed); false at the end of the file.
  bool next(std::string& line);
  // Next line that is neither empty nor a '#' comment.
  bool next_data(std::string& line);
  int line_number() const { return line_number_; }
  const std::string& path() const { return path_; }

  // "path:line: message" as an InputError.
  [[noreturn]] void fail(const std::string& message) const;

  // Parsers that fail() naming `what` when the token is not a number.
  double to_double(std::string_view token, const char* what) const;
  int64_t to_int(std::string_view token, const char* what) const;

 private:
  std::ifstream in_;
  std::string path_;
  int line_number_ = 0;
};

// Splits on spaces and tabs.
std::vector<std::string_view> split_tokens(std::string_view line);

}  // namespace arapgs
