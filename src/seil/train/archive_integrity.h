#pragma once
// The torch archive of a checkpoint is a zip file whose records each carry a CRC-32, which
// libtorch 1.13's reader does not check: a checkpoint with one flipped byte in its weights
// loads and silently acts differently, and one in its TorchScript code can crash libtorch's
// parser before seil sees anything. seil checks every record against its CRC-32 first.
#include <string>
#include <string_view>

namespace seil::train {

// Throws seil::Error "FILE: not a seil checkpoint, or damaged (REASON)" unless BYTES is a zip
// archive whose central directory lists records that lie inside it, are stored or deflated,
// and match their CRC-32 and size. FILE only names the file in the message.
void check_archive_records(const std::string& file, std::string_view bytes);

}  // namespace seil::train
