#pragma once
// Which processor a measurement ran on. The development machines are not all alike (some
// have AMX tile units, which oneDNN uses for bf16 convolutions), so timings are
// comparable only between runs that name the same processor and extensions.
#include <string>
#include <vector>

namespace seil {

struct CpuInfo {
  std::string model;  // "model name" of /proc/cpuinfo ("unknown" if unreadable)
  int family = -1, model_number = -1;
  std::vector<std::string> extensions;  // of those that decide the kernels' speed: avx2, avx512f,
                                        // avx512_bf16, avx512_vnni, amx_tile, amx_bf16
  int logical_cpus = 0;                 // processors listed
};

CpuInfo read_cpu_info();

// Whether bfloat16 products run on hardware units (AVX512_BF16 or AMX-BF16). Without them
// oneDNN emulates bf16 and the cpu protocol's bf16 step was 2.1x slower than fp32 (Skylake-SP,
// docs/performance.md).
bool has_bf16_units(const CpuInfo& info);

// One line: "MODEL (family F model M, N logical CPUs; EXTENSIONS)".
std::string describe(const CpuInfo& info);

}  // namespace seil
