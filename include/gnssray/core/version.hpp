#pragma once

#include <string>

namespace gnssray {

/// The library's version, "MAJOR.MINOR.PATCH".
std::string versionString();

} // namespace gnssray
