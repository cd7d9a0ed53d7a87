// gnssray observed: what a receiver reported, per epoch, satellite and signal, as CSV.
#include "command.hpp"

#include "gnssray/core/io.hpp"
#include "gnssray/obs/observations.hpp"

#include <iostream>

namespace gnssray::app {

namespace {

class ObservedCommand : public Command {
public:
  ObservedCommand() : Command("observed") {}
  std::vector<OptionSpec> options() const override {
    return {{"output", "FILE", "CSV file to write (default: standard output)", false, 'o'}};
  }
  bool takesPositional() const override { return true; }
  int run(const Args& args) override {
    if (args.positional().size() != 1) {
      throw UsageError("expected one observation file, got " + std::to_string(args.positional().size()));
    }
    if (args.has("output")) {
      requireWritableFile(args.get("output"));
    }
    const ObservationSet set = readObservations(args.positional().front());
    const std::string csv = formatObservationsCsv(set);
    if (args.has("output")) {
      writeFileAtomic(args.get("output"), csv);
    } else {
      std::cout << csv;
    }
    const auto& c = set.counts;
    std::cerr << set.source << ": " << set.format << ", " << set.epochs.size() << " epochs";
    if (set.format == "NMEA") {
      std::cerr << ", " << c.sentences << " sentences used, " << c.checksumFailures << " checksum failures, "
                << c.garbageLines << " garbage lines, " << c.binaryLines << " binary lines, " << c.malformedSentences
                << " malformed, " << c.unknownSentences << " other sentences, " << c.epochsWithoutDate
                << " epochs without a date";
    }
    std::cerr << ", " << c.outOfOrderEpochs << " out-of-order epochs, " << c.duplicateEpochs << " repeated epochs\n";
    if (c.satelliteReports > 0) {
      std::uint64_t skipped = 0;
      for (const auto& [why, n] : c.skippedReports) {
        skipped += n;
      }
      std::cerr << c.satelliteReports << " satellite reports, " << skipped << " skipped\n";
      for (const auto& [why, n] : c.skippedReports) {
        std::cerr << "  skipped " << n << ": " << why << "\n";
      }
    }
    return 0;
  }
};

const Registrar<ObservedCommand> kRegister;

} // namespace
} // namespace gnssray::app
