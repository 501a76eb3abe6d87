#include "seil/experiment/paper_results.h"

#include <array>

namespace seil::experiment {
namespace {

struct PaperRow {
  const char* method;
  // Per task in the table's order, the rates at 1, 5, 10 and 100 demonstrations.
  std::array<std::array<double, 4>, 4> rates;
};

constexpr const char* kTasks[4] = {"block_stacking", "block_in_bowl", "drawer_opening", "shoe_packing"};
constexpr int kDemos[4] = {1, 5, 10, 100};

const PaperRow kTable1[] = {
    {"cnn_bc", {{{18.5, 73.5, 79.0, 90.5}, {19.0, 93.5, 99.0, 100}, {31.0, 66.5, 76.0, 88.5}, {2.0, 4.7, 12.0, 20.0}}}},
    {"implicit_bc",
     {{{11.0, 9.5, 51.0, 80.5}, {13.0, 99.5, 100, 100}, {31.0, 63.5, 71.5, 81.5}, {0.5, 5.5, 12.0, 13.0}}}},
    {"cnn_bc_ts",
     {{{41.0, 75.0, 87.0, 92.0}, {52.2, 91.0, 96.5, 98.5}, {53.5, 76.0, 75.0, 84.5}, {7.5, 13.0, 22.0, 26.0}}}},
    {"equi_bc", {{{33.5, 87.5, 93.0, 100}, {46.5, 99.5, 99.5, 100}, {62.5, 88.5, 91.0, 100}, {1.5, 22.5, 39.5, 75.0}}}},
    {"seil", {{{71.5, 99.5, 98.5, 100}, {75.0, 98.0, 100, 100}, {78.5, 87.5, 93.5, 96.5}, {16.5, 57.3, 68.0, 72.0}}}},
};

}  // namespace

std::optional<double> paper_success_percent(const std::string& task, const std::string& method, int demos) {
  for (const PaperRow& row : kTable1) {
    if (method != row.method) continue;
    for (int t = 0; t < 4; ++t) {
      if (task != kTasks[t]) continue;
      for (int d = 0; d < 4; ++d) {
        if (demos == kDemos[d]) return row.rates[t][d];
      }
    }
  }
  return std::nullopt;
}

}  // namespace seil::experiment
