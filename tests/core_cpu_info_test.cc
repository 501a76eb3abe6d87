#include <gtest/gtest.h>

#include <thread>

#include "seil/core/cpu_info.h"

namespace seil {
namespace {

TEST(CpuInfo, DescribeNamesTheModelNumbersAndExtensions) {
  CpuInfo info;
  info.model = "Example CPU";
  info.family = 6;
  info.model_number = 143;
  info.logical_cpus = 2;
  info.extensions = {"avx512f", "amx_bf16"};
  EXPECT_EQ(describe(info), "Example CPU (family 6 model 143, 2 logical CPUs; avx512f amx_bf16)");
  info.extensions.clear();
  EXPECT_EQ(describe(info), "Example CPU (family 6 model 143, 2 logical CPUs; none of avx2/avx512/amx)");
}

TEST(CpuInfo, Bf16UnitsAreAvx512Bf16OrAmxBf16) {
  CpuInfo info;
  info.extensions = {"avx2", "avx512f", "avx512_vnni"};
  EXPECT_FALSE(has_bf16_units(info));
  info.extensions = {"avx512f", "avx512_bf16"};
  EXPECT_TRUE(has_bf16_units(info));
  info.extensions = {"amx_tile", "amx_bf16"};
  EXPECT_TRUE(has_bf16_units(info));
}

TEST(CpuInfo, ReadsThisMachinesProcessor) {
  const CpuInfo info = read_cpu_info();
  EXPECT_NE(info.model, "unknown");
  EXPECT_GE(info.family, 0);
  EXPECT_EQ(info.logical_cpus, static_cast<int>(std::thread::hardware_concurrency()));
  for (const std::string& e : info.extensions) EXPECT_FALSE(e.empty());
}

}  // namespace
}  // namespace seil
