#include "gnssray/core/error.hpp"

#include "gnssray/core/text.hpp"

namespace gnssray {

namespace {
std::string formatInputError(const std::string& file, std::uint64_t line, const std::string& what) {
  std::string out;
  if (!file.empty()) {
    out += file;
    if (line > 0) {
      out += ":" + std::to_string(line);
    }
    out += ": ";
  }
  out += what;
  return out;
}
} // namespace

Error::Error(const std::string& message) : std::runtime_error(printableMessage(message)) {}

InputError::InputError(std::string file, std::uint64_t line, const std::string& what)
    : Error(formatInputError(file, line, what)), m_file(std::move(file)), m_line(line) {}

} // namespace gnssray
