#include "seil/tasks/objects.h"

#include <Eigen/Geometry>
#include <cmath>

#include "seil/core/error.h"
#include "seil/sim/mjcf_scene.h"

namespace seil::tasks {
namespace {

std::string rgba_attr(const Rgba& c) { return sim::mjcf_numbers({c.r, c.g, c.b, c.a}); }

std::string quat_attr(const Eigen::Quaterniond& q) { return sim::mjcf_numbers({q.w(), q.x(), q.y(), q.z()}); }

std::string vec_attr(const Eigen::Vector3d& v) { return sim::mjcf_numbers({v.x(), v.y(), v.z()}); }

// `extra` carries further attributes (mass, contact bits), each with a leading space.
std::string box_geom(const Eigen::Vector3d& half, const Eigen::Vector3d& centre, const std::string& rgba,
                     const std::string& extra = "") {
  return "      <geom type=\"box\" size=\"" + vec_attr(half) + "\" pos=\"" + vec_attr(centre) + "\" rgba=\"" + rgba +
         "\"" + extra + "/>\n";
}

std::string cylinder_geom(double radius, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                          const std::string& rgba, const std::string& extra = "") {
  return "      <geom type=\"cylinder\" size=\"" + sim::mjcf_numbers({radius}) + "\" fromto=\"" + vec_attr(from) + " " +
         vec_attr(to) + "\" rgba=\"" + rgba + "\"" + extra + "/>\n";
}

std::string mass_attr(double kg) { return " mass=\"" + sim::mjcf_numbers({kg}) + "\""; }

// Contacts with a fixture (a body nothing can push away) stiffen with depth: soft as MuJoCo's
// default at rest (solimp 0.9), near rigid 5 mm in (0.999). With default contacts the gripper's
// weld to its target (solref 0.01) wins against a fixed wall, and a gripper commanded into it
// step after step sinks a little further each time and passes through. A stiff contact at rest
// (tiny resting penetration) is no cure: MuJoCo 2.2.2's box-box collider then now and again
// adds a phantom contact as deep as a box is long and launches a shoe resting on the rack
// (mujoco issue 3476). solmix makes these settings, not the other geom's, govern the contact.
const char* const kFixtureContact = " solref=\"0.02 1\" solimp=\"0.9 0.999 0.005\" solmix=\"1000\"";

}  // namespace

double cube_half_side(const sim::Simulation& sim, int i) {
  const mjModel* m = sim.model();
  const int body = sim.object_body(i);
  const int geom = m->body_geomadr[body];
  const mjtNum* size = m->geom_size + 3 * geom;
  if (m->body_geomnum[body] != 1 || m->geom_type[geom] != mjGEOM_BOX || size[0] != size[1] || size[1] != size[2]) {
    throw Error(std::string("scene: object ") + mj_id2name(m, mjOBJ_BODY, body) + " is not a cube");
  }
  return size[2];
}

std::string bowl_mjcf(const std::string& name, const BowlGeometry& bowl, const Rgba& colour) {
  const std::string rgba = rgba_attr(colour);
  const double base_half = 0.045;
  const double t = bowl.base_thickness_m;
  std::string xml = "    <body name=\"" + name + "\">\n      <freejoint/>\n";
  for (int k = 0; k < 2; ++k) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(k * M_PI / 4, Eigen::Vector3d::UnitZ()));
    xml += "      <geom type=\"box\" size=\"" + sim::mjcf_numbers({base_half, base_half, t / 2}) + "\" pos=\"0 0 " +
           sim::mjcf_numbers({t / 2}) + "\" quat=\"" + quat_attr(q) + "\" mass=\"0.08\" rgba=\"" + rgba + "\"/>\n";
  }
  // Wall mid-surface from the base's top to the rim, leaning out by wall_tilt_rad.
  const double half_thick = bowl.wall_thickness_m / 2;
  const double rise = bowl.height_m - t;
  const double r_top = bowl.outer_radius_m - half_thick / std::cos(bowl.wall_tilt_rad);
  const double r_bottom = r_top - rise * std::tan(bowl.wall_tilt_rad);
  const double r_centre = 0.5 * (r_top + r_bottom);
  const double z_centre = t + 0.5 * rise;
  const double half_length = 0.5 * rise / std::cos(bowl.wall_tilt_rad);
  // Tangential half width: wide enough to close the gaps between segments at the rim.
  const double half_width = r_top * std::tan(M_PI / bowl.wall_segments) + 0.001;
  for (int k = 0; k < bowl.wall_segments; ++k) {
    const double phi = 2 * M_PI * k / bowl.wall_segments;
    const Eigen::Quaterniond q = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(bowl.wall_tilt_rad, Eigen::Vector3d::UnitY());
    xml += "      <geom type=\"box\" size=\"" + sim::mjcf_numbers({half_thick, half_width, half_length}) + "\" pos=\"" +
           sim::mjcf_numbers({r_centre * std::cos(phi), r_centre * std::sin(phi), z_centre}) + "\" quat=\"" +
           quat_attr(q) + "\" mass=\"0.01\" rgba=\"" + rgba + "\"/>\n";
  }
  xml += "    </body>\n";
  return xml;
}

