#include "camera/text_lines.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>

#include "core/errors.hpp"
#include "core/regular_file.hpp"
#include "core/quoted.hpp"

namespace arapgs {

TextLines::TextLines(const std::string& path) : path_(path) {
  require_regular_file(path);
  in_.open(path, std::ios::binary);
  if (!in_) throw InputError(path + ": cannot open file");
}

bool TextLines::next(std::string& line) {
  if (!std::getline(in_, line)) return false;
  ++line_number_;
  const size_t b = line.find_first_not_of(" \t\r\n");
  const size_t e = line.find_last_not_of(" \t\r\n");
  line = b == std::string::npos ? std::string() : line.substr(b, e - b + 1);
  return true;
}

bool TextLines::next_data(std::string& line) {
  while (next(line))
    if (!line.empty() && line[0] != '#') return true;
  return false;
}

void TextLines::fail(const std::string& message) const {
  throw InputError(path_ + ":" + std::to_string(line_number_) + ": " + message);
}

double TextLines::to_double(std::string_view t, const char* what) const {
  double v = 0;
  const char* end = t.data() + t.size();
  const char* begin = t.data() + (!t.empty() && t[0] == '+' ? 1 : 0);
  auto r = std::from_chars(begin, end, v);
  if (r.ec != std::errc() || r.ptr != end || !std::isfinite(v))
    fail(std::string(what) + ": expected a finite number, got " + quote_bytes(t));
  return v;
}

int64_t TextLines::to_int(std::string_view t, const char* what) const {
  int64_t v = 0;
  const char* end = t.data() + t.size();
  auto r = std::from_chars(t.data(), end, v);
  if (r.ec != std::errc() || r.ptr != end)
    fail(std::string(what) + ": expected an integer, got " + quote_bytes(t));
  return v;
}

std::vector<std::string_view> split_tokens(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

}  // namespace arapgs
