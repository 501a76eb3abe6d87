// `seil experiment --grid FILE` on arbitrary text: the grid, its sub-grids and variants, and
// the training config of every run it expands to.
#include <cstdint>

#include "fuzz_input.h"
#include "seil/experiment/grid.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static seil::fuzz::InputFile file("grid.json");
  const std::string& path = file.write(data, size);
  seil::fuzz::expect_only_seil_errors([&] { seil::experiment::read_grid(path); });
  return 0;
}
