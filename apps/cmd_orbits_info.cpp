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
    return "what orbit sources cover: class, coverage, satellites (healthy and not), interval, time system, frame";
  }
  std::string usage() const override { return "SRC... [--at TIME] [--format table|json]"; }
  std::string details() const override {
    return "SRC is an orbit file told by its content (SP3-a/b/c/d; RINEX navigation 2.x, 3.0x, 4.0x; YUMA, SEM\n"
           "or Galileo XML almanacs; two-line elements; plain, .gz or .Z) or nominal[:GREC]. Several are merged as\n"
           "--orbits merges them; the last block describes the merge. Almanacs write their week modulo 1024:\n"
           "--at TIME resolves it (the era nearest TIME; default today), as the other commands' times do.\n"
           "example: gnssray orbits-info WUM0MGXFIN_20191010000_01D_15M_ORB.SP3 "
           "WUM0MGXFIN_20191020000_01D_15M_ORB.SP3\n";
  }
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
