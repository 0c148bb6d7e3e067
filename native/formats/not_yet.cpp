// Formats whose reader or writer is not built yet: a clear refusal naming the file.
#include "core/errors.hpp"
#include "formats/format_io.hpp"

namespace arapgs {
namespace {
[[noreturn]] void refuse(const std::string& path, const char* what) {
  throw InputError(path + ": " + what + " is not supported yet");
}
}  // namespace

GaussianScene read_sog(const std::string& path, int, SceneReadInfo&) { refuse(path, "reading SOG"); }
void write_sog(const GaussianScene&, const std::string& path) { refuse(path, "writing SOG"); }

}  // namespace arapgs
