#include "seil/train/methods.h"

#include "seil/core/error.h"
#include "seil/train/train_config.h"

namespace seil::train {
namespace {

void implicit_defaults(TrainConfig* c) {
  c->weight_decay = 0.0;  // the reference's IBC optimiser
  c->lr_step_every = 100;
  c->lr_gamma = 0.99;
}

}  // namespace

const std::vector<Method>& methods() {
  using nn::Architecture;
  static const std::vector<Method> rows = {
      {"seil", "SEIL", Architecture::kEquivariant, "MSE", true, nullptr},
      {"equi_bc", "Equi BC", Architecture::kEquivariant, "MSE", false, nullptr},
      {"cnn_bc", "CNN BC", Architecture::kCnn, "MSE", false, nullptr},
      {"cnn_bc_ts", "CNN BC + TS", Architecture::kCnn, "MSE", true, nullptr},
      {"implicit_bc", "Implicit BC", Architecture::kImplicit, "InfoNCE", false, implicit_defaults},
  };
  return rows;
}

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const Method& m : methods()) out.emplace_back(m.name);
    return out;
  }();
  return names;
}

const Method& method_named(const std::string& name) {
  for (const Method& m : methods()) {
    if (name == m.name) return m;
  }
  throw Error("unknown method '" + name + "' (known: " + name_list(method_names()) + ")");
}

}  // namespace seil::train
