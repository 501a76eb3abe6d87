#pragma once
// `seil upgrade IN OUT`: a demonstration file without seil's whole-file checksum (written by
// seil before it checksummed whole files, or by another program) rewritten with one, so that
// every reader accepts it (data/demo_file.h).
#include <string>

namespace seil::data {

struct UpgradeResult {
  int num_demos = 0;
  long total_samples = 0;
  bool had_checksum = false;  // IN carried one already
  bool written = false;       // false: IN already had a checksum and OUT is IN
};

// Reads IN in a child process (core/isolated_call.h: HDF5 may crash on a damaged file without a
// checksum, and such a crash then ends the child only) and writes what it holds to OUT as
// DemoWriter writes: through OUT.partial, checksummed, renamed into place. OUT may be IN, which
// is then replaced only once the copy is complete. Only what seil reads is copied: datasets
// and attributes that another program added are not.
// Throws seil::Error naming IN (damaged, or HDF5 crashed on it) or OUT (a failed write); OUT
// is then as it was and no OUT.partial is left.
UpgradeResult upgrade_demo_file(const std::string& in, const std::string& out);

}  // namespace seil::data
