// libFuzzer target for the --signal-model specs (makeSignalModel). Any text must build a model or
// throw gnssray::Error; a built model's spec() must rebuild a model with the same spec.
#include "fuzz_support.hpp"
#include "gnssray/core/error.hpp"
#include "gnssray/reception/signal_model.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gnssray;
  std::unique_ptr<SignalModel> model;
  try {
    model = makeSignalModel(fuzz::text(data, size));
  } catch (const Error&) {
    return 0; // rejected with a message naming the model and the key
  }
  // Outside the try: spec() is documented to rebuild the same model, so an exception here is a
  // finding too.
  if (makeSignalModel(model->spec())->spec() != model->spec()) {
    __builtin_trap();
  }
  return 0;
}
