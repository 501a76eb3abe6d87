#pragma once
// Pictures of observation images for people: depth as a colour map (near = bright yellow,
// far = dark blue, the fingers at depth 0 white), enlarged, with the action drawn as an
// arrow from the gripper. On screen, rows (world +x) run down and columns (world +y) right:
// the view from above, so a positive yaw turns things counter-clockwise.
#include "seil/core/action.h"
#include "seil/core/observation_image.h"
#include "seil/core/rgb_image.h"

namespace seil::viz {

// `scale` screen pixels per image pixel; depths are shown over [0, max_depth_m].
RgbImage observation_picture(const ObservationImage& image, int scale, float max_depth_m);

// An arrow from the image centre along (dx, dy) (full length for |(dx, dy)| = 1: a third
// of the picture), green when the action opens the gripper, red when it closes it; a
// holding flag of 1 adds an orange frame.
void draw_action(RgbImage* picture, const NormalizedAction& action, bool holding);

// Pictures side by side in one row, `gap` pixels apart on a white background.
RgbImage picture_row(const std::vector<RgbImage>& pictures, int gap = 6);

}  // namespace seil::viz
