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
  std::string name() const override { return "sats"; }
  std::string summary() const override { return "satellites above the mask at a time and place"; }
  std::string usage() const override {
    return "--orbits F1[,F2...]|nominal[:GREC] --at TIME --lla LAT,LON,H [--mask DEG] [--systems GRECJ] "
           "[--format table|csv|json] [--no-light-time]";
  }
  std::string details() const override {
    return "TIME is ISO 8601 (2019-04-12T00:40:00Z; a time without Z or offset is UTC unless --time-scale gpst).\n"
           "H is the height above the WGS84 ellipsoid in metres.\n"
           "CSV columns: sat,x_m,y_m,z_m,az_deg,el_deg,range_m; x, y, z are the ECEF position at TIME; azimuth,\n"
           "elevation and range are of the position at signal transmission seen in the Earth frame at TIME\n"
           "(light time and Earth rotation applied; --no-light-time switches that off). See docs/sats-dop.md.\n";
  }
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
