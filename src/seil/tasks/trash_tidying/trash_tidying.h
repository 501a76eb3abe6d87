#pragma once
// Trash Tidying: put three pieces of trash of different shapes into a bin (the first task of
// the SEIL paper's real-robot Table II; the paper has no simulated version of it). The scene is
// trash_tidying.xml beside this file, the pieces included; the bin is generated from bin()
// (bin_mjcf) and included into it.
#include <Eigen/Core>

#include "seil/tasks/objects.h"
#include "seil/tasks/task.h"

namespace seil::tasks {

class TrashTidyingTask : public Task {
 public:
  static constexpr int kBin = 0;
  static constexpr int kPieces = 3;  // objects 1 (crumpled ball), 2 (can), 3 (carton)
  static constexpr double kBinPadding_m = 0.16;
  static constexpr double kPiecePadding_m = 0.08;
  // Centre distances: between pieces, wide enough for open fingers around one to miss the
  // next; between a piece and the bin, for open fingers to miss the bin's corner.
  static constexpr double kPieceSpacing_m = 0.1;
  static constexpr double kBinClearance_m = 0.16;
  // The gripper's fingertips above a piece's centre before grasping it, a held piece's bottom
  // above the rim when dropping it, and above the table while carrying it. The first and the
  // last keep open fingers and held pieces clear of the can standing in the bin (7.6 cm tall)
  // on the way between the bin and the next piece.
  static constexpr double kApproachHeight_m = 0.085;
  static constexpr double kReleaseClearance_m = 0.015;
  static constexpr double kCarryBottom_m = 0.095;
  // A piece counts as in the bin up to this far above the rim (its centre), so that one lying
  // on another inside the walls counts.
  static constexpr double kAboveRimSlack_m = 0.03;
  static constexpr double kMinOpenRatio = 0.8;

  std::string name() const override { return "trash_tidying"; }
  sim::SceneMjcf scene() const override;
  // The bin (a fixture) and the three pieces.
  std::vector<std::string> object_bodies() const override { return {"trash_bin", "crumpled_ball", "can", "carton"}; }
  void reset(sim::Simulation& sim, Rng& rng) const override;
  // Every piece's centre inside the bin's inner walls and at most 3 cm above its rim, the
  // gripper open and holding nothing.
  bool success(const sim::Simulation& sim) const override;
  std::unique_ptr<Expert> make_expert() const override;
  // Three picks and places take the expert about 80 steps, against the other tasks' one or two.
  int max_steps() const override { return 150; }

  // Height of piece k's (1..3) centre when it rests on the table, and how far below its centre
  // the fingertips grasp it.
  static double rest_height(const sim::Simulation& sim, int k);
  static double grasp_below_centre(int k);
  // Where the fingertips drop piece k (1..3), in the world: above its own spot inside the bin,
  // so that the three do not pile up above the rim.
  static Eigen::Vector3d drop_spot(const sim::Simulation& sim, int k);
  // Piece k's centre in the bin's frame (origin on the floor below the bin's centre).
  static Eigen::Vector3d in_bin_frame(const sim::Simulation& sim, int k);
  static const BinGeometry& bin() {
    static const BinGeometry geometry;
    return geometry;
  }
};

}  // namespace seil::tasks
