// gnssray orbits-info: what a set of orbit sources covers, per file and merged.
#include "command.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/orbits/orbits.hpp"

#include <iostream>

namespace gnssray::app {

namespace {

class OrbitsInfoCommand : public Command {
public:
  OrbitsInfoCommand() : Command("orbits-info") {}
  std::vector<OptionSpec> options() const override {
    return {formatSpec({"table", "json"}),
            {"at", "TIME", "the time the orbits are for: resolves an almanac's week rollover (ISO 8601, UTC)"},
            {"time-scale", "SCALE", "time scale of --at without Z or offset: utc (default) or gpst"}};
  }
  bool takesPositional() const override { return true; }

  int run(const Args& args) override {
    if (args.positional().empty()) {
      throw UsageError("expected at least one SP3 file or nominal[:GREC] (see gnssray orbits-info --help)");
    }
    const std::string format = formatOption(args, {"table", "json"});
    OrbitLoadReport report;
    OrbitLoadOptions load;
    if (args.has("at")) {
      load.near = instantOption(args);
    }
    loadOrbits(args.positional(), &report, load);
    std::cout << (format == "json" ? report.json() : report.summary());
    return 0;
  }
};

const Registrar<OrbitsInfoCommand> kRegistrar;

} // namespace

} // namespace gnssray::app
