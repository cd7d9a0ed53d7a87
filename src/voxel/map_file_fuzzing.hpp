// Internal to the library and its fuzz targets (tests/fuzz), never a public header.
#pragma once

namespace gnssray::detail {

// Whether loadMap() compares the stored section, table and header CRCs (default true). The .gvx
// fuzz target turns it off so that mutations reach the section decoders instead of stopping at
// the checksum; the switch is a run-time one so that one sanitizer build serves both the tests
// (which check that a bad CRC is refused) and the fuzz targets.
void setMapChecksumsVerified(bool verified);

} // namespace gnssray::detail
