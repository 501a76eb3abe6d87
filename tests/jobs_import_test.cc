#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "error_of.h"
#include "seil/data/demo_file.h"
#include "seil/data/json_file.h"
#include "seil/data/training_buffer.h"
#include "seil/imageio/depth_png.h"
#include "seil/jobs/collect.h"
#include "seil/jobs/import.h"
#include "seil/obs/projection.h"
#include "seil/sensors/recording.h"
#include "seil/sensors/sensor_fusion.h"
#include "seil/sensors/sensor_model.h"
#include "seil/sensors/synthetic_scene.h"

namespace seil {
namespace {

namespace fs = std::filesystem;
using testing::error_of;

// A small recording as a robot would write it: two 64 x 48 cameras over a table with a cube, in a
// base frame offset from seil's world frame; episode_0000 succeeds in 3 steps, episode_0001 fails.
struct Fixture {
  std::string root, recording, cameras, workspace, out;
  sensors::CameraSet camera_set;
  sensors::WorkspaceCalibration w;
};

Fixture make_recording(const std::string& name) {
  Fixture f;
  f.root = (fs::path(SEIL_TEST_TMP) / "jobs_import" / name).string();
  fs::remove_all(f.root);
  fs::create_directories(f.root);
  f.recording = f.root + "/recording";
  f.cameras = f.root + "/cameras.json";
  f.workspace = f.root + "/workspace.json";
  f.out = f.root + "/out";
  const Eigen::Vector3d target_B(-0.527, -0.005, -0.075);
  f.camera_set.cameras = {sensors::look_at_camera("left", 64, 48, 60.0, {-0.527, 0.6, 0.6}, target_B),
                          sensors::look_at_camera("right", 64, 48, 60.0, {-0.527, -0.6, 0.6}, target_B)};
  f.w.crop = {{-0.727, -0.327}, {-0.205, 0.195}, {-0.09, 0.3}};
  f.w.table_height = -0.075;
  f.w.outliers.neighbours = 8;
  f.w.floor.spacing_m = 0.01;
  data::write_json(f.cameras, f.camera_set);
  data::write_json(f.workspace, f.w);

  const sensors::SensorFusion fusion(f.camera_set, f.w);
  sensors::SyntheticScene scene;
  scene.boxes = {Eigen::AlignedBox3d(Eigen::Vector3d(0.42, 0.02, 0.0), Eigen::Vector3d(0.48, 0.08, 0.05))};
  sensors::write_recording_info(f.recording, sensors::RecordingInfo{"block_in_bowl"});
  for (int e = 0; e < 2; ++e) {
    sensors::RecordedEpisode episode;
    episode.success = e == 0;
    std::vector<std::vector<DepthImage>> depth;
    for (int t = 0; t <= 3; ++t) {
      // Descending from 0.2 m above the table (base frame: z = 0.125).
      episode.states_B.push_back(RobotState{Pose{-0.527, -0.005 + 0.01 * t, 0.125 - 0.02 * t, 0.1}, 1.0, false});
      if (t < 3) episode.actions.push_back(Action{1.0, 0.0, 0.01, -0.02, 0.0});
      depth.emplace_back();
      for (int c = 0; c < 2; ++c) depth.back().push_back(sensors::render_depth(scene, fusion.deprojector(c)));
    }
    char dir[32];
    std::snprintf(dir, sizeof(dir), "/episode_%04d", e);
    sensors::write_recorded_episode(f.recording + dir, episode, {"left", "right"}, depth);
  }
  return f;
}

jobs::ImportOptions options_of(const Fixture& f) {
  return jobs::ImportOptions{f.recording, f.cameras, f.workspace, f.out};
}

TEST(Import, FusesARecordingIntoTheDemonstrationFile) {
  const Fixture f = make_recording("good");
  const jobs::ImportSummary summary = jobs::run_import(options_of(f));
  EXPECT_EQ(summary.task, "block_in_bowl");
  EXPECT_EQ(summary.episodes, 1);
  EXPECT_EQ(summary.recorded, 2);
  EXPECT_EQ(summary.failures, 1);
  EXPECT_EQ(summary.steps, 3);
  EXPECT_GT(summary.points_per_cloud, 500.0);
  EXPECT_TRUE(fs::exists(f.out + "/config.json"));
  EXPECT_EQ(data::read_json_file(f.out + "/summary.json", "summary")["episodes"], 1);

  const std::string file = f.out + "/demos.h5";
  const data::DemoFileHeader header = data::read_demo_header(file);
  EXPECT_EQ(header.env_args["env_name"], "block_in_bowl");
  EXPECT_EQ(header.env_args["format_version"], data::kDemoFormatVersionClouds);
  const Episode e = data::read_demo(file, 0);
  ASSERT_EQ(e.observations.size(), 4u);
  EXPECT_TRUE(e.success);
  EXPECT_EQ(e.actions[1].dz, -0.02);
  // Poses in seil's world frame: the base frame's crop centre is (0.45, 0), its table z = 0.
  EXPECT_NEAR(e.observations[0].robot.pose.x, 0.45, 1e-12);
  EXPECT_NEAR(e.observations[2].robot.pose.y, 0.02, 1e-12);
  EXPECT_NEAR(e.observations[3].robot.pose.z, 0.14, 1e-12);
  for (const Observation& obs : e.observations) {
    EXPECT_TRUE(obs.frames.empty());
    ASSERT_GT(obs.cloud.size(), 500u);
    // The cube's top (z = 0.05) and the table (z = 0) are there, the floor 2 cm below.
    std::size_t top = 0, table = 0, floor = 0;
    for (const auto& p : obs.cloud.p_W) {
      top += std::abs(p.z() - 0.05f) < 1e-3f;
      table += std::abs(p.z()) < 1e-3f;
      floor += p.z() == -0.02f;
    }
    EXPECT_GT(top, 4u);
    EXPECT_GT(table, 200u);
    EXPECT_GT(floor, 1000u);
  }
  // Transition Simulation and the buffer take the imported file as they take a collected one.
  const data::TrainingBuffer buffer(data::read_demos(file), data::BufferConfig{}, header.limits);
  EXPECT_GT(buffer.counts().simulated, 0);
  EXPECT_EQ(buffer.counts().expert, 3);
}

void expect_import_error(const Fixture& f, const std::string& message) {
  const std::string got = error_of([&] { jobs::run_import(options_of(f)); });
  EXPECT_EQ(got, message);
  EXPECT_FALSE(fs::exists(f.out + "/demos.h5"));
}

TEST(Import, AMissingPngNamesTheFileAndStep) {
  const Fixture f = make_recording("missing_png");
  const std::string png = f.recording + "/episode_0000/right/000002.png";
  fs::remove(png);
  expect_import_error(f, png + ": missing: step 2 has no depth image from camera right");
}

TEST(Import, AnImageOfTheWrongSizeNamesTheFileAndStep) {
  const Fixture f = make_recording("wrong_size");
  const std::string png = f.recording + "/episode_0000/left/000001.png";
  imageio::write_depth_png(png, DepthImage{32, 24, std::vector<std::uint16_t>(32 * 24, 500)});
  expect_import_error(f, png + ": step 1: a 32x24 image, but " + f.cameras + " gives camera left 64x48");
}

TEST(Import, ANanPoseNamesTheFileStepAndField) {
  const Fixture f = make_recording("nan_pose");
  const std::string steps = f.recording + "/episode_0000/steps.jsonl";
  std::ifstream in(steps);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const std::size_t second = text.find('\n') + 1;
  const std::size_t pose = text.find("\"pose\":[", second) + 8;
  text.replace(pose, text.find(',', pose) - pose, "null");  // Python's json writes NaN; nlohmann writes null
  std::ofstream(steps) << text;
  expect_import_error(f, steps + ": step 1: field 'pose/0': expected a finite number, got null");
}

TEST(Import, BadCalibrationIsRefusedBeforeTheOutputFolder) {
  const Fixture f = make_recording("bad_calibration");
  nlohmann::json j = f.camera_set;
  j["cameras"][1]["fx"] = -1.0;
  data::write_json(f.cameras, j);
  expect_import_error(f, f.cameras + ": field 'cameras/1/fx': must be positive, got -1.000000");
  EXPECT_FALSE(fs::exists(f.out));
}

// A one-episode Block in Bowl collection into ROOT/collected, recorded into ROOT/recording through
// the sensor model ROOT/sensor_model.json (off), ROOT made empty first.
jobs::CollectOptions recorded_collection(const std::string& name) {
  const std::string root = (fs::path(SEIL_TEST_TMP) / "jobs_import" / name).string();
  fs::remove_all(root);
  fs::create_directories(root);
  data::write_json(root + "/sensor_model.json", sensors::SensorModel::off());
  jobs::CollectOptions collect;
  collect.task = "block_in_bowl";
  collect.episodes = 1;
  collect.workers = 1;
  collect.out = root + "/collected";
  collect.record = root + "/recording";
  collect.sensor_model = root + "/sensor_model.json";
  return collect;
}

// The simulator as a robot: `collect --record` with the sensor model off, imported through the real
// cameras' pipeline, gives the collected episodes with clouds that project as the simulator's do.
TEST(Import, ASimulatedRecordingImportsAsTheCollectedEpisodes) {
  jobs::CollectOptions collect = recorded_collection("simulated");
  const std::string root = fs::path(collect.out).parent_path().string();
  collect.seed = 4;
  collect.camera_resolution = 128;
  jobs::run_collect(collect);
  for (const char* file : {"recording.json", "cameras.json", "workspace.json", "sensor_model.json"}) {
    EXPECT_TRUE(fs::exists(collect.record + "/" + file)) << file;
  }
  EXPECT_FALSE(fs::exists(collect.record + ".partial"));
  const jobs::ImportSummary summary = jobs::run_import(
      {collect.record, collect.record + "/cameras.json", collect.record + "/workspace.json", root + "/imported"});
  EXPECT_EQ(summary.episodes, 1);

  const Episode sim = data::read_demo(collect.out + "/demos.h5", 0);
  const Episode real = data::read_demo(root + "/imported/demos.h5", 0);
  ASSERT_EQ(real.actions.size(), sim.actions.size());
  for (std::size_t t = 0; t < sim.observations.size(); ++t) {
    const RobotState &a = sim.observations[t].robot, &b = real.observations[t].robot;
    EXPECT_NEAR(b.pose.x, a.pose.x, 1e-12);  // the base frame is the world frame
    EXPECT_NEAR(b.pose.yaw, a.pose.yaw, 1e-12);
    EXPECT_EQ(b.holding, a.holding);
    if (t < sim.actions.size()) {
      EXPECT_EQ(real.actions[t].dx, sim.actions[t].dx);
    }
  }
  // Millimetre depth units, the outlier filter and the robot removed by geometry instead of by
  // segmentation: the images agree to a few millimetres almost everywhere.
  for (std::size_t t : {std::size_t{0}, sim.observations.size() / 2, sim.observations.size() - 1}) {
    const RobotState& robot = sim.observations[t].robot;
    const ObservationImage a = obs::project(state_cloud(sim.observations[t], FusionOptions{}), robot);
    const ObservationImage b = obs::project(real.observations[t].cloud, robot);
    std::size_t close = 0;
    for (std::size_t i = 0; i < a.depth_m.size(); ++i) close += std::abs(a.depth_m[i] - b.depth_m[i]) < 0.003f;
    EXPECT_GT(close, a.depth_m.size() * 97 / 100) << "step " << t;
  }
}

// A sensor model only describes a recording: asked for without one, collect refuses before
// writing anything, as teleop does.
TEST(Import, ASensorModelWithoutARecordingIsRefusedBeforeAnyOutput) {
  jobs::CollectOptions collect = recorded_collection("model_alone");
  collect.record.clear();
  EXPECT_EQ(error_of([&] { jobs::run_collect(collect); }),
            "--sensor-model " + collect.sensor_model + " needs --record");
  EXPECT_FALSE(fs::exists(collect.out));
}

}  // namespace
}  // namespace seil
