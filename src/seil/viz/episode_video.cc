#include "seil/viz/episode_video.h"

#include <fmt/format.h>

#include <filesystem>

#include "seil/core/output_dir.h"
#include "seil/imageio/gif_writer.h"

namespace seil::viz {

EpisodeVideo::EpisodeVideo(const sim::Simulation& sim, std::string dir, int size_px)
    : dir_(std::move(dir)), size_px_(size_px), renderer_(sim.model(), size_px, size_px) {
  prepare_out_dir(dir_);
}

void EpisodeVideo::add_frame(const sim::Simulation& sim) {
  frames_.push_back(renderer_.render(sim.data(), render::ViewPoint{}));
}

std::string EpisodeVideo::finish_episode(int index, bool success) {
  const std::string path = dir_ + fmt::format("/episode_{:03d}_{}.gif", index, success ? "success" : "failure");
  imageio::GifWriter gif(path, size_px_, size_px_, 20);
  for (RgbImage& frame : frames_) {
    if (success) {
      fill_border(frame, 40, 180, 60, 6);
    } else {
      fill_border(frame, 210, 40, 40, 6);
    }
    gif.add(frame);
  }
  gif.finish();
  frames_.clear();
  return path;
}

}  // namespace seil::viz
