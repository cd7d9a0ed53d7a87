#pragma once
// Locale-independent number parsing for every text format gnssray reads (SP3, CSV, NMEA,
// command-line values). Uses std::from_chars, so a decimal-comma locale changes nothing.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gnssray {

/// Strips leading and trailing ASCII whitespace.
std::string_view trim(std::string_view s);

/// Parses the whole of `s` (after trimming) as a decimal or exponent number; nullopt when any
/// character is left over or the text is empty. Accepts a Fortran 'D' exponent.
std::optional<double> parseDouble(std::string_view s);

/// Parses the whole of `s` (after trimming) as a base-10 integer; nullopt otherwise.
std::optional<long long> parseInt(std::string_view s);

/// Splits on a single separator character, keeping empty fields.
std::vector<std::string_view> split(std::string_view s, char sep);

/// Formats a double with `decimals` digits after the point, independent of the locale.
std::string formatFixed(double value, int decimals);

} // namespace gnssray
