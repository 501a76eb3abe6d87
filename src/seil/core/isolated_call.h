#pragma once
// Work whose crash must not end this process: HDF5 1.10.8 can read past its own buffers while
// it decodes a damaged file that carries no checksum (docs/reliability.md), and no check of
// seil's can come before that decoding.
#include <functional>
#include <string>

namespace seil {

// Runs fn in a child process (a fork of this one) and waits for it. A seil::Error thrown by fn
// is thrown here with the same message; any other exception, a signal (a crash, an abort) or
// an exit of the child becomes a seil::Error: "WHAT crashed (signal 11, Segmentation fault)",
// "WHAT stopped with exit code 3", "WHAT failed: MESSAGE". `what` names the work ("FILE: reading
// it"). fn's effects on memory
// stay in the child; only its files remain.
// The child is a fork, so call this only while no other thread of this process could be
// holding a lock that fn needs (the command-line program's jobs, before they start threads).
void call_isolated(const std::string& what, const std::function<void()>& fn);

}  // namespace seil
