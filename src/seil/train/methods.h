#pragma once
// The methods seil trains, one row each: its policy, its loss, what its buffer adds, and the
// settings it changes beyond the protocol's numbers. `seil train --method NAME` starts from
// its row; docs/config.md lists the rows.
#include <string>
#include <vector>

#include "seil/nn/policy.h"

namespace seil::train {

struct TrainConfig;

struct Method {
  const char* name;        // the --method flag, config.json's "method"
  const char* paper_name;  // the paper's (Table I)
  nn::Architecture policy;
  const char* loss;                // what the policy's loss() computes, for the reference page
  bool transition_simulation;      // the buffer adds TS samples
  void (*defaults)(TrainConfig*);  // further settings (nullptr: none)
};

const std::vector<Method>& methods();
// The row of `name`; throws seil::Error "unknown method 'x' (known: ...)" for another.
const Method& method_named(const std::string& name);
const std::vector<std::string>& method_names();

}  // namespace seil::train
