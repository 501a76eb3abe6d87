// The demonstration-file reader on arbitrary bytes: the checksum, then the header, every episode
// and the model string, as `seil train` and `seil inspect` read them.
#include <cstdint>
#include <cstring>
#include <string>

#include "fuzz_input.h"
#include "seil/data/demo_file.h"
#include "seil/data/file_checksum.h"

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
  static const std::string sealed = seil::data::kChecksumFirstLine;
  const std::string& path = file.write(data, size);
  read_all(path);
  // As it came, a mutated checksummed file is refused before HDF5 reads it. Checksummed again,
  // the same bytes reach HDF5's decoders and seil's checks, as a file damaged before it was
  // checksummed (or made by hand) would.
  if (size > seil::data::kChecksumBlockBytes && std::memcmp(data, sealed.data(), sealed.size()) == 0) {
    seil::fuzz::expect_only_seil_errors([&] { seil::data::write_file_checksum(path); });
    read_all(path);
  }
  return 0;
}
