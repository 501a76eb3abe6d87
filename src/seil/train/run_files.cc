#include "seil/train/run_files.h"

#include <algorithm>
#include <fstream>
#include <map>

#include "seil/core/error.h"
#include "seil/data/json_file.h"

namespace seil::train {

TrainSummary read_train_summary(const std::string& path) {
  return data::parse_fields<TrainSummary>(data::read_json_file(path, "the run's summary"), path);
}

RunConfig run_config_of(const nlohmann::json& j, const std::string& source) {
  if (j.is_object()) {
    const std::vector<std::string> keys = data::field_names<RunConfig>();
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (std::find(keys.begin(), keys.end(), it.key()) == keys.end()) {
        throw Error(source + ": field '" + data::text_excerpt(it.key()) +
                    "' is not a key of a run's config.json (training settings go inside 'train')");
      }
    }
  }
  return data::parse_fields<RunConfig>(j, source);
}

RunConfig read_run_config(const std::string& path) {
  return run_config_of(data::read_json_file(path, "the run's config.json"), path);
}

std::vector<EvalRecord> read_metrics_evals(const std::string& path) {
  std::map<int, EvalRecord> by_step;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_object() || !j.contains("eval")) continue;
    const nlohmann::json& e = j["eval"];
    if (!e.is_object() || !e.contains("step") || !e.contains("success_rate")) continue;
    try {
      const EvalRecord record = data::parse_fields<EvalRecord>(e, path);
      by_step[record.step] = record;
    } catch (const Error&) {
      continue;  // mistyped: as unreadable as a torn line
    }
  }
  std::vector<EvalRecord> out;
  for (const auto& [step, record] : by_step) out.push_back(record);
  return out;
}

nlohmann::json metrics_eval_line(const EvalRecord& e) { return {{"eval", e}}; }
nlohmann::json metrics_loss_line(int step, double loss) { return {{"step", step}, {"loss", loss}}; }

}  // namespace seil::train
