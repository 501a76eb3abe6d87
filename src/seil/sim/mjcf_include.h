#pragma once
// MuJoCo's <include file="..."/>, expanded by seil: the element is replaced by the children of
// the included file's root <mujoco> element, as MuJoCo does. MuJoCo 2.2.2 expands includes
// only inside mj_loadXML, and writes a loaded model back as text only through mj_saveLastXML,
// which rounds every number to 6 digits; every demonstration file stores its scene's text, so
// seil expands the includes itself and compiles and stores the one self-contained text.
#include <map>
#include <string>

namespace seil::sim {

// MJCF files by the name an include gives them.
using MjcfFiles = std::map<std::string, std::string>;

// Adds `more` to `files`; throws seil::Error for a name both have.
void add_mjcf_files(MjcfFiles& files, const MjcfFiles& more);

// The text of files[file] with every include expanded (recursively; XML comments are left as
// they are, includes within them too). Throws seil::Error naming the file for an unknown file,
// a malformed include, an included file without a <mujoco> root, or an include cycle.
std::string expand_mjcf_includes(const std::string& file, const MjcfFiles& files);

}  // namespace seil::sim
