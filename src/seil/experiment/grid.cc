#include "seil/experiment/grid.h"

#include <algorithm>
#include <cctype>
#include <limits>
#include <map>
#include <set>
#include <type_traits>

#include "seil/core/error.h"
#include "seil/data/json_file.h"
#include "seil/tasks/registry.h"

namespace seil::experiment {
namespace {

const std::set<std::string> kGridKeys = {"protocol", "tasks",  "methods",  "variants",        "demos",
                                         "seeds",    "config", "parallel", "threads_per_run", "grids"};

// `key` of the sub-grid, else of its parent, else `fallback`.
nlohmann::json lookup(const nlohmann::json& sub, const nlohmann::json& top, const char* key,
                      const nlohmann::json& fallback) {
  if (sub.contains(key)) return sub.at(key);
  if (top.contains(key)) return top.at(key);
  return fallback;
}

template <typename T>
std::vector<T> list_of(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.empty()) throw Error(where + ": expected a non-empty list, got " + data::json_excerpt(j));
  std::vector<T> out;
  for (const auto& item : j) {
    if constexpr (std::is_arithmetic_v<T>) {
      constexpr auto kMax = static_cast<unsigned long long>(std::numeric_limits<T>::max());
      if (!item.is_number_integer() || (!item.is_number_unsigned() && item.get<long long>() < 0) ||
          item.get<unsigned long long>() > kMax) {
        throw Error(where + ": expected non-negative integers up to " + std::to_string(std::numeric_limits<T>::max()) +
                    ", got " + data::json_excerpt(item));
      }
    }
    try {
      out.push_back(item.get<T>());
    } catch (const nlohmann::json::exception&) {
      throw Error(where + ": wrong type of element " + data::json_excerpt(item));
    }
  }
  return out;
}

void check_keys(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw Error(where + ": expected an object, got " + data::json_excerpt(j));
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!kGridKeys.count(it.key())) throw Error(where + ": unknown field '" + data::text_excerpt(it.key()) + "'");
  }
}

// Deep merge: `over`'s leaves replace `base`'s.
nlohmann::json merged(nlohmann::json base, const nlohmann::json& over) {
  if (over.is_object()) base.merge_patch(over);
  return base;
}

std::vector<GridVariant> variants_of(const nlohmann::json& sub, const nlohmann::json& top, const std::string& where) {
  std::vector<GridVariant> out;
  const nlohmann::json none;
  const nlohmann::json methods = lookup(sub, top, "methods", none);
  const nlohmann::json variants = lookup(sub, top, "variants", none);
  if (methods.is_null() && variants.is_null()) throw Error(where + ": needs 'methods' or 'variants'");
  if (!methods.is_null()) {
    for (const std::string& m : list_of<std::string>(methods, where + " field 'methods'"))
      out.push_back({m, m, nlohmann::json::object()});
  }
  if (!variants.is_null()) {
    if (!variants.is_array())
      throw Error(where + " field 'variants': expected a list, got " + data::json_excerpt(variants));
    for (const auto& v : variants) {
      const std::string w = where + " field 'variants'";
      if (!v.is_object() || !v.contains("name") || !v.contains("method") || !v["name"].is_string() ||
          !v["method"].is_string()) {
        throw Error(w + ": each needs a string 'name' and 'method', got " + data::json_excerpt(v));
      }
      for (auto it = v.begin(); it != v.end(); ++it) {
        if (it.key() != "name" && it.key() != "method" && it.key() != "config") {
          throw Error(w + ": unknown field '" + data::text_excerpt(it.key()) + "' in variant " +
                      data::json_excerpt(v["name"]));
        }
      }
      const std::string name = v["name"];
      // A folder name, a CSV field and a markdown cell at once.
      const bool plain = !name.empty() && name[0] != '.' && std::all_of(name.begin(), name.end(), [](char ch) {
        return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.';
      });
      if (!plain) throw Error(w + ": variant name '" + name + "' must be a plain folder name ([A-Za-z0-9_.-])");
      const nlohmann::json config = v.value("config", nlohmann::json::object());
      if (!config.is_object()) throw Error(w + ": 'config' of variant '" + name + "' must be an object");
      out.push_back({name, v["method"], config});
    }
  }
  return out;
}

}  // namespace

