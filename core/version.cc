#include "core/version.h"
namespace nook {
const char* Version() { return NOOK_VERSION; }
}  // namespace nook
