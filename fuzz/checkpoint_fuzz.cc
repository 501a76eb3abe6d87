// The checkpoint reader on arbitrary bytes: the torch archive, its meta JSON (the whole
// training config among it) and the weights against the policy that config describes.
#include <cstdint>

#include "fuzz_input.h"
#include "seil/train/checkpoint.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static seil::fuzz::InputFile file("model.ckpt");
  const std::string& path = file.write(data, size);
  seil::fuzz::expect_only_seil_errors([&] { seil::train::load_checkpoint(path, torch::kCPU); });
  return 0;
}
