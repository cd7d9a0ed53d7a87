// gnssray sats: every satellite above the mask at an instant, seen from a receiver.
#include "command.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/nav/report.hpp"
#include "gnssray/orbits/orbits.hpp"

#include <iostream>

namespace gnssray::app {

namespace {

class SatsCommand : public Command {
public:
  SatsCommand() : Command("sats") {}
  std::vector<OptionSpec> options() const override {
    auto o = orbitOptions();
    add(o, receiverOptions(true));
    add(o, skyOptionSpecs("all: " + std::string(kKnownSystems)));
    o.push_back(formatSpec({"table", "csv", "json"}));
    return o;
  }
  int run(const Args& args) override {
    const auto format = formatOption(args, {"table", "csv", "json"});
    const GpsTime t = instantOption(args);
    const Geodetic rx = receiverOption(args);
    const SkyOptions sky = skyOptions(args, std::string(kKnownSystems));
    const auto eph = orbitsOption(args);
    const auto sats = visibleSatellites(*eph, geodeticToEcef(rx), t, sky);
    const auto use = orbitUse(*eph, t, t);
    const ReportContext ctx{rx, use.description, use.approximate, sky};
    if (format == "csv") {
      std::cout << formatSatsCsv(sats);
    } else if (format == "json") {
      std::cout << formatSatsJson(sats, t, ctx);
    } else {
      std::cout << formatSatsTable(sats, t, ctx);
    }
    return 0;
  }
};

const Registrar<SatsCommand> kRegister;

} // namespace
} // namespace gnssray::app
