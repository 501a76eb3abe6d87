// `seil train --config FILE` on arbitrary text: a bare settings object or a run's own
// config.json, over the method and protocol it names, with every range check.
#include <cstdint>

#include "fuzz_input.h"
#include "seil/jobs/train.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static seil::fuzz::InputFile file("config.json");
  seil::jobs::TrainOptions options;
  options.config_file = file.write(data, size);
  seil::fuzz::expect_only_seil_errors([&] { seil::jobs::train_setup_of(options); });
  return 0;
}
