#include "core/quoted.hpp"

#include <cstdint>

namespace arapgs {
namespace {

// Length of the well-formed UTF-8 sequence starting at s[i] (1-4), or 0 when the
// bytes there are not one (overlong forms, surrogates and code points past U+10FFFF
// included, as Python's strict decoder refuses them).
size_t utf8_sequence(std::string_view s, size_t i) {
  const auto b = [&](size_t k) { return static_cast<uint8_t>(s[i + k]); };
  const size_t left = s.size() - i;
  const uint8_t c = b(0);
  if (c < 0x80) return 1;
  auto cont = [&](size_t k) { return k < left && (b(k) & 0xC0) == 0x80; };
  if (c >= 0xC2 && c <= 0xDF) return cont(1) ? 2 : 0;
  if (c >= 0xE0 && c <= 0xEF) {
    if (!cont(1) || !cont(2)) return 0;
    if (c == 0xE0 && b(1) < 0xA0) return 0;  // overlong
    if (c == 0xED && b(1) > 0x9F) return 0;  // UTF-16 surrogate
    return 3;
  }
  if (c >= 0xF0 && c <= 0xF4) {
    if (!cont(1) || !cont(2) || !cont(3)) return 0;
    if (c == 0xF0 && b(1) < 0x90) return 0;  // overlong
    if (c == 0xF4 && b(1) > 0x8F) return 0;  // past U+10FFFF
    return 4;
  }
  return 0;
}

void append_escaped(std::string& out, std::string_view s, bool escape_quotes) {
  static const char* hex = "0123456789abcdef";
  for (size_t i = 0; i < s.size();) {
    const uint8_t c = static_cast<uint8_t>(s[i]);
    const size_t n = utf8_sequence(s, i);
    if (n > 1) {
      out.append(s.substr(i, n));
      i += n;
      continue;
    }
    if (n == 1 && c >= 0x20 && c != 0x7F && !(escape_quotes && (c == '\'' || c == '\\'))) {
      out.push_back(static_cast<char>(c));
    } else if (n == 1 && escape_quotes && (c == '\'' || c == '\\')) {
      out.push_back('\\');
      out.push_back(static_cast<char>(c));
    } else {
      out += "\\x";
      out.push_back(hex[c >> 4]);
      out.push_back(hex[c & 15]);
    }
    ++i;
  }
}

}  // namespace

std::string quote_bytes(std::string_view bytes, size_t max_bytes) {
  std::string_view shown = bytes.substr(0, max_bytes);
  // Never cut a UTF-8 sequence in two: back up to its first byte.
  if (shown.size() < bytes.size())
    while (!shown.empty() && (static_cast<uint8_t>(bytes[shown.size()]) & 0xC0) == 0x80)
      shown.remove_suffix(1);
  std::string out = "'";
  append_escaped(out, shown, true);
  out += "'";
  if (shown.size() < bytes.size()) out += "... (" + std::to_string(bytes.size()) + " bytes)";
  return out;
}

std::string printable(std::string_view bytes) {
  std::string out;
  append_escaped(out, bytes, false);
  return out;
}

std::string excerpt(std::string_view text, size_t max_bytes) {
  if (text.size() <= max_bytes) return printable(text);
  std::string_view shown = text.substr(0, max_bytes);
  while (!shown.empty() && (static_cast<uint8_t>(text[shown.size()]) & 0xC0) == 0x80) shown.remove_suffix(1);
  return printable(shown) + "... (" + std::to_string(text.size()) + " bytes)";
}

}  // namespace arapgs
