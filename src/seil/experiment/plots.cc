#include "seil/experiment/plots.h"

#include <algorithm>
#include <filesystem>
#include <set>

#include "seil/imageio/line_plot.h"

namespace seil {

std::vector<std::string> write_experiment_plots(const Grid& grid, const std::vector<CellSummary>& cells,
                                                const std::vector<Curve>& curves, const std::string& dir) {
  std::filesystem::create_directories(dir);
  // The folder holds this grid's plots only: one left by an earlier, other grid would pass for its.
  for (const auto& f : std::filesystem::directory_iterator(dir)) {
    if (f.path().extension() == ".png") std::filesystem::remove(f.path());
  }
  std::vector<std::string> written;
  for (const std::string& task : grid.tasks) {
    LinePlot by_demos;
    by_demos.title = task + ": best success rate, mean over seeds (bars: standard error)";
    by_demos.x_label = "expert demonstrations";
    by_demos.y_label = "success rate (%)";
    by_demos.y_min = 0.0;
    by_demos.y_max = 100.0;
    std::set<int> counts;
    for (const CellSummary& c : cells) {
      if (c.task == task) counts.insert(c.demos);
    }
    for (const std::string& variant : grid.variants) {
      PlotSeries s;
      s.name = variant;
      for (const CellSummary& c : cells) {
        if (c.task != task || c.variant != variant || c.best.n == 0) continue;
        s.x.push_back(c.demos);
        s.y.push_back(100.0 * c.best.mean);
        s.y_error.push_back(100.0 * c.best.se);
      }
      if (!s.x.empty()) by_demos.series.push_back(std::move(s));
    }
    by_demos.x_log = counts.size() > 2 && *counts.rbegin() >= 10 * *counts.begin();  // 1, 5, 10, 100 spread out
    by_demos.x_tick_values.assign(counts.begin(), counts.end());
    written.push_back(dir + "/" + task + "_success_vs_demos.png");
    write_plot_png(written.back(), by_demos);

    for (int n : counts) {
      LinePlot convergence;
      convergence.title = task + ", " + std::to_string(n) + " demonstration" + (n == 1 ? "" : "s") +
                          ": success rate during training, mean over seeds";
      convergence.x_label = "training step";
      convergence.y_label = "success rate (%)";
      convergence.y_min = 0.0;
      convergence.y_max = 100.0;
      for (const std::string& variant : grid.variants) {
        for (const Curve& curve : curves) {
          if (curve.task != task || curve.variant != variant || curve.demos != n || curve.points.empty()) continue;
          PlotSeries s;
          s.name = variant;
          for (std::size_t i = 0; i < curve.points.size(); ++i) {
            s.x.push_back(curve.points[i].step);
            s.y.push_back(100.0 * curve.points[i].success_rate);
            s.y_error.push_back(100.0 * curve.se[i]);
          }
          convergence.series.push_back(std::move(s));
        }
      }
      written.push_back(dir + "/" + task + "_demos" + std::to_string(n) + "_convergence.png");
      write_plot_png(written.back(), convergence);
    }
  }
  return written;
}

}  // namespace seil
