// gnssray: one binary, subcommands registered in apps/cmd_*.cpp. Exit codes: 0 success,
// 1 input or processing error (InputError, ProcessingError), 2 usage error (the front end's
// UsageError, or a ConfigurationError: a parameter value the library refused). Errors are one
// line on stderr.
#include "command.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/version.hpp"

#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

namespace {

void printHelp(std::ostream& out) {
  out << "gnssray " << gnssray::versionString()
      << ": GNSS reception forecasts from lidar surveys and satellite orbits\n\n"
         "usage: gnssray COMMAND [options]     gnssray COMMAND --help for a command's options\n\ncommands:\n";
  std::size_t width = 0; // the longest command name sets the column of the summaries
  for (const auto& entry : gnssray::app::registry()) {
    width = std::max(width, entry.first.size());
  }
  for (const auto& [name, cmd] : gnssray::app::registry()) {
    std::string left = "  " + name;
    left.resize(width + 4, ' ');
    out << left << cmd->summary() << "\n";
  }
  out << "\nexit codes: 0 success, 1 input or processing error (unreadable file, time outside the orbits),\n"
         "2 usage error (unknown option, missing or out-of-range value). Errors are one line on stderr.\n";
}

} // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    printHelp(std::cerr);
    return 2;
  }
  const std::string name = args.front();
  if (name == "help" || name == "--help" || name == "-h") {
    if (args.size() > 1) {
      const auto it = gnssray::app::registry().find(args[1]);
      if (it != gnssray::app::registry().end()) {
        std::cout << it->second->help();
        return 0;
      }
    }
    printHelp(std::cout);
    return 0;
  }
  if (name == "--version" || name == "version") {
    std::cout << "gnssray " << gnssray::versionString() << "\n";
    return 0;
  }
  const auto it = gnssray::app::registry().find(name);
  if (it == gnssray::app::registry().end()) {
    std::cerr << "gnssray: unknown command '" << name << "' (see gnssray help)\n";
    return 2;
  }
  auto& cmd = *it->second;
  args.erase(args.begin());
  for (const auto& a : args) {
    if (a == "--help" || a == "-h") {
      std::cout << cmd.help();
      return 0;
    }
  }
  try {
    const auto parsed = cmd.parse(args);
    return cmd.run(parsed);
  } catch (const gnssray::app::UsageError& e) {
    std::cerr << "gnssray " << name << ": " << e.what() << "\n";
    return 2;
  } catch (const gnssray::ConfigurationError& e) {
    std::cerr << "gnssray " << name << ": " << e.what() << "\n";
    return 2;
  } catch (const gnssray::Error& e) {
    std::cerr << "gnssray " << name << ": " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "gnssray " << name << ": out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "gnssray " << name << ": internal error: " << e.what() << "\n";
    return 1;
  }
}
