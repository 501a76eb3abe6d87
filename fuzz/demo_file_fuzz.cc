// The demonstration-file reader on arbitrary bytes: the header, every episode and the model
// string, as `seil train` and `seil inspect` read them.
#include <cstdint>

#include "fuzz_input.h"
#include "seil/data/demo_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static seil::fuzz::InputFile file("demos.h5");
  const std::string& path = file.write(data, size);
  seil::fuzz::expect_only_seil_errors([&] {
    const seil::data::DemoFileHeader header = seil::data::read_demo_header(path);
    seil::data::read_demos(path);
    if (header.num_demos > 0) seil::data::read_demo_model_file(path, 0);
  });
  return 0;
}
