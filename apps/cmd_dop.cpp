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
  std::string name() const override { return "dop"; }
  std::string summary() const override { return "GDOP/PDOP/HDOP/VDOP/TDOP over a time window (open sky)"; }
  std::string usage() const override {
    return "--orbits F...|nominal[:GREC] --lla LAT,LON,H --start T --end T --step 2min [--systems GRECJ] "
           "[--mask DEG] [--weighted] [--format table|csv|json] [--no-light-time]";
  }
  std::string details() const override {
    return "One clock unknown per constellation in use. Too few satellites or singular geometry: NaN (CSV),\n"
           "null (JSON). CSV columns: time,n_sats,gdop,pdop,hdop,vdop,tdop (time ISO 8601 UTC).\n"
           "See docs/sats-dop.md.\n";
  }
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