Grid parse_grid(const nlohmann::json& top, const std::string& source) {
  check_keys(top, source);
  std::vector<nlohmann::json> subs;
  if (top.contains("grids")) {
    const std::string w = source + " field 'grids'";
    if (!top["grids"].is_array() || top["grids"].empty()) throw Error(w + ": expected a non-empty list");
    for (const auto& s : top["grids"]) {
      check_keys(s, w);
      for (const char* key : {"grids", "parallel", "threads_per_run"}) {
        if (s.contains(key)) throw Error(w + ": '" + key + "' belongs to the top level, not a sub-grid");
      }
      subs.push_back(s);
    }
  } else {
    subs.push_back(nlohmann::json::object());
  }
  Grid grid;
  auto get_int = [&](const char* key, int fallback, int min) {
    if (!top.contains(key)) return fallback;
    if (!top[key].is_number_integer() || top[key].get<int>() < min) {
      throw Error(source + " field '" + key + "': expected an integer >= " + std::to_string(min) + ", got " +
                  data::json_excerpt(top[key]));
    }
    return top[key].get<int>();
  };
  grid.parallel = get_int("parallel", 1, 1);
  grid.threads_per_run = get_int("threads_per_run", 0, 0);

  std::map<std::string, train::TrainConfig> seen_configs;
  std::map<std::pair<std::string, std::uint64_t>, std::size_t> data_index;
  for (std::size_t g = 0; g < subs.size(); ++g) {
    const nlohmann::json& sub = subs[g];
    const std::string where = subs.size() > 1 ? source + " grids[" + std::to_string(g) + "]" : source;
    const nlohmann::json protocol_j = lookup(sub, top, "protocol", "cpu");
    if (!protocol_j.is_string())
      throw Error(where + " field 'protocol': expected a string, got " + data::json_excerpt(protocol_j));
    const std::string protocol = protocol_j;
    const nlohmann::json none;
    const auto tasks = list_of<std::string>(lookup(sub, top, "tasks", none), where + " field 'tasks'");
    const auto demos = list_of<int>(lookup(sub, top, "demos", none), where + " field 'demos'");
    const auto seeds =
        list_of<std::uint64_t>(lookup(sub, top, "seeds", nlohmann::json::array({0})), where + " field 'seeds'");
    // Settings for every run: the top level's, then the sub-grid's on top.
    nlohmann::json common = top.value("config", nlohmann::json::object());
    if (!common.is_object()) throw Error(source + " field 'config': expected an object");
    if (sub.contains("config")) {
      if (!sub["config"].is_object()) throw Error(where + " field 'config': expected an object");
      common = merged(common, sub["config"]);
    }
    const std::vector<GridVariant> variants = variants_of(sub, top, where);
    for (const std::string& task : tasks) {
      const std::vector<std::string> known = tasks::task_names();
      if (std::find(known.begin(), known.end(), task) == known.end()) {
        throw Error(where + " field 'tasks': unknown task '" + task + "'");
      }
      for (int n : demos) {
        if (n < 1) throw Error(where + " field 'demos': counts must be at least 1, got " + std::to_string(n));
      }
      for (const GridVariant& variant : variants) {
        for (int n : demos) {
          for (std::uint64_t seed : seeds) {
            GridRun run;
            run.task = task;
            run.variant = variant;
            run.protocol = protocol;
            run.demos = n;
            run.seed = seed;
            run.overrides = merged(common, variant.config);
            const std::string what = where + " variant '" + variant.name + "' settings";
            train::TrainConfig base;
            try {
              base = train::make_train_config(variant.method, protocol);
            } catch (const Error& e) {
              throw Error(what + ": " + e.what());
            }
            run.config = train::train_config_from_json(run.overrides, base, what);
            run.config.seed = seed;
            run.dir =
                "runs/" + task + "/" + variant.name + "/demos" + std::to_string(n) + "/seed" + std::to_string(seed);
            // Sub-grids may overlap; the same folder must then mean the same run.
            const auto [seen, added] = seen_configs.emplace(run.dir, run.config);
            if (!added) {
              const std::string field = train::config_mismatch(seen->second, run.config);
              if (!field.empty() || seen->second.steps != run.config.steps) {
                throw Error(what + ": " + run.dir + " is defined twice with different settings (" +
                            (field.empty() ? "steps" : field.substr(1)) + ")");
              }
              continue;
            }
            auto key = std::make_pair(task, seed);
            auto it = data_index.find(key);
            if (it == data_index.end()) {
              it = data_index.emplace(key, grid.data.size()).first;
              grid.data.push_back({task, seed, 0, "data/" + task + "/seed" + std::to_string(seed)});
            }
            GridData& d = grid.data[it->second];
            d.episodes = std::max(d.episodes, n);
            run.data = d.dir + "/demos.h5";
            if (std::find(grid.tasks.begin(), grid.tasks.end(), task) == grid.tasks.end()) grid.tasks.push_back(task);
            if (std::find(grid.variants.begin(), grid.variants.end(), variant.name) == grid.variants.end()) {
              grid.variants.push_back(variant.name);
            }
            grid.runs.push_back(std::move(run));
          }
        }
      }
    }
  }
  if (grid.runs.empty()) throw Error(source + ": the grid has no runs");
  // The table's column groups in the registry's order (the paper's: stacking, bowl, drawer, shoe).
  const std::vector<std::string> order = tasks::task_names();
  std::stable_sort(grid.tasks.begin(), grid.tasks.end(), [&order](const std::string& a, const std::string& b) {
    return std::find(order.begin(), order.end(), a) < std::find(order.begin(), order.end(), b);
  });
  return grid;
}

Grid read_grid(const std::string& path) { return parse_grid(data::read_json_file(path, "the grid file"), path); }

}  // namespace seil::experiment
