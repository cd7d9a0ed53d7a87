#pragma once
// Internal: what the model files share with each other and with the registry. Each model's kind
// (name, summary, factory) is declared by its line in models.def and defined in its own file.

#include "gnssray/reception/signal_model.hpp"

#include <string>
#include <vector>

namespace gnssray {

#define GNSSRAY_SIGNAL_MODEL(kindFunction) SignalModelKind kindFunction();
#include "reception/models.def"
#undef GNSSRAY_SIGNAL_MODEL

/// The itu-p833 keys (shared by itu-p833 and probabilistic:source=itu).
std::vector<std::string> ituKeys();
/// The itu-p833 parameters of a spec (preset, A_m, gamma, threshold, open-sky curve or table).
ItuP833Params ituParams(const ModelParams& p);

} // namespace gnssray
