#include "seil/tasks/registry.h"

#include <functional>
#include <utility>

#include "seil/core/error.h"
#include "seil/tasks/block_in_bowl/block_in_bowl.h"
#include "seil/tasks/block_stacking/block_stacking.h"
#include "seil/tasks/drawer_opening/drawer_opening.h"
#include "seil/tasks/shoe_packing/shoe_packing.h"
#include "seil/tasks/trash_tidying/trash_tidying.h"

namespace seil::tasks {
namespace {

const std::vector<std::pair<std::string, std::function<std::unique_ptr<Task>()>>>& registry() {
  static const std::vector<std::pair<std::string, std::function<std::unique_ptr<Task>()>>> tasks = {
      {"block_stacking", [] { return std::make_unique<BlockStackingTask>(); }},
      {"block_in_bowl", [] { return std::make_unique<BlockInBowlTask>(); }},
      {"drawer_opening", [] { return std::make_unique<DrawerOpeningTask>(); }},
      {"shoe_packing", [] { return std::make_unique<ShoePackingTask>(); }},
      {"trash_tidying", [] { return std::make_unique<TrashTidyingTask>(); }},
  };
  return tasks;
}

}  // namespace

std::vector<std::string> task_names() {
  std::vector<std::string> names;
  for (const auto& entry : registry()) names.push_back(entry.first);
  return names;
}

std::unique_ptr<Task> make_task(const std::string& name) {
  std::string known;
  for (const auto& entry : registry()) {
    if (entry.first == name) return entry.second();
    known += (known.empty() ? "" : ", ") + entry.first;
  }
  throw Error("unknown task '" + name + "' (known: " + known + ")");
}

}  // namespace seil::tasks
