#include "seil/data/demo_upgrade.h"

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "seil/core/isolated_call.h"
#include "seil/data/demo_file.h"
#include "seil/data/file_checksum.h"

namespace seil::data {
namespace {

bool same_file(const std::string& a, const std::string& b) {
  std::error_code error;
  return std::filesystem::equivalent(a, b, error);
}

}  // namespace

UpgradeResult upgrade_demo_file(const std::string& in, const std::string& out) {
  UpgradeResult result;
  result.had_checksum = verify_file_checksum(in) == FileChecksum::kVerified;  // a damaged one throws
  if (!result.had_checksum || !same_file(in, out)) {
    try {
      call_isolated(in + ": reading the file", [&] {
        const DemoFileContents contents = read_demo_file_unchecked(in);
        DemoWriter writer(out, contents.header.env_args, contents.header.limits, contents.model_xml);
        for (const Episode& episode : contents.episodes) writer.add(episode);
        writer.finish();
      });
    } catch (...) {
      std::remove((out + ".partial").c_str());  // a child that crashed could not remove its own
      throw;
    }
    result.written = true;
  }
  const DemoFileHeader header = read_demo_header(out);
  result.num_demos = header.num_demos;
  result.total_samples = header.total_samples;
  return result;
}

}  // namespace seil::data
