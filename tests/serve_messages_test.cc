#include <gtest/gtest.h>

#include "seil/serve/messages.h"
#include "serve_test_support.h"

namespace seil::serve {
namespace {

std::string error_of(const std::string& bytes, const DecodeLimits& limits = {}) {
  try {
    decode_message(bytes.data(), bytes.size(), limits);
  } catch (const MessageError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ServeMessages, RequestsRoundTripExactly) {
  Request r = test::cloud_request();
  r.robot = RobotState{Pose{0.41, -0.02, 0.07, -1.1}, 0.25, true};
  const std::string bytes = encode_request(r);
  const Message m = decode_message(bytes.data(), bytes.size());
  ASSERT_FALSE(m.is_control);
  EXPECT_EQ(m.request.robot.pose.yaw, -1.1);
  EXPECT_EQ(m.request.robot.opening, 0.25);
  EXPECT_TRUE(m.request.robot.holding);
  ASSERT_EQ(m.request.cloud.size(), r.cloud.size());
  for (std::size_t i = 0; i < r.cloud.size(); ++i) EXPECT_EQ(m.request.cloud.p_W[i], r.cloud.p_W[i]);

  Request d;
  DepthImage image;
  image.width = 3;
  image.height = 2;
  image.units = {0, 1, 2, 65535, 4, 5};
  d.depth.emplace_back("front", image);
  const std::string depth = encode_request(d);
  const Message back = decode_message(depth.data(), depth.size());
  ASSERT_EQ(back.request.depth.size(), 1u);
  EXPECT_EQ(back.request.depth[0].first, "front");
  EXPECT_EQ(back.request.depth[0].second.units, image.units);
  EXPECT_EQ(back.request.depth[0].second.width, 3);

  const std::string start = encode_control({"episode_start", true, 42});
  const Message c = decode_message(start.data(), start.size());
  EXPECT_TRUE(c.is_control);
  EXPECT_EQ(c.control.seed, 42u);

  Reply reply;
  reply.action = Action{0.5, 0.01, -0.02, 0.003, 0.1};
  reply.normalized = {0.0f, 0.5f, -1.0f, 0.15f, 0.25f};
  reply.timing.policy_ms = 2.5;
  const std::string out = encode_reply(reply);
  const Reply got = decode_reply(out.data(), out.size());
  EXPECT_EQ(got.action.dy, -0.02);
  EXPECT_EQ(got.normalized[2], -1.0f);
  EXPECT_EQ(got.timing.policy_ms, 2.5);
}

// openpi's msgpack_numpy writes the array keys as byte strings and float32 scalars as numpy
// generics; both are taken.
TEST(ServeMessages, TakesNumpyGenericsByteKeysAndPlainLists) {
  const Request r = test::cloud_request();
  msgpack::sbuffer buffer;
  test::Packer p(buffer);
  p.pack_map(4);
  p.pack(std::string("pose"));
  p.pack(std::vector<double>{0.1, 0.2, 0.3, 0.4});
  p.pack(std::string("opening"));
  p.pack_map(3);
  p.pack_bin(13);
  p.pack_bin_body("__npgeneric__", 13);
  p.pack(true);
  p.pack_bin(4);
  p.pack_bin_body("data", 4);
  p.pack(0.75f);
  p.pack_bin(5);
  p.pack_bin_body("dtype", 5);
  p.pack(std::string("<f4"));
  p.pack(std::string("holding"));
  p.pack(false);
  p.pack(std::string("cloud"));
  test::request_fields(r)[3].second(p);
  const Message m = decode_message(buffer.data(), buffer.size());
  EXPECT_EQ(m.request.robot.pose.z, 0.3);
  EXPECT_EQ(m.request.robot.opening, 0.75);
}

TEST(ServeMessages, BadMessagesNameTheirField) {
  const Request r = test::cloud_request();
  auto fields = test::request_fields(r);
  EXPECT_EQ(error_of(""), "request: not msgpack: the message ends inside a value");
  EXPECT_EQ(error_of("\x91\x01"), "request: expected a map, got an array");
  fields.emplace_back("pose", fields[0].second);
  EXPECT_EQ(error_of(test::pack_fields(fields)), "field 'pose': given twice");
  fields.pop_back();
  fields.erase(fields.begin());
  EXPECT_EQ(error_of(test::pack_fields(fields)), "field 'pose': missing");
  DecodeLimits small;
  small.max_points = 10;
  EXPECT_EQ(error_of(encode_request(r), small),
            "field 'cloud': " + std::to_string(r.cloud.size()) + " points, above the limit of 10");
  // encode_request sends the depth only: add the cloud by hand.
  auto depth_and_cloud = test::request_fields(r);
  depth_and_cloud.emplace_back("depth", [](test::Packer& p) {
    const std::uint16_t v = 7;
    p.pack_map(1);
    p.pack(std::string("front"));
    test::pack_ndarray(p, &v, 2, "<u2", {1, 1});
  });
  EXPECT_EQ(error_of(test::pack_fields(depth_and_cloud)), "field 'depth': given with 'cloud': send one of them");
  auto bad_image = test::request_fields(r);
  bad_image[3] = {"depth", [](test::Packer& p) {
                    const float v[2] = {1, 2};
                    p.pack_map(1);
                    p.pack(std::string("front"));
                    test::pack_ndarray(p, v, 8, "<f4", {1, 2});
                  }};
  EXPECT_EQ(error_of(test::pack_fields(bad_image)),
            "field 'depth/front/dtype': expected '<u2' (16-bit depth), got '<f4'");
  // A client's key or string of any length is named by its first 80 characters.
  auto long_key = test::request_fields(r);
  long_key.emplace_back(std::string(100000, 'z'), [](test::Packer& p) { p.pack(1); });
  EXPECT_EQ(
      error_of(test::pack_fields(long_key)),
      "field '" + std::string(80, 'z') +
          "... (100000 characters in all)': unknown key (a request has pose, opening, holding and one of cloud or "
          "depth)");
  const std::string ctrl = encode_control({"episode_restart", false, 0});
  EXPECT_EQ(error_of(ctrl), "field '__ctrl__': expected 'episode_start' or 'episode_end', got 'episode_restart'");
  // A header claiming four billion entries is refused before anything is allocated for them.
  EXPECT_NE(error_of(std::string("\xdd\xff\xff\xff\xff", 5)).find("request:"), std::string::npos);
}

}  // namespace
}  // namespace seil::serve