std::string cabinet_mjcf(const std::string& name, const CabinetGeometry& c, const Rgba& shell_colour,
                         const Rgba& drawer_colour, const Rgba& handle_colour) {
  using V = Eigen::Vector3d;
  const double t = c.wall_thickness_m;
  const double zc = c.drawer_centre_z_m;
  // The shell's inner faces, one clearance away from the drawer.
  const double in_y = c.drawer_width_m / 2 + c.clearance_m;
  const double in_bottom = zc - c.drawer_height_m / 2 - c.clearance_m;
  const double in_top = zc + c.drawer_height_m / 2 + c.clearance_m;
  const double in_back = -c.drawer_depth_m / 2 - c.clearance_m;
  const double front = c.drawer_depth_m / 2 - c.face_overhang_m;
  const double run = front - in_back;  // length of the side, top and bottom walls
  const double run_x = 0.5 * (front + in_back);
  // Shell and drawer share contype 2 / conaffinity 1: neither collides with the other, both
  // with everything else (default 1 / 1). The shell is welded to the world (a mocap body),
  // so MuJoCo's parent filter would not separate them.
  const std::string bits = std::string(" contype=\"2\" conaffinity=\"1\"") + kFixtureContact;
  const std::string shell = rgba_attr(shell_colour);
  std::string xml = "    <body name=\"" + name + "\" mocap=\"true\">\n";
  for (double side : {-1.0, 1.0}) {
    xml += box_geom(V(run / 2, t / 2, (in_top - in_bottom) / 2), V(run_x, side * (in_y + t / 2), zc), shell, bits);
  }
  for (double z : {in_bottom - t / 2, in_top + t / 2}) {
    xml += box_geom(V(run / 2, in_y + t, t / 2), V(run_x, 0, z), shell, bits);
  }
  xml += box_geom(V(t / 2, in_y + t, (in_top + t) / 2), V(in_back - t / 2, 0, (in_top + t) / 2), shell, bits);

  const std::string drawer = rgba_attr(drawer_colour);
  const std::string handle = rgba_attr(handle_colour);
  const double hd = c.drawer_depth_m / 2, hw = c.drawer_width_m / 2, hh = c.drawer_height_m / 2;
  const std::string m = mass_attr(c.drawer_mass_kg / 8) + bits;  // eight geoms share the mass
  xml += "      <body name=\"" + name + "_drawer\">\n";
  xml += "        <joint name=\"" + cabinet_slide_joint(name) + "\" type=\"slide\" axis=\"1 0 0\" range=\"" +
         sim::mjcf_numbers({0, c.max_opening_m}) + "\" damping=\"" + sim::mjcf_numbers({c.damping_Ns_per_m}) +
         "\" frictionloss=\"" + sim::mjcf_numbers({c.frictionloss_N}) + "\" armature=\"0.01\"/>\n";
  xml += box_geom(V(hd, hw, t / 2), V(0, 0, zc - hh + t / 2), drawer, m);
  for (double side : {-1.0, 1.0}) xml += box_geom(V(hd, t / 2, hh), V(0, side * (hw - t / 2), zc), drawer, m);
  xml += box_geom(V(t / 2, hw - t, hh), V(-c.face_x(), 0, zc), drawer, m);
  xml += box_geom(V(t / 2, hw, hh), V(c.face_x(), 0, zc), drawer, m);
  // The handle: a bar across the face, held out by two side bars.
  const double hx = c.handle_x();
  xml += cylinder_geom(c.handle_diameter_m / 2, V(hx, -c.handle_length_m / 2, zc), V(hx, c.handle_length_m / 2, zc),
                       handle, m);
  for (double side : {-1.0, 1.0}) {
    const double y = side * c.sidebar_spacing_m / 2;
    xml += cylinder_geom(c.sidebar_diameter_m / 2, V(c.face_x() + t / 2, y, zc), V(hx, y, zc), handle, m);
  }
  xml += "      </body>\n";
  xml += "    </body>\n";
  return xml;
}

std::string shoe_rack_mjcf(const std::string& name, const ShoeRackGeometry& rack, const Rgba& colour) {
  using V = Eigen::Vector3d;
  const std::string rgba = rgba_attr(colour);
  const double leg_height = rack.height_m - rack.board_thickness_m;
  std::string xml = "    <body name=\"" + name + "\" mocap=\"true\">\n";
  xml += box_geom(V(rack.depth_m / 2, rack.width_m / 2, rack.board_thickness_m / 2),
                  V(0, 0, rack.height_m - rack.board_thickness_m / 2), rgba, kFixtureContact);
  const double lx = rack.depth_m / 2 - rack.leg_side_m / 2, ly = rack.width_m / 2 - rack.leg_side_m / 2;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      xml += box_geom(V(rack.leg_side_m / 2, rack.leg_side_m / 2, leg_height / 2), V(sx * lx, sy * ly, leg_height / 2),
                      rgba, kFixtureContact);
    }
  }
  xml += "    </body>\n";
  return xml;
}

std::string bin_mjcf(const std::string& name, const BinGeometry& bin, const Rgba& colour) {
  using V = Eigen::Vector3d;
  const std::string rgba = rgba_attr(colour);
  const double outer = bin.outer_half_side_m(), wall_centre = bin.inner_half_side_m + bin.wall_thickness_m / 2;
  std::string xml = "    <body name=\"" + name + "\" mocap=\"true\">\n";
  xml +=
      box_geom(V(outer, outer, bin.floor_thickness_m / 2), V(0, 0, bin.floor_thickness_m / 2), rgba, kFixtureContact);
  // Two walls span the whole side, the other two fit between them.
  for (double s : {-1.0, 1.0}) {
    xml += box_geom(V(bin.wall_thickness_m / 2, outer, bin.height_m / 2), V(s * wall_centre, 0, bin.height_m / 2), rgba,
                    kFixtureContact);
    xml += box_geom(V(bin.inner_half_side_m, bin.wall_thickness_m / 2, bin.height_m / 2),
                    V(0, s * wall_centre, bin.height_m / 2), rgba, kFixtureContact);
  }
  xml += "    </body>\n";
  return xml;
}

}  // namespace seil::tasks
