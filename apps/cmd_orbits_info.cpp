// gnssray orbits-info: what a set of orbit sources covers, per file and merged.
#include "command.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/orbits/orbits.hpp"

#include <iostream>

namespace gnssray::app {

namespace {

class OrbitsInfoCommand : public Command {
public:
  std::string name() const override { return "orbits-info"; }
  std::string summary() const override {
    return "coverage, interval, time system, frame and satellites of SP3 files or a nominal constellation";
  }
  std::string usage() const override { return "SRC... [--format table|json]"; }
  std::string details() const override {
    return "SRC is an SP3 file (SP3-a/b/c/d, plain or .gz) or nominal[:GREC]. Several files are merged as\n"
           "--orbits merges them (later files win where they overlap); the last block describes the merge.\n"
           "example: gnssray orbits-info WUM0MGXFIN_20191010000_01D_15M_ORB.SP3 "
           "WUM0MGXFIN_20191020000_01D_15M_ORB.SP3\n";
  }
  std::vector<OptionSpec> options() const override { return {formatSpec({"table", "json"})}; }
  bool takesPositional() const override { return true; }

  int run(const Args& args) override {
    if (args.positional().empty()) {
      throw UsageError("expected at least one SP3 file or nominal[:GREC] (see gnssray orbits-info --help)");
    }
    const std::string format = formatOption(args, {"table", "json"});
    OrbitLoadReport report;
    loadOrbits(args.positional(), &report);
    std::cout << (format == "json" ? report.json() : report.summary());
    return 0;
  }
};

const Registrar<OrbitsInfoCommand> kRegistrar;

} // namespace

} // namespace gnssray::app
