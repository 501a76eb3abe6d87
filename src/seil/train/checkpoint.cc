#include "seil/train/checkpoint.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "seil/core/atomic_file.h"
#include "seil/core/error.h"
#include "seil/data/json_file.h"
#include "seil/train/archive_integrity.h"

namespace seil::train {

nlohmann::json checkpoint_meta_json(const CheckpointMeta& m) {
  const nn::PolicyConfig& p = m.config.policy;
  return {{"format", "seil-checkpoint"},
          {"format_version", kCheckpointFormatVersion},
          {"config", to_json(m.config)},
          {"action_limits", {{"dpos_m", m.limits.dpos_m}, {"drot_rad", m.limits.drot_rad}}},
          {"group", p.architecture == nn::Architecture::kEquivariant ? (p.dihedral ? "D4" : "C4") : "none"},
          {"observation",
           {{"size_px", m.config.buffer.observation.size_px}, {"extent_m", m.config.buffer.observation.extent_m}}},
          {"task", m.task},
          {"data", m.data},
          {"demo_seeds", m.demo_seeds},
          {"simulation", m.simulation},
          {"step", m.step},
          {"evals", m.evals},
          {"best_success_rate", m.best_success_rate},
          {"best_step", m.best_step},
          {"batch_rng_state", m.batch_rng_state},
          {"train_seconds", m.train_seconds}};
}

torch::Tensor torch_rng_state() { return at::detail::getDefaultCPUGenerator().get_state(); }

void set_torch_rng_state(const torch::Tensor& state) {
  at::Generator generator = at::detail::getDefaultCPUGenerator();  // a handle: shares the default's state
  generator.set_state(state);
}

void save_checkpoint(const std::string& path, const CheckpointMeta& meta, nn::PolicyImpl& policy,
                     torch::optim::Optimizer* optimizer) {
  torch::serialize::OutputArchive archive;
  archive.write("meta", c10::IValue(checkpoint_meta_json(meta).dump()));
  torch::serialize::OutputArchive weights;
  policy.save(weights);
  archive.write("policy", weights);
  if (optimizer) {
    torch::serialize::OutputArchive state;
    optimizer->save(state);
    archive.write("optimizer", state);
  }
  archive.write("torch_rng", torch_rng_state());
  // Serialised in memory first: torch's own file writer loses errno's reason for a failure.
  std::ostringstream bytes;
  try {
    archive.save_to(bytes);
  } catch (const c10::Error& e) {
    throw Error(path + ": cannot serialise the checkpoint: " + e.what_without_backtrace());
  }
  write_file_atomically(path, bytes.str());
}

namespace {

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes;
  if (in) bytes.assign(std::istreambuf_iterator<char>(in), {});
  if (!in && !in.eof()) throw Error(path + ": cannot read: " + std::strerror(errno));
  return bytes;
}

}  // namespace

LoadedCheckpoint load_checkpoint(const std::string& path, torch::Device device) {
  if (!std::filesystem::exists(path)) throw Error(path + ": no such checkpoint");
  const std::string bytes = read_bytes(path);
  check_archive_records(path, bytes);
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(bytes.data(), bytes.size(), device);
  } catch (const std::exception& e) {
    // Not only c10::Error: damaged TorchScript code in the archive throws the TorchScript
    // compiler's torch::jit::ErrorReport (found by fuzz/checkpoint_fuzz). The first line is the
    // message without libtorch's backtrace.
    const std::string why = e.what();
    throw Error(path + ": not a seil checkpoint, or damaged (cannot read it as a torch archive: " +
                why.substr(0, why.find('\n')) + ")");
  }
  c10::IValue meta_value;
  if (!archive.try_read("meta", meta_value) || !meta_value.isString()) {
    throw Error(path + ": field 'meta': missing: not a seil checkpoint");
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(meta_value.toStringRef());
  } catch (const nlohmann::json::exception&) {
    throw Error(path + ": field 'meta': not JSON");
  }
  if (j.value("format", std::string()) != "seil-checkpoint")
    throw Error(path + ": field 'meta/format': not a seil checkpoint");
  if (j.value("format_version", 0) != kCheckpointFormatVersion) {
    throw Error(path +
                ": field 'meta/format_version': " + data::json_excerpt(j.value("format_version", nlohmann::json())) +
                " is not supported (this build reads " + std::to_string(kCheckpointFormatVersion) + ")");
  }
  LoadedCheckpoint out;
  CheckpointMeta& m = out.meta;
  try {
    m.config = saved_train_config_from_json(j.at("config"), TrainConfig{}, path + " (meta/config)");
    m.limits.dpos_m = j.at("action_limits").at("dpos_m").get<double>();
    m.limits.drot_rad = j.at("action_limits").at("drot_rad").get<double>();
    m.task = j.at("task").get<std::string>();
    m.data = j.value("data", std::string());
    m.simulation = j.value("simulation", nlohmann::json::object());
    m.step = j.at("step").get<int>();
    m.demo_seeds = j.value("demo_seeds", std::vector<std::uint64_t>());
    m.evals = data::parse_fields<std::vector<EvalRecord>>(j.at("evals"), path + ": meta/evals");
    m.best_success_rate = j.at("best_success_rate").get<double>();
    m.best_step = j.at("best_step").get<int>();
    m.batch_rng_state = j.value("batch_rng_state", std::string());
    m.train_seconds = j.value("train_seconds", 0.0);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": field 'meta': incomplete or mistyped (" + e.what() + ")");
  }
  out.policy = nn::make_policy(m.config.policy);
  torch::serialize::InputArchive weights;
  if (!archive.try_read("policy", weights)) throw Error(path + ": field 'policy': missing weights");
  // Module::load replaces tensors whatever their shape: compare with the architecture's own.
  std::vector<std::vector<int64_t>> shapes;
  for (const auto& p : out.policy->named_parameters()) shapes.push_back(p.value().sizes().vec());
  try {
    out.policy->load(weights);
    std::size_t i = 0;
    for (const auto& p : out.policy->named_parameters()) {
      if (p.value().sizes().vec() != shapes.at(i++)) {
        throw Error(path + ": field 'policy/" + p.key() + "': its shape does not fit the " +
                    name_of(m.config.policy.architecture) + " policy the checkpoint's config describes");
      }
    }
  } catch (const c10::Error& e) {
    throw Error(path + ": field 'policy': the weights do not fit the " + name_of(m.config.policy.architecture) +
                " policy its config describes");
  }
  out.policy->to(device);
  auto optimizer = std::make_unique<torch::serialize::InputArchive>();
  if (archive.try_read("optimizer", *optimizer)) out.optimizer = std::move(optimizer);
  torch::Tensor rng;
  if (archive.try_read("torch_rng", rng)) out.torch_rng_state = rng;
  return out;
}

}  // namespace seil::train
