#pragma once
// A robot's side of the policy server (policy_server.h): connect, read the metadata, then one
// request and one reply at a time. Errors the server names come back as seil::Error.
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "seil/serve/messages.h"

namespace seil::serve {

class PolicyClient {
 public:
  // Connects to ws://HOST:PORT and waits for the metadata; throws seil::Error after `timeout_s`.
  explicit PolicyClient(const std::string& url, double timeout_s = 30.0);
  ~PolicyClient();
  PolicyClient(const PolicyClient&) = delete;
  PolicyClient& operator=(const PolicyClient&) = delete;

  const nlohmann::json& metadata() const { return metadata_; }
  // Throws seil::Error with the server's message when it answers with an error.
  Reply infer(const Request& request);
  // The request as encoded bytes (encode_request), e.g. encoded once and sent many times.
  Reply infer_encoded(const std::string& request);
  // Seeds a stochastic policy's sampling for the episode starting now.
  void episode_start(std::uint64_t seed);

 private:
  std::string round_trip(const std::string& bytes);

  struct Impl;
  std::unique_ptr<Impl> impl_;
  nlohmann::json metadata_;
};

}  // namespace seil::serve
