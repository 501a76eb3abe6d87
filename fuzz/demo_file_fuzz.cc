// The demonstration-file reader on arbitrary bytes: the checksum, then the header, every episode
// and the model string, as `seil train` and `seil inspect` read them. Then the same bytes read
// unchecked, as `seil upgrade`'s child process reads them, so that HDF5's decoders and seil's
// checks behind the checksum are fuzzed as well.
#include <cstdint>
#include <string>

#include "fuzz_input.h"
#include "seil/data/demo_file.h"

namespace {

void read_all(const std::string& path) {
  seil::fuzz::expect_only_seil_errors([&] {
    const seil::data::DemoFileHeader header = seil::data::read_demo_header(path);
    seil::data::read_demos(path);
    if (header.num_demos > 0) seil::data::read_demo_model_file(path, 0);
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static seil::fuzz::InputFile file("demos.h5");
  const std::string& path = file.write(data, size);
  read_all(path);
  seil::fuzz::expect_only_seil_errors([&] { seil::data::read_demo_file_unchecked(path); });
  return 0;
}
