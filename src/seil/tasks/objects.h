#pragma once
// The objects of the tasks' scenes. Those whose geometry is fixed are written in the task's MJCF
// file (task_scene.h); the ones here are generated, because C++ computes their geometry from
// parameters that the task's expert or success check uses as well, and each is included into
// its task's scene as a file of its own (mjcf_worldbody_file). Every movable object is a root
// body with a free joint, every fixture (cabinet, rack) a mocap root body; MuJoCo collides
// convex shapes only, so concave objects are unions of boxes and cylinders (the depth cameras
// see primitives only).
#include <string>

#include "seil/sim/simulation.h"

namespace seil::tasks {

struct Rgba {
  double r, g, b, a = 1.0;
};

// Half the side of object `i`, a cube (a root body whose one geom is a cubic box), as the
// scene's MJCF gives it; throws seil::Error for another shape.
double cube_half_side(const sim::Simulation& sim, int i);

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
// above the base, so that they never touch the table. Generated: the walls' sizes, positions
// and tilts are trigonometry of the rim radius, height, tilt and segment count.
std::string bowl_mjcf(const std::string& name, const BowlGeometry& bowl, const Rgba& colour);

// A cabinet with one drawer, drawer1.urdf at the reference's scale 0.3, plus the reference's
// fixed handle (drawer_handle.py, not scaled). Frame: origin on the floor below the closed
// drawer's centre, +x the drawer's pull direction, z up. Generated: the expert aims at the
// handle from handle_x() and drawer_centre_z_m, and each of the thirteen geoms is a sum of the
// same dimensions (the shell's inner faces one clearance off the drawer, the handle off the
// face), which written out would repeat every dimension many times.
struct CabinetGeometry {
  double wall_thickness_m = 0.006;
  double drawer_depth_m = 0.21;  // outer, along x
  double drawer_width_m = 0.21;
  double drawer_height_m = 0.09;
  double drawer_centre_z_m = 0.054;
  double clearance_m = 0.003;       // between the drawer and the shell on every side
  double face_overhang_m = 0.0015;  // the drawer face stands this far out of the shell
  double handle_offset_m = 0.05;    // from the face's mid-plane to the bar's axis
  double handle_length_m = 0.1;
  double handle_diameter_m = 0.015;
  double sidebar_spacing_m = 0.07;
  double sidebar_diameter_m = 0.01;
  double max_opening_m = 0.2;  // slide range
  double drawer_mass_kg = 0.3;
  // A pulled drawer stays where it is left; nothing opens it but a pull.
  double damping_Ns_per_m = 2.0;
  double frictionloss_N = 0.5;

  double face_x() const { return drawer_depth_m / 2 - wall_thickness_m / 2; }  // face mid-plane
  double handle_x() const { return face_x() + handle_offset_m; }               // bar axis
};

// Root body `name` is a mocap body (a fixture, Simulation::place_fixture); the drawer is
// body `name`_drawer on slide joint cabinet_slide_joint(name), with the handle on it.
// Drawer and shell do not collide with each other (the joint alone guides the drawer).
std::string cabinet_mjcf(const std::string& name, const CabinetGeometry& cabinet, const Rgba& shell_colour,
                         const Rgba& drawer_colour, const Rgba& handle_colour);
inline std::string cabinet_slide_joint(const std::string& name) { return name + "_slide"; }

// A shoe rack (the reference's shoe_rack_short bench at scale 0.7, about 0.11 x 0.195 x 0.09 m):
// a board on four legs. Frame: origin on the floor below the board's centre. The two slots are
// on the board's top at (0, -+slot_offset_m, height_m). Root body `name` is a mocap body.
// Generated: the expert and the success check place the slots on the board's top at height_m,
// from which the board's and the legs' sizes and positions follow.
struct ShoeRackGeometry {
  double depth_m = 0.112;  // along x
  double width_m = 0.199;  // along y, the slots' axis
  double height_m = 0.0945;
  double board_thickness_m = 0.012;
  double leg_side_m = 0.016;
  double slot_offset_m = 0.035;
};

std::string shoe_rack_mjcf(const std::string& name, const ShoeRackGeometry& rack, const Rgba& colour);

// An open-topped square bin: a floor and four walls. Frame: origin on the floor below the bin's
// centre. Root body `name` is a mocap body. Generated: the expert drops the pieces at spots
// inside it and the success check tests them against its inner walls and rim.
struct BinGeometry {
  double inner_half_side_m = 0.065;
  double wall_thickness_m = 0.006;
  double height_m = 0.05;  // rim above the floor below the bin
  double floor_thickness_m = 0.006;

  double outer_half_side_m() const { return inner_half_side_m + wall_thickness_m; }
};

std::string bin_mjcf(const std::string& name, const BinGeometry& bin, const Rgba& colour);

}  // namespace seil::tasks
