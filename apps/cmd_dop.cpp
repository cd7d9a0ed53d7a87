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
    o.push_back({"lla", "LAT,LON,H", "receiver: latitude, longitude (degrees), ellipsoidal height (m)"});
    o.push_back({"start", "TIME", "first epoch (ISO 8601)"});
    o.push_back({"end", "TIME", "last epoch, inclusive (ISO 8601)"});
    o.push_back({"step", "DURATION", "epoch spacing, e.g. 30s, 2min, 1h (default 2min)"});
    o.push_back({"mask", "DEG", "elevation mask in degrees (default 5)"});
    o.push_back({"systems", "LETTERS", "systems to use, e.g. GRE (default all: GRECJIS)"});
    o.push_back({"weighted", "", "elevation-dependent weights, sigma^2 = 1 + 1/sin^2(el)"});
    o.push_back({"format", "FMT", "table (default), csv or json"});
    o.push_back({"no-light-time", "", "use satellite positions at each epoch, without light time"});
    return o;
  }
  int run(const Args& args) override {
    const auto format = formatOption(args, {"table", "csv", "json"});
    const auto scale = timeScaleOption(args);
    const GpsTime start = parseIso8601(args.required("start"), scale);
    const GpsTime end = parseIso8601(args.required("end"), scale);
    const double step = parseDuration(args.get("step", "2min"));
    const auto lla = parseLla(args.required("lla"));
    const SkyOptions sky = skyOptions(args, std::string(kKnownSystems));
    DopOptions dop;
    dop.elevationWeighting = args.has("weighted");
    const auto eph = orbitsOption(args);
    const Geodetic rx{lla.latDeg, lla.lonDeg, lla.heightM};
    const auto series = dopSeries(*eph, geodeticToEcef(rx), start, end, step, sky, dop);
    const ReportContext ctx{rx, eph->description(), eph->approximate(), sky};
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
