// gnssray dop: DOP over a time window at a receiver, from the satellites above the mask.
#include "command.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/nav/report.hpp"
#include "gnssray/orbits/orbits.hpp"

#include <iostream>

namespace gnssray::app {

namespace {

class DopCommand : public Command {
public:
  DopCommand() : Command("dop") {}
  std::vector<OptionSpec> options() const override {
    auto o = orbitOptions();
    add(o, receiverOptions(false));
    add(o, timeWindowOptions("2min"));
    add(o, skyOptionSpecs("all: " + std::string(kKnownSystems)));
    o.push_back({"weighted", "", "elevation-dependent weights, sigma^2 = 1 + 1/sin^2(el)"});
    o.push_back(formatSpec({"table", "csv", "json"}));
    return o;
  }
  int run(const Args& args) override {
    const auto format = formatOption(args, {"table", "csv", "json"});
    const auto window = timeWindowOption(args, "2min");
    const Geodetic rx = receiverOption(args);
    const SkyOptions sky = skyOptions(args, std::string(kKnownSystems));
    DopOptions dop;
    dop.elevationWeighting = args.has("weighted");
    const auto eph = orbitsOption(args);
    const auto series = dopSeries(*eph, geodeticToEcef(rx), window.start, window.end, window.stepS, sky, dop);
    const auto use = orbitUse(*eph, window.start, window.end);
    const ReportContext ctx{rx, use.description, use.approximate, sky};
    if (format == "csv") {
      std::cout << formatDopCsv(series);
    } else if (format == "json") {
      std::cout << formatDopJson(series, ctx);
    } else {
      std::cout << formatDopTable(series, ctx);
    }
    return 0;
  }
};

const Registrar<DopCommand> kRegister;

} // namespace
} // namespace gnssray::app
