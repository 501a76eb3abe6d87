#include "seil/core/cpu_info.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace seil {

CpuInfo read_cpu_info() {
  CpuInfo info;
  info.model = "unknown";
  std::ifstream in("/proc/cpuinfo");
  std::string line, flags;
  while (std::getline(in, line)) {
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(0, colon);
    key.erase(key.find_last_not_of(" \t") + 1);
    const std::string value = colon + 2 <= line.size() ? line.substr(colon + 2) : "";
    if (key == "processor") ++info.logical_cpus;
    if (info.logical_cpus > 1) continue;  // the first processor describes them all
    if (key == "model name") info.model = value;
    if (key == "cpu family") info.family = std::atoi(value.c_str());
    if (key == "model") info.model_number = std::atoi(value.c_str());
    if (key == "flags") flags = " " + value + " ";
  }
  for (const char* ext : {"avx2", "avx512f", "avx512_bf16", "avx512_vnni", "amx_tile", "amx_bf16"}) {
    if (flags.find(std::string(" ") + ext + " ") != std::string::npos) info.extensions.emplace_back(ext);
  }
  return info;
}

bool has_bf16_units(const CpuInfo& info) {
  for (const std::string& e : info.extensions)
    if (e == "avx512_bf16" || e == "amx_bf16") return true;
  return false;
}

std::string describe(const CpuInfo& info) {
  std::ostringstream line;
  line << info.model << " (family " << info.family << " model " << info.model_number << ", " << info.logical_cpus
       << " logical CPUs;";
  for (const std::string& e : info.extensions) line << " " << e;
  if (info.extensions.empty()) line << " none of avx2/avx512/amx";
  line << ")";
  return line.str();
}

}  // namespace seil
