#pragma once
// MJCF of the objects tasks are built from. Every object is a root body with a free
// joint; MuJoCo collides convex shapes only, so concave objects are unions of boxes.
#include <string>

namespace seil {

struct Rgba {
  double r, g, b, a = 1.0;
};

// A cube of side `side_m` (0.1 kg, as the reference's cube.urdf), centre at the body origin.
std::string cube_mjcf(const std::string& name, double side_m, const Rgba& colour, double mass_kg = 0.1);

struct BowlGeometry {
  double outer_radius_m = 0.078;  // at the rim
  double height_m = 0.063;
  double wall_thickness_m = 0.004;
  double wall_tilt_rad = 0.1885;  // 10.8 degrees outward
  double base_thickness_m = 0.006;
  int wall_segments = 16;
};

// A bowl whose body origin is the centre of its base's underside: a base of two boxes at
// 45 degrees (one contact patch, the block does not sink) and tilted wall boxes that start
// above the base, so that they never touch the table.
std::string bowl_mjcf(const std::string& name, const BowlGeometry& bowl, const Rgba& colour);

}  // namespace seil
