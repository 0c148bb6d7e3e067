// The glibc 2.28 floor of the portable modules (docs/platforms.md, "glibc 2.28").
//
// Built on glibc 2.36 (Debian 12) or 2.41 (Debian 13), a module binds each glibc
// function to its newest version. For the functions below that version is newer
// than 2.28 (the glibc of Rocky / Alma 8 and of official Blender's own build), while
// an older version with the same behaviour exists in every glibc: the link
// (-Wl,--wrap=NAME for each, arapgs_portable_module in native/CMakeLists.txt) sends
// every reference to NAME, those of the static libstdc++ and libgcc included, to
// __wrap_NAME here, which calls the old version (.symver pins it). Three have no old
// version at all and are provided here instead: stat/fstat/fstat64 (exported only
// since 2.33; before, the headers called __xstat & co.), __libc_single_threaded
// (2.32; libstdc++ reads it to skip atomics) and _dl_find_object (2.35; GCC 12+'s
// unwinder finds a frame's unwind table with it).
// tests/test_portable_core.py checks that no version above GLIBC_2.28 is left,
// naming the symbol when one is.
#ifndef _GNU_SOURCE
#define _GNU_SOURCE 1
#endif
#include <dlfcn.h>
#include <link.h>
#include <pthread.h>
#include <sys/stat.h>

#include <cstdint>

#define ARAPGS_PIN(local, symbol_at_version) __asm__(".symver " #local "," symbol_at_version)

