#include "seil/tasks/objects.h"

#include <Eigen/Geometry>
#include <cmath>

#include "seil/sim/mjcf_scene.h"

namespace seil {
namespace {

std::string rgba_attr(const Rgba& c) { return mjcf_numbers({c.r, c.g, c.b, c.a}); }

std::string quat_attr(const Eigen::Quaterniond& q) { return mjcf_numbers({q.w(), q.x(), q.y(), q.z()}); }

}  // namespace

std::string cube_mjcf(const std::string& name, double side_m, const Rgba& colour, double mass_kg) {
  const double h = side_m / 2;
  return "    <body name=\"" + name + "\" pos=\"0 0 " + mjcf_numbers({h}) + "\">\n" + "      <freejoint/>\n" +
         "      <geom type=\"box\" size=\"" + mjcf_numbers({h, h, h}) + "\" mass=\"" + mjcf_numbers({mass_kg}) +
         "\" rgba=\"" + rgba_attr(colour) + "\"/>\n" + "    </body>\n";
}

std::string bowl_mjcf(const std::string& name, const BowlGeometry& bowl, const Rgba& colour) {
  const std::string rgba = rgba_attr(colour);
  const double base_half = 0.045;
  const double t = bowl.base_thickness_m;
  std::string xml = "    <body name=\"" + name + "\">\n      <freejoint/>\n";
  for (int k = 0; k < 2; ++k) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(k * M_PI / 4, Eigen::Vector3d::UnitZ()));
    xml += "      <geom type=\"box\" size=\"" + mjcf_numbers({base_half, base_half, t / 2}) + "\" pos=\"0 0 " +
           mjcf_numbers({t / 2}) + "\" quat=\"" + quat_attr(q) + "\" mass=\"0.08\" rgba=\"" + rgba + "\"/>\n";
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
    xml += "      <geom type=\"box\" size=\"" + mjcf_numbers({half_thick, half_width, half_length}) + "\" pos=\"" +
           mjcf_numbers({r_centre * std::cos(phi), r_centre * std::sin(phi), z_centre}) + "\" quat=\"" +
           quat_attr(q) + "\" mass=\"0.01\" rgba=\"" + rgba + "\"/>\n";
  }
  xml += "    </body>\n";
  return xml;
}

}  // namespace seil
