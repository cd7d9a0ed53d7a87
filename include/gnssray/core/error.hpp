#pragma once
// The library's one exception root and the cases callers need to tell apart. The library
// never prints; the gnssray command catches these and maps them to exit codes. Command-line
// usage errors (unknown options, missing values) belong to the command, not to the library.

#include <cstdint>
#include <stdexcept>
#include <string>

namespace gnssray {

/// Root of every exception gnssray throws. The message is stored through printableMessage()
/// (core/text.hpp): bytes quoted from a file that are not printable appear as \xhh, and the
/// message is cut at kMaxMessageBytes, whatever the reader that threw.
class Error : public std::runtime_error {
public:
  explicit Error(const std::string& message);
};

/// Bad input data: a file that cannot be read or does not follow its format. The message
/// names the file, the line or record when there is one, and what was expected.
class InputError : public Error {
public:
  /// @param file  path of the offending file ("" when the input is not a file)
  /// @param line  1-based line or record number, 0 when not applicable
  /// @param what  what was wrong and what was expected
  InputError(std::string file, std::uint64_t line, const std::string& what);
  explicit InputError(const std::string& what) : InputError("", 0, what) {}

  const std::string& file() const noexcept { return m_file; }
  std::uint64_t line() const noexcept { return m_line; }

private:
  std::string m_file;
  std::uint64_t m_line = 0;
};

/// A request the library cannot honour with the data it has: a time outside the orbit
/// coverage, a grid that would not fit in memory, too few satellites for a solution.
class ProcessingError : public Error {
public:
  explicit ProcessingError(const std::string& message) : Error(message) {}
};

/// A bad parameter value handed to the library: a voxel size out of range, malformed class map
/// text, an unknown scene kind or signal model, a time string that does not parse. It says the
/// caller (not the data) is wrong; the gnssray command maps it to exit code 2, like its own
/// usage errors, and InputError and ProcessingError to exit code 1.
class ConfigurationError : public Error {
public:
  explicit ConfigurationError(const std::string& message) : Error(message) {}
};

} // namespace gnssray
