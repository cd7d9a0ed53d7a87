// gnssray info: what a .gvx map holds.
#include "command.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/voxel/map_info.hpp"

#include <filesystem>
#include <iostream>

namespace gnssray::app {

namespace {

class InfoCommand : public Command {
public:
  InfoCommand() : Command("info") {}
  std::vector<OptionSpec> options() const override { return {formatSpec({"text", "json"})}; }
  bool takesPositional() const override { return true; }

  int run(const Args& args) override {
    if (args.positional().size() != 1) {
      throw UsageError("expected one map file, got " + std::to_string(args.positional().size()) +
                       " (usage: gnssray info MAP.gvx [--format text|json])");
    }
    const std::string format = formatOption(args, {"text", "json"});
    const std::filesystem::path path = args.positional().front();
    const VoxelMap map = loadMap(path);
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(path, ec);
    const std::uint64_t size = ec ? 0 : bytes;
    std::cout << (format == "json" ? mapInfoJson(map, path.string(), size) : mapInfoText(map, path.string(), size));
    return 0;
  }
};

const Registrar<InfoCommand> registrar;

} // namespace

} // namespace gnssray::app
