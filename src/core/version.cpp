#include "gnssray/core/version.hpp"

#include "gnssray_version.h"

namespace gnssray {

std::string versionString() { return GNSSRAY_VERSION_STRING; }

} // namespace gnssray
