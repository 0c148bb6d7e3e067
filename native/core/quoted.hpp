// Bytes of an input shown in a message: quoted, cut to a length a message can carry,
// and escaped so that the message stays valid UTF-8 whatever the file held (a
// message that is not UTF-8 reaches Python as an empty ValueError).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace arapgs {

// Longest run of input bytes a message quotes.
constexpr size_t kMaxQuotedBytes = 80;

// 'text' with every byte that is not part of printable UTF-8 written as \xNN (and
// quotes and backslashes escaped); input longer than max_bytes is cut and followed by
// "... (N bytes)".
std::string quote_bytes(std::string_view bytes, size_t max_bytes = kMaxQuotedBytes);

// The same escaping without quotes or cutting: for a file name, which a message must
// show whole (an OS path is bytes; it may not be UTF-8).
std::string printable(std::string_view bytes);

// A message from a library that may quote input (nlohmann's parse errors quote the
// token they stopped at): escaped as printable() does and cut after max_bytes.
std::string excerpt(std::string_view text, size_t max_bytes = 4 * kMaxQuotedBytes);

}  // namespace arapgs
