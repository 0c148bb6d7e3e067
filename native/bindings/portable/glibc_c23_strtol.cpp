// The C23 strtol family of glibc 2.38+ (__isoc23_strtol, _strtoul, _strtoll, _strtoull),
// defined inside the portable modules (arapgs_portable_module in native/CMakeLists.txt).
//
// glibc 2.38+ headers turn every strtol-family call into a call of __isoc23_strtol & co.
// when _GNU_SOURCE is defined, which g++ always defines, and GCC 14's libstdc++.a calls
// them too (eh_alloc.cpp reads GLIBCXX_TUNABLES). Those symbols exist only from
// GLIBC_2.38, so a module built on Debian 13 would refuse to load on glibc 2.35 - 2.37
// (Ubuntu 22.04, Debian 12). Defined here on top of the C99 functions (strtol@GLIBC_2.2.5,
// which glibc keeps), they bind inside the module and no GLIBC_2.38 symbol is needed.
// The one C23 difference is kept: with base 0 or 2, "0b"/"0B" followed by a binary digit
// is a binary number (tests/test_portable_core.py compares them with glibc's own).
// Compiled to nothing on older glibc, whose headers call strtol itself.
#include <features.h>

#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 38))
#include <cerrno>
#include <climits>

// The C99 functions under their own symbol names (no <cstdlib>: it declares the C23 ones).
extern "C" long arapgs_c99_strtol(const char*, char**, int) __asm__("strtol");
extern "C" unsigned long arapgs_c99_strtoul(const char*, char**, int) __asm__("strtoul");

namespace {

bool is_space(char c) { return c == ' ' || (c >= '\t' && c <= '\r'); }

// The first binary digit of a subject sequence "[space][sign]0b<binary digit>..." when base is
// 0 or 2 (negative set from the sign), or nullptr: then the C99 function reads it the same way.
const char* binary_digits(const char* s, int base, bool& negative) {
  if (base != 0 && base != 2) return nullptr;
  while (is_space(*s)) ++s;
  negative = *s == '-';
  if (*s == '+' || *s == '-') ++s;
  if (s[0] == '0' && (s[1] == 'b' || s[1] == 'B') && (s[2] == '0' || s[2] == '1')) return s + 2;
  return nullptr;
}

// The magnitude of the binary digits at p (overflow set beyond 64 bits); *end after them.
unsigned long read_binary(const char* p, char** end, bool& overflow) {
  unsigned long value = 0;
  overflow = false;
  for (; *p == '0' || *p == '1'; ++p) {
    if (value > (ULONG_MAX >> 1)) overflow = true;
    value = (value << 1) | static_cast<unsigned long>(*p - '0');
  }
  if (end) *end = const_cast<char*>(p);
  return value;
}

long c23_strtol(const char* s, char** end, int base) {
  bool negative = false, overflow = false;
  const char* digits = binary_digits(s, base, negative);
  if (digits == nullptr) return arapgs_c99_strtol(s, end, base);
  const unsigned long magnitude = read_binary(digits, end, overflow);
  const unsigned long limit = negative ? static_cast<unsigned long>(LONG_MAX) + 1 : LONG_MAX;
  if (overflow || magnitude > limit) {
    errno = ERANGE;
    return negative ? LONG_MIN : LONG_MAX;
  }
  return negative ? static_cast<long>(0 - magnitude) : static_cast<long>(magnitude);
}

unsigned long c23_strtoul(const char* s, char** end, int base) {
  bool negative = false, overflow = false;
  const char* digits = binary_digits(s, base, negative);
  if (digits == nullptr) return arapgs_c99_strtoul(s, end, base);
  const unsigned long magnitude = read_binary(digits, end, overflow);
  if (overflow) {
    errno = ERANGE;
    return ULONG_MAX;
  }
  return negative ? 0 - magnitude : magnitude;
}

}  // namespace

static_assert(sizeof(long) == sizeof(long long), "LP64: the long long functions are the long ones");

extern "C" {
__attribute__((visibility("hidden"))) long __isoc23_strtol(const char* s, char** end, int base) {
  return c23_strtol(s, end, base);
}
__attribute__((visibility("hidden"))) unsigned long __isoc23_strtoul(const char* s, char** end, int base) {
  return c23_strtoul(s, end, base);
}
__attribute__((visibility("hidden"))) long long __isoc23_strtoll(const char* s, char** end, int base) {
  return c23_strtol(s, end, base);
}
__attribute__((visibility("hidden"))) unsigned long long __isoc23_strtoull(const char* s, char** end, int base) {
  return c23_strtoul(s, end, base);
}
}
#endif
