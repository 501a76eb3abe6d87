#pragma once
// The peak resident memory of this process since it started its program (Linux VmHWM).
// getrusage's ru_maxrss is not used: it keeps the high-water mark of the process image that
// exec replaced, so a child forked from a large parent reports the parent's size.
namespace seil {

// Megabytes (2^20 bytes); 0 where /proc/self/status cannot be read.
double peak_resident_mb();

}  // namespace seil