extern "C" {

// libm: exp, log and pow got new versions in 2.29 (the same code without the SVID
// error wrapper), hypot in 2.35; the GLIBC_2.2.5 versions compute the same values.
double arapgs_exp_2_2_5(double);
double arapgs_log_2_2_5(double);
double arapgs_pow_2_2_5(double, double);
double arapgs_hypot_2_2_5(double, double);
ARAPGS_PIN(arapgs_exp_2_2_5, "exp@GLIBC_2.2.5");
ARAPGS_PIN(arapgs_log_2_2_5, "log@GLIBC_2.2.5");
ARAPGS_PIN(arapgs_pow_2_2_5, "pow@GLIBC_2.2.5");
ARAPGS_PIN(arapgs_hypot_2_2_5, "hypot@GLIBC_2.2.5");
double __wrap_exp(double x) { return arapgs_exp_2_2_5(x); }
double __wrap_log(double x) { return arapgs_log_2_2_5(x); }
double __wrap_pow(double x, double y) { return arapgs_pow_2_2_5(x, y); }
double __wrap_hypot(double x, double y) { return arapgs_hypot_2_2_5(x, y); }

// libpthread was merged into libc in 2.34, which gave these functions a GLIBC_2.34
// version; on older glibc their GLIBC_2.2.5 versions are in libpthread.so.0, which
// the module lists as NEEDED (it is an empty stub from 2.34 on).
int arapgs_pthread_create_2_2_5(pthread_t*, const pthread_attr_t*, void* (*)(void*), void*);
int arapgs_pthread_join_2_2_5(pthread_t, void**);
int arapgs_pthread_once_2_2_5(pthread_once_t*, void (*)());
int arapgs_pthread_mutex_trylock_2_2_5(pthread_mutex_t*);
int arapgs_pthread_key_create_2_2_5(pthread_key_t*, void (*)(void*));
ARAPGS_PIN(arapgs_pthread_create_2_2_5, "pthread_create@GLIBC_2.2.5");
ARAPGS_PIN(arapgs_pthread_join_2_2_5, "pthread_join@GLIBC_2.2.5");
ARAPGS_PIN(arapgs_pthread_once_2_2_5, "pthread_once@GLIBC_2.2.5");
ARAPGS_PIN(arapgs_pthread_mutex_trylock_2_2_5, "pthread_mutex_trylock@GLIBC_2.2.5");
ARAPGS_PIN(arapgs_pthread_key_create_2_2_5, "pthread_key_create@GLIBC_2.2.5");
int __wrap_pthread_create(pthread_t* thread, const pthread_attr_t* attr, void* (*start)(void*), void* arg) {
  return arapgs_pthread_create_2_2_5(thread, attr, start, arg);
}
int __wrap_pthread_join(pthread_t thread, void** result) { return arapgs_pthread_join_2_2_5(thread, result); }
int __wrap_pthread_once(pthread_once_t* once, void (*init)()) { return arapgs_pthread_once_2_2_5(once, init); }
int __wrap_pthread_mutex_trylock(pthread_mutex_t* mutex) { return arapgs_pthread_mutex_trylock_2_2_5(mutex); }
// libstdc++ tests whether threads are available by the address of this (weak) symbol.
int __wrap___pthread_key_create(pthread_key_t* key, void (*destructor)(void*)) {
  return arapgs_pthread_key_create_2_2_5(key, destructor);
}

// stat & co.: before 2.33 the headers turned them into __xstat(_STAT_VER, ...), which
// every glibc since still exports; _STAT_VER is 1 on x86-64.
int arapgs_xstat_2_2_5(int, const char*, struct stat*);
int arapgs_fxstat_2_2_5(int, int, struct stat*);
ARAPGS_PIN(arapgs_xstat_2_2_5, "__xstat@GLIBC_2.2.5");
ARAPGS_PIN(arapgs_fxstat_2_2_5, "__fxstat@GLIBC_2.2.5");
int __wrap_stat(const char* path, struct stat* out) { return arapgs_xstat_2_2_5(1, path, out); }
int __wrap_fstat(int fd, struct stat* out) { return arapgs_fxstat_2_2_5(1, fd, out); }
// struct stat64 is struct stat on x86-64, and __fxstat64 is __fxstat.
int __wrap_fstat64(int fd, struct stat* out) { return arapgs_fxstat_2_2_5(1, fd, out); }

// 0: "the process may have threads", so libstdc++ always uses atomic operations (what
// it did before glibc 2.32 told it otherwise); always correct, at most slightly slower.
char __wrap___libc_single_threaded = 0;

// The unwinder of GCC 12+ (libgcc_eh.a, linked in) asks glibc 2.35+ for the loaded
// object containing a code address and that object's PT_GNU_EH_FRAME
// (.eh_frame_hdr). The same answer from dl_iterate_phdr (glibc 2.2.5), which is what
// the unwinder itself used before 2.35; only the fields it reads are meaningful.
namespace {
struct ObjectSearch {
  std::uintptr_t address;
  struct dl_find_object* result;
  bool found;
};

int find_object_containing(struct dl_phdr_info* info, std::size_t, void* data) {
  auto* search = static_cast<ObjectSearch*>(data);
  std::uintptr_t lowest = UINTPTR_MAX, highest = 0;
  bool contains = false;
  void* eh_frame = nullptr;
  for (int i = 0; i < info->dlpi_phnum; ++i) {
    const ElfW(Phdr)& segment = info->dlpi_phdr[i];
    std::uintptr_t start = info->dlpi_addr + segment.p_vaddr;
    if (segment.p_type == PT_LOAD) {
      lowest = start < lowest ? start : lowest;
      highest = start + segment.p_memsz > highest ? start + segment.p_memsz : highest;
      contains = contains || (search->address >= start && search->address < start + segment.p_memsz);
    } else if (segment.p_type == PT_GNU_EH_FRAME) {
      eh_frame = reinterpret_cast<void*>(start);
    }
  }
  if (!contains) return 0;
  *search->result = {};
  search->result->dlfo_map_start = reinterpret_cast<void*>(lowest);
  search->result->dlfo_map_end = reinterpret_cast<void*>(highest);
  search->result->dlfo_link_map = nullptr;
  search->result->dlfo_eh_frame = eh_frame;
  search->found = true;
  return 1;
}
}  // namespace

int __wrap__dl_find_object(void* address, struct dl_find_object* result) {
  ObjectSearch search{reinterpret_cast<std::uintptr_t>(address), result, false};
  dl_iterate_phdr(find_object_containing, &search);
  return search.found ? 0 : -1;
}

}  // extern "C"
