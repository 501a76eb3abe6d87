// The policy server's decoders on arbitrary bytes: what a client's websocket frame can carry
// (a request or a control message), and, on the client's side, a reply and the metadata.
#include <cstdint>

#include "fuzz_input.h"
#include "seil/serve/messages.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const char* bytes = reinterpret_cast<const char*>(data);
  seil::serve::DecodeLimits limits;
  limits.max_points = 1 << 16;
  limits.max_pixels = 1 << 16;
  seil::fuzz::expect_only_seil_errors([&] { seil::serve::decode_message(bytes, size, limits); });
  seil::fuzz::expect_only_seil_errors([&] { seil::serve::decode_reply(bytes, size); });
  seil::fuzz::expect_only_seil_errors([&] { seil::serve::decode_metadata(bytes, size); });
  return 0;
}
