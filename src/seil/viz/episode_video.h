#pragma once
// Animated GIFs of episodes from a fixed viewpoint, one frame per environment step; the
// frame border is green for a success and red for a failure.
#include <memory>
#include <string>
#include <vector>

#include "seil/core/rgb_image.h"
#include "seil/render/scene_renderer.h"
#include "seil/sim/simulation.h"

namespace seil::viz {

class EpisodeVideo {
 public:
  EpisodeVideo(const sim::Simulation& sim, std::string dir, int size_px = 320);
  void add_frame(const sim::Simulation& sim);
  // Writes DIR/episode_<index>_<success|failure>.gif and starts a new episode.
  std::string finish_episode(int index, bool success);

 private:
  std::string dir_;
  int size_px_;
  render::SceneRenderer renderer_;
  std::vector<RgbImage> frames_;
};

}  // namespace seil::viz
