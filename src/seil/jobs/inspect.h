#pragma once
// `seil inspect FILE`: a summary of a demonstration file.
// `seil inspect --data FILE --episode E --step T --out DIR`: pictures of one step's
// training samples (the observation, its Transition Simulation samples, rotated copies),
// with their actions drawn, so that a person can check TS and the augmentation by eye.
// `seil inspect --checkpoint CKPT [--data FILE] [--demos N]`: how closely a trained policy
// reproduces its demonstrations, action dimension by dimension (eval/policy_fit.h).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace seil::jobs {

struct InspectStepOptions {
  std::string data;
  int episode = 0;
  int step = 0;
  std::string out;
  std::uint64_t seed = 0;
  int rotations = 6;  // rotated copies to draw (the first is a quarter turn)
};

struct InspectFitOptions {
  std::string checkpoint;
  std::string data;  // default: the demonstrations the checkpoint was trained on
  int demos = 0;     // the first N demonstrations of the file (0: as many as the run's config.json
                     // beside the checkpoint says it trained on, else all)
};

// The summary text of a demonstration file; throws seil::Error on a bad file.
std::string describe_demo_file(const std::string& path);
// Writes the pictures and index.json; returns the summary.
nlohmann::json inspect_step(const InspectStepOptions& options);
// The policy's fit on the expert steps of the demonstrations: {checkpoint, data, demos, step,
// samples, mse, dims: [{name, mse, label_variance, explained}]}.
nlohmann::json inspect_fit(const InspectFitOptions& options);
// That result as a table for a person.
std::string describe_fit(const nlohmann::json& fit);

}  // namespace seil::jobs
