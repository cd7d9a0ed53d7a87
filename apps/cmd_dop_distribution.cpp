// gnssray dop-distribution: the distribution of DOP at one place and time when trees are
// translucent (Lohani and Kumar): each satellite's survival probability, then every subset of the
// uncertain ones (or a Monte Carlo sample beyond 20), as the paper's tables 4 and 5.
#include "command.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/nav/dop_distribution.hpp"
#include "gnssray/orbits/orbits.hpp"
#include "gnssray/reception/tree_crossing.hpp"

#include <algorithm>
#include <iostream>
#include <sstream>

namespace gnssray::app {

namespace {

std::string padRight(std::string s, std::size_t w) {
  s.resize(std::max(s.size(), w), ' ');
  return s;
}

std::string padLeft(const std::string& s, std::size_t w) {
  return std::string(w > s.size() ? w - s.size() : 0, ' ') + s;
}

std::string dopText(double v) { return std::isfinite(v) ? formatFixed(v, 2) : "NA"; }

class DopDistributionCommand : public Command {
public:
  DopDistributionCommand() : Command("dop-distribution") {}
  std::vector<OptionSpec> options() const override {
    auto o = orbitOptions();
    o.push_back({"map", "MAP.gvx", "voxel map from gnssray voxelize"});
    add(o, receiverOptions(true));
    add(o, skyOptionSpecs("all: " + std::string(kKnownSystems)));
    o.push_back(
        {"model", "SPEC", "probabilistic[:p_thin=0.80,p_dense=0.68,ratio=0.25] or probabilistic:source=itu,..."});
    o.push_back({"min-usable", "N", "satellites needed for a fix (default 4)"});
    o.push_back({"hdop-max", "X", "a fix needs HDOP below this (default 10)"});
    o.push_back({"samples", "N", "Monte Carlo draws beyond 20 uncertain satellites, 100 to 10^7 (default 20000)"});
    o.push_back({"events", "N", "most likely events to list, 0 to 1000 (default 20)"});
    return o;
  }
  int run(const Args& args) override {
    const GpsTime t = instantOption(args);
    const Geodetic rx = receiverOption(args);
    const SkyOptions sky = skyOptions(args, std::string(kKnownSystems));
    DopDistributionOptions dopt;
    dopt.minUsable = static_cast<int>(args.integer("min-usable", 0, 64, 4));
    dopt.hdopMax = args.number("hdop-max", 10.0);
    if (!(dopt.hdopMax > 0.0)) {
      throw UsageError("--hdop-max: expected a number > 0");
    }
    dopt.samples = static_cast<int>(args.integer("samples", 100, 10000000, 20000));
    const auto events = static_cast<std::size_t>(args.integer("events", 0, 1000, 20));
    dopt.keepEvents = events > 0;
    const auto model = makeSignalModel(args.get("model", "probabilistic"));
    if (model->probabilityKind() != ProbabilityKind::Survival) {
      throw UsageError("--model: dop-distribution needs a model of survival probabilities (probabilistic), got '" +
                       model->spec() + "'");
    }
    VoxelMap map = loadMap(args.required("map"));
    std::string treeNote;
    const bool trees = model->needsTrees();
    if (const long n = prepareModel(*model, &map, name()).treesSegmented; n >= 0) {
      treeNote = "trees: " + std::to_string(n) + " segmented from the foliage layer (no tree_id channel)";
    }
    const auto eph = orbitsOption(args);
    const auto use = orbitUse(*eph, t, t);
    const Eigen::Vector3d rxEcef = geodeticToEcef(rx);
    const auto views = visibleSatellites(*eph, rxEcef, t, sky);
    const VoxelRaycaster caster(map);
    const TreeCrossings crossings(map, caster);
    std::vector<LineOfSight> certain;
    std::vector<TranslucentSatellite> uncertain;
    std::vector<std::string> uncertainNames;
    std::ostringstream out;
    out << formatIso8601Utc(t, 3) << "  receiver " << formatFixed(rx.latDeg, 7) << ", " << formatFixed(rx.lonDeg, 7)
        << ", " << formatFixed(rx.heightM, 2) << " m\norbits: " << use.description
        << (use.approximate ? "  [APPROXIMATE: " + orbitApproximateReason(use.description) + "]" : "")
        << "\nmodel: " << model->spec() << "\n";
    if (!treeNote.empty()) {
      out << treeNote << "\n";
    }
    out << "\nsat     az_deg  el_deg  status      trees  P\n";
    for (const auto& v : views) {
      const Eigen::Vector3d d = v.apparentEcef - rxEcef;
      const Ray ray{rxEcef, d, d.norm()};
      const RayStats stats = caster.cast(ray);
      std::vector<std::uint16_t> ids;
      std::vector<double> ratios;
      if (trees) {
        crossings.trees(ray, ids, ratios);
      }
      const SignalResult r = trees ? crossings.evaluate(*model, ray, stats, v.look.elevationDeg)
                                   : model->evaluate(stats, v.look.elevationDeg);
      out << padRight(v.sat.str(), 6) << padLeft(formatFixed(v.look.azimuthDeg, 1), 8)
          << padLeft(formatFixed(v.look.elevationDeg, 1), 8) << "  "
          << padRight(std::string(signalStatusName(r.status)), 10) << padLeft(std::to_string(ids.size()), 7) << "  "
          << formatFixed(r.probability, 4) << "\n";
      const LineOfSight los{v.sat.system, v.look.azimuthDeg, v.look.elevationDeg};
      if (r.probability == 1.0) {
        certain.push_back(los);
      } else if (r.probability > 0.0) {
        uncertain.push_back({los, r.probability});
        uncertainNames.push_back(v.sat.str());
      }
    }
    const DopDistribution dd = computeDopDistribution(certain, uncertain, dopt);
    out << "\n"
        << dd.certain << " satellites certain, " << dd.translucent << " uncertain; "
        << (dd.exact ? std::to_string(dd.evaluated) + " events enumerated" : dd.note) << "\n";
    auto se = [&](double s) { return dd.exact ? std::string() : " +- " + formatFixed(s, 4); };
    out << "P(fix)           " << formatFixed(dd.pFix, 4) << se(dd.pFixSe) << "   (>= " << dopt.minUsable
        << " satellites, HDOP < " << formatFixed(dopt.hdopMax, 2) << ")\n"
        << "E[usable]        " << formatFixed(dd.expectedUsable, 3) << se(dd.expectedUsableSe) << "\n"
        << "P(no solution)   " << formatFixed(dd.pNoSolution, 4) << "\n"
        << "GDOP p50, p90    " << dopText(dd.gdopP50) << ", " << dopText(dd.gdopP90) << "\n"
        << "HDOP p50, p90    " << dopText(dd.hdopP50) << ", " << dopText(dd.hdopP90) << "\n\nGDOP      probability\n";
    const char* binNames[] = {"< 3", "3 to 4", "4 to 5", "5 to 6", "6 to 7", "7 to 8", "> 8"};
    for (std::size_t b = 0; b < kGdopBinCount; ++b) {
      out << padRight(binNames[b], 10) << formatFixed(dd.gdopBins[b], 4) << se(dd.gdopBinsSe[b]) << "\n";
    }
    if (!dd.events.empty()) {
      auto sorted = dd.events;
      std::stable_sort(sorted.begin(), sorted.end(),
                       [](const DopEvent& a, const DopEvent& b) { return a.probability > b.probability; });
      out << "\nmost likely events (uncertain satellites kept; the certain ones always are)\nprob.     GDOP   kept\n";
      for (std::size_t e = 0; e < std::min(events, sorted.size()); ++e) {
        std::string kept;
        for (std::size_t i = 0; i < uncertainNames.size(); ++i) {
          if ((sorted[e].keptMask >> i) & 1U) {
            kept += (kept.empty() ? "" : ",") + uncertainNames[i];
          }
        }
        out << padRight(formatFixed(sorted[e].probability, 4), 10)
            << padRight(sorted[e].dop.available ? formatFixed(sorted[e].dop.gdop, 2) : "NA", 7)
            << (kept.empty() ? "-" : kept) << "\n";
      }
    }
    std::cout << out.str();
    return 0;
  }
};

const Registrar<DopDistributionCommand> kDopDistribution;

} // namespace
} // namespace gnssray::app
