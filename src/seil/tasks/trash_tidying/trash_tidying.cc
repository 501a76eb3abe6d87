#include "seil/tasks/trash_tidying/trash_tidying.h"

#include <Eigen/Geometry>
#include <cmath>

#include "seil/sim/mjcf_scene.h"
#include "seil/tasks/placement.h"
#include "seil/tasks/task_scene.h"
#include "seil/tasks/waypoint_expert.h"

namespace seil::tasks {
namespace {

constexpr int kCarton = 3;
constexpr int kStagesPerPiece = 5;

// Gripper yaw for grasping piece k from a gripper at `yaw`. The ball and the can are grasped at
// any yaw, so the gripper keeps its own; the carton across its short side (its body y), a
// half turn being the same grasp.
double grasp_yaw(const sim::Simulation& sim, int k, double yaw) {
  if (k != kCarton) return yaw;
  return nearest_symmetric_yaw(sim.object_yaw(k) + M_PI / 2, yaw, M_PI);
}

// Fingertip height that carries piece k with its bottom above the tallest piece standing in the
// bin (the can), wherever it goes.
double carry_z(const sim::Simulation& sim, int k) {
  return TrashTidyingTask::kCarryBottom_m + TrashTidyingTask::rest_height(sim, k) -
         TrashTidyingTask::grasp_below_centre(k);
}

// Per piece, in the order ball, can, carton: pre-grasp above its centre (open), grasp at its
// centre or a little below (close), lift, over its drop spot, down to just above the rim,
// open. The carton is turned on the way to lie along the bin's x axis, where its spot is long
// enough for it.
class TrashTidyingExpert : public WaypointExpert {
 protected:
  std::optional<Waypoint> waypoint(int stage, const sim::Simulation& sim, const Pose& start) const override {
    if (stage >= TrashTidyingTask::kPieces * kStagesPerPiece) return std::nullopt;
    const int k = 1 + stage / kStagesPerPiece;
    const Eigen::Vector3d p = sim.object_position(k);
    switch (stage % kStagesPerPiece) {
      case 0:
        return Waypoint{
            {p.x(), p.y(), p.z() + TrashTidyingTask::kApproachHeight_m, grasp_yaw(sim, k, start.yaw)}, 1.0, 1.0};
      case 1:
        return Waypoint{
            {p.x(), p.y(), p.z() - TrashTidyingTask::grasp_below_centre(k), grasp_yaw(sim, k, start.yaw)}, 1.0, 0.0};
      case 2:
        return Waypoint{{start.x, start.y, carry_z(sim, k), start.yaw}, 0.0, 0.0};
      default: {
        const Eigen::Vector3d drop = TrashTidyingTask::drop_spot(sim, k);
        const double yaw =
            k == kCarton ? nearest_symmetric_yaw(sim.object_yaw(TrashTidyingTask::kBin) + M_PI / 2, start.yaw, M_PI)
                         : start.yaw;
        if (stage % kStagesPerPiece == 3) return Waypoint{{drop.x(), drop.y(), carry_z(sim, k), yaw}, 0.0, 0.0};
        return Waypoint{{drop.x(), drop.y(), drop.z(), start.yaw}, 0.0, 1.0};
      }
    }
  }
};

}  // namespace

sim::SceneMjcf TrashTidyingTask::scene() const {
  return task_scene("trash_tidying.xml",
                    {{"trash_bin.xml", sim::mjcf_worldbody_file(bin_mjcf("trash_bin", bin(), {0.3, 0.5, 0.35}))}});
}

void TrashTidyingTask::reset(sim::Simulation& sim, Rng& rng) const {
  const std::vector<double> paddings = {kBinPadding_m, kPiecePadding_m, kPiecePadding_m, kPiecePadding_m};
  const auto xy = sample_positions(rng, sim.config().workspace, paddings,
                                   [](int i, int) { return i == kBin ? kBinClearance_m : kPieceSpacing_m; });
  sim.place_fixture(kBin, {xy[0].x(), xy[0].y(), 0.0}, rng.uniform(-M_PI, M_PI));
  for (int k = 1; k <= kPieces; ++k) {
    sim.place_object(k, {xy[k].x(), xy[k].y(), rest_height(sim, k)}, rng.uniform(-M_PI, M_PI));
  }
}

double TrashTidyingTask::rest_height(const sim::Simulation& sim, int k) {
  // The scene file puts each piece's centre at the height it rests at on the table.
  return sim.model()->body_pos[3 * sim.object_body(k) + 2];
}

double TrashTidyingTask::grasp_below_centre(int k) {
  // Pads hang up from the fingertips: closed on a round piece's upper half they squeeze it
  // down and out, so the ball is taken across its equator; the can across its middle.
  constexpr double kBelow[kPieces] = {0.01, 0.015, 0.0};
  return kBelow[k - 1];
}

Eigen::Vector3d TrashTidyingTask::drop_spot(const sim::Simulation& sim, int k) {
  // Ball and can in the two corners of one half, the carton along the other half.
  const double a = 0.46 * bin().inner_half_side_m;
  const Eigen::Vector3d spots_B[kPieces] = {{-a, -a, 0}, {a, -a, 0}, {0, 0.5 * bin().inner_half_side_m, 0}};
  // Low, so that the can does not topple as it lands: the piece's bottom just above the rim.
  const double fingertips_above_bottom = rest_height(sim, k) - grasp_below_centre(k);
  const Eigen::Vector3d spot_B =
      spots_B[k - 1] + Eigen::Vector3d(0, 0, bin().height_m + kReleaseClearance_m + fingertips_above_bottom);
  return sim.object_position(kBin) + sim.object_orientation(kBin) * spot_B;
}

Eigen::Vector3d TrashTidyingTask::in_bin_frame(const sim::Simulation& sim, int k) {
  return sim.object_orientation(kBin).inverse() * (sim.object_position(k) - sim.object_position(kBin));
}

bool TrashTidyingTask::success(const sim::Simulation& sim) const {
  const RobotState robot = sim.robot_state();
  if (robot.holding || robot.opening < kMinOpenRatio) return false;
  for (int k = 1; k <= kPieces; ++k) {
    const Eigen::Vector3d p_B = in_bin_frame(sim, k);
    const bool inside = std::abs(p_B.x()) < bin().inner_half_side_m && std::abs(p_B.y()) < bin().inner_half_side_m;
    if (!inside || p_B.z() > bin().height_m + kAboveRimSlack_m) return false;
  }
  return true;
}

std::unique_ptr<Expert> TrashTidyingTask::make_expert() const { return std::make_unique<TrashTidyingExpert>(); }

}  // namespace seil::tasks
