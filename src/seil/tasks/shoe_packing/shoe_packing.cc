#include "seil/tasks/shoe_packing/shoe_packing.h"

#include <cmath>
#include <vector>

#include "seil/sim/mjcf_scene.h"
#include "seil/tasks/task_scene.h"
#include "seil/tasks/waypoint_expert.h"

namespace seil::tasks {
namespace {

constexpr int kRack = 0;
constexpr int kStagesPerShoe = 5;

// The reference's placement (_getValidPositions): one object after the other, each with up
// to 100 draws to keep min_distance from those before it, the whole scene redrawn when one
// runs out. Drawing all three jointly (placement.h) is a different distribution, and with
// these paddings a rare joint hit (about 0.4 % of draws).
std::vector<Eigen::Vector2d> sequential_positions(Rng& rng, const Workspace& ws, const std::vector<double>& paddings,
                                                  double min_distance) {
  auto place_one = [&](std::vector<Eigen::Vector2d>& positions, double padding) {
    for (int attempt = 0; attempt < 100; ++attempt) {
      const Eigen::Vector2d p(rng.uniform(ws.lo.x() + padding / 2, ws.hi.x() - padding / 2),
                              rng.uniform(ws.lo.y() + padding / 2, ws.hi.y() - padding / 2));
      bool ok = true;
      for (const auto& q : positions) ok = ok && (p - q).norm() > min_distance;
      if (ok) {
        positions.push_back(p);
        return true;
      }
    }
    return false;
  };
  while (true) {
    std::vector<Eigen::Vector2d> positions;
    bool complete = true;
    for (double padding : paddings) complete = complete && place_one(positions, padding);
    if (complete) return positions;
  }
}

// Reference stages, for shoe a into slot 0 and then shoe b into slot 1: pre-grasp 0.15 m above
// the shoe (open), grasp 5 mm above its sole (close), lift by 0.15 m, to 0.06 m above the slot
// with yaw = rack yaw - pi/2 (the shoe's length along the rack's depth), open. The grasp yaw
// is the shoe's own, not wrapped: a shoe is not symmetric, and the place yaw then turns it to
// a fixed heading; the per-step yaw delta always takes the shorter way round, which is the
// reference's unwrapping by 2 pi.
class ShoePackingExpert : public WaypointExpert {
 protected:
  std::optional<Waypoint> waypoint(int stage, const sim::Simulation& sim, const Pose& start) const override {
    if (stage >= 2 * kStagesPerShoe) return std::nullopt;
    const int k = stage / kStagesPerShoe;
    const int shoe = 1 + k;
    const Eigen::Vector3d p = sim.object_position(shoe);
    const double shoe_yaw = sim.object_yaw(shoe);
    const Eigen::Vector3d slot = ShoePackingTask::slot(sim, k);
    const double place_yaw = wrap_angle(sim.object_yaw(kRack) - M_PI / 2);
    const double release_z = slot.z() + ShoePackingTask::kReleaseHeight_m;
    const double lift = ShoePackingTask::kApproachHeight_m - ShoePackingTask::kGraspHeight_m;
    switch (stage % kStagesPerShoe) {
      case 0:
        return Waypoint{{p.x(), p.y(), p.z() + ShoePackingTask::kApproachHeight_m, shoe_yaw}, 1.0, 1.0};
      case 1:
        return Waypoint{{p.x(), p.y(), p.z() + ShoePackingTask::kGraspHeight_m, shoe_yaw}, 1.0, 0.0};
      case 2:
        return Waypoint{{start.x, start.y, start.z + lift, start.yaw}, 0.0, 0.0};
      case 3:
        return Waypoint{{slot.x(), slot.y(), release_z, place_yaw}, 0.0, 0.0};
      default:
        return Waypoint{{slot.x(), slot.y(), release_z, place_yaw}, 0.0, 1.0};
    }
  }
};

}  // namespace

sim::SceneMjcf ShoePackingTask::scene() const {
  return task_scene(
      "shoe_packing.xml",
      {{"shoe_rack.xml", sim::mjcf_worldbody_file(shoe_rack_mjcf("shoe_rack", rack(), {0.6, 0.45, 0.3}))}});
}

void ShoePackingTask::reset(sim::Simulation& sim, Rng& rng) const {
  const auto xy = sequential_positions(rng, sim.config().workspace, {kRackPadding_m, kShoePadding_m, kShoePadding_m},
                                       kShoePadding_m);
  sim.place_fixture(kRack, {xy[0].x(), xy[0].y(), 0.0}, rng.uniform(-M_PI / 2, M_PI / 2));
  for (int i = 1; i <= 2; ++i) sim.place_object(i, {xy[i].x(), xy[i].y(), 0.0}, rng.uniform(-M_PI / 2, M_PI / 2));
}

Eigen::Vector3d ShoePackingTask::slot(const sim::Simulation& sim, int k) {
  const double side = k == 0 ? -1.0 : 1.0;
  const Eigen::Vector3d slot_R(0, side * rack().slot_offset_m, rack().height_m);
  return sim.object_position(kRack) + sim.object_orientation(kRack) * slot_R;
}

bool ShoePackingTask::success(const sim::Simulation& sim) const {
  for (int shoe = 1; shoe <= 2; ++shoe) {
    const bool upright = sim.object_orientation(shoe).toRotationMatrix()(2, 2) > std::cos(kMaxTilt_rad);
    if (!upright || !sim.objects_touch(shoe, kRack)) return false;
  }
  auto near = [&sim](int shoe, int k) {
    return (sim.object_position(shoe) - slot(sim, k)).head<2>().norm() < kMaxSlotDistanceXY_m;
  };
  return (near(1, 0) && near(2, 1)) || (near(1, 1) && near(2, 0));
}

std::unique_ptr<Expert> ShoePackingTask::make_expert() const { return std::make_unique<ShoePackingExpert>(); }

}  // namespace seil::tasks
