#pragma once
// One point per voxel: what keeps outlier removal within a robot's time budget. Three 640 x 480
// cameras give about as many points in the crop box as there are pixels on it; at 2 mm voxels,
// well under the observation's 4.7 mm pixel, the projection sees the same surfaces from a
// fraction of the points.
#include <Eigen/Core>
#include <vector>

namespace seil::sensors {

// Keeps the first point (in order) of every cubic voxel of side voxel_m (> 0); the order of the
// kept points is preserved, so the result depends only on the input.
void voxel_downsample(std::vector<Eigen::Vector3f>* points, double voxel_m);

}  // namespace seil::sensors
