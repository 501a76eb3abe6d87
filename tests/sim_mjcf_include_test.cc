#include <gtest/gtest.h>

#include "error_of.h"
#include "seil/core/error.h"
#include "seil/sim/mjcf_include.h"

namespace seil {
namespace {

using testing::error_of;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(MjcfIncludes, AnIncludeStandsForTheChildrenOfTheIncludedRoot) {
  const sim::MjcfFiles files = {
      {"top.xml", "<mujoco model=\"m\">\n  <include file=\"part.xml\"/>\n  <worldbody/>\n</mujoco>\n"},
      {"part.xml", "<!-- a part -->\n<mujoco model=\"ignored\">\n  <option timestep=\"0.001\"/>\n</mujoco>\n"},
  };
  EXPECT_EQ(sim::expand_mjcf_includes("top.xml", files),
            "<mujoco model=\"m\">\n  <option timestep=\"0.001\"/>\n  <worldbody/>\n</mujoco>\n");
}

TEST(MjcfIncludes, IncludesWithinCommentsStay) {
  const sim::MjcfFiles files = {{"top.xml", "<mujoco><!-- <include file=\"nowhere.xml\"/> --></mujoco>"}};
  EXPECT_EQ(sim::expand_mjcf_includes("top.xml", files), files.at("top.xml"));
}

TEST(MjcfIncludes, AMissingFileIsAnErrorNamingItAndTheIncludingFile) {
  const sim::MjcfFiles files = {{"top.xml", "<mujoco>\n  <include file=\"nowhere.xml\"/>\n</mujoco>\n"}};
  const std::string message = error_of([&] { sim::expand_mjcf_includes("top.xml", files); });
  EXPECT_TRUE(contains(message, "'top.xml' includes 'nowhere.xml', which is not a scene file")) << message;
  EXPECT_TRUE(
      contains(error_of([&] { sim::expand_mjcf_includes("absent.xml", files); }), "no scene file 'absent.xml'"));
}

TEST(MjcfIncludes, AMalformedIncludeIsAnErrorNamingTheFile) {
  for (const std::string include : {"<include name=\"a.xml\"/>", "<include file=\"a.xml\">", "<include/>"}) {
    const sim::MjcfFiles files = {{"top.xml", "<mujoco>\n  " + include + "\n</mujoco>\n"}, {"a.xml", "<mujoco/>"}};
    const std::string message = error_of([&] { sim::expand_mjcf_includes("top.xml", files); });
    EXPECT_TRUE(contains(message, "malformed " + include + " in 'top.xml'")) << message;
  }
}

TEST(MjcfIncludes, AnIncludedFileWithoutAMujocoRootIsAnErrorNamingIt) {
  const sim::MjcfFiles files = {{"top.xml", "<mujoco><include file=\"a.xml\"/></mujoco>"}, {"a.xml", "<worldbody/>"}};
  EXPECT_TRUE(contains(error_of([&] { sim::expand_mjcf_includes("top.xml", files); }), "'a.xml' has no <mujoco> root"));
}

TEST(MjcfIncludes, ACycleIsAnError) {
  const sim::MjcfFiles files = {{"a.xml", "<mujoco><include file=\"b.xml\"/></mujoco>"},
                                {"b.xml", "<mujoco><include file=\"a.xml\"/></mujoco>"}};
  EXPECT_TRUE(contains(error_of([&] { sim::expand_mjcf_includes("a.xml", files); }), "'a.xml' includes itself"));
}

}  // namespace
}  // namespace seil
