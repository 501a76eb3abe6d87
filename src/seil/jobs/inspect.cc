#include "seil/jobs/inspect.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "seil/core/error.h"
#include "seil/core/output_dir.h"
#include "seil/data/demo_file.h"
#include "seil/data/json_file.h"
#include "seil/data/training_buffer.h"
#include "seil/eval/policy_fit.h"
#include "seil/imageio/png_writer.h"
#include "seil/sim/config_json.h"
#include "seil/train/checkpoint.h"
#include "seil/train/run_files.h"
#include "seil/viz/observation_picture.h"

namespace seil::jobs {

std::string describe_demo_file(const std::string& path) {
  const data::DemoFileHeader header = data::read_demo_header(path);
  std::string text = fmt::format("{}: {} bytes, format version {}\n", path, std::filesystem::file_size(path),
                                 header.env_args.value("format_version", 0));
  text += "checksum: CRC-32 of the whole file matches\n";  // the reader refuses files without one
  text += fmt::format("task {}, {} demonstrations, {} samples (steps)\n",
                      header.env_args.value("env_name", std::string("?")), header.num_demos, header.total_samples);
  const nlohmann::json& kwargs = header.env_args["env_kwargs"];
  if (kwargs.contains("simulation")) {
    try {
      for (const auto& c : kwargs.at("simulation").at("cameras")) {
        text += fmt::format(
            "camera {}: {} x {} px, fovy {:.2f} deg, at ({:.3f}, {:.3f}, {:.3f})\n", c.at("name").get<std::string>(),
            c.at("resolution").get<int>(), c.at("resolution").get<int>(), c.at("fovy_deg").get<double>(),
            c.at("eye_W").at(0).get<double>(), c.at("eye_W").at(1).get<double>(), c.at("eye_W").at(2).get<double>());
      }
    } catch (const nlohmann::json::exception& e) {
      throw Error(path + ": field 'env_args/env_kwargs/simulation/cameras' is damaged (" + e.what() + ")");
    }
  }
  const std::vector<Episode> demos = data::read_demos(path);
  for (std::size_t i = 0; i < demos.size(); ++i) {
    const Episode& e = demos[i];
    const Pose& p0 = e.observations.front().robot.pose;
    text +=
        fmt::format("demo_{}: {} steps, seed {}, {}, start ({:.3f}, {:.3f}, {:.3f}), {} cameras\n", i, e.num_steps(),
                    e.seed, e.success ? "success" : "failure", p0.x, p0.y, p0.z, e.observations.front().frames.size());
  }
  // Every step's observation, built as training builds it: a file that `seil train` would
  // refuse (a pose far from the scene, say) is refused here with the same message.
  data::BufferConfig observations;
  observations.transition_simulation = false;
  observations.rotation.enabled = false;
  try {
    const data::TrainingBuffer buffer(demos, observations, header.limits,
                                      sim::simulation_config_of_env_args(header.env_args, path).workspace);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  return text;
}

namespace {

nlohmann::json action_json(const NormalizedAction& a, const ActionLimits& limits) {
  const Action m = denormalize(a, limits);
  return {{"normalised", {a[0], a[1], a[2], a[3], a[4]}}, {"metric", {m.p_open, m.dx, m.dy, m.dz, m.dyaw}}};
}

nlohmann::json pose_json(const Pose& p) { return {p.x, p.y, p.z, p.yaw}; }

}  // namespace

nlohmann::json inspect_step(const InspectStepOptions& o) {
  const data::DemoFileHeader header = data::read_demo_header(o.data);
  if (o.episode < 0 || o.episode >= header.num_demos) {
    throw Error(o.data + ": --episode " + std::to_string(o.episode) + " is out of range: the file has " +
                std::to_string(header.num_demos) + " demos");
  }
  ActionLimits limits;
  const Episode episode = data::read_demo(o.data, o.episode, &limits);
  if (o.step < 0 || o.step >= static_cast<int>(episode.num_steps())) {
    throw Error(o.data + ": --step " + std::to_string(o.step) + " is out of range: demo " + std::to_string(o.episode) +
                " has " + std::to_string(episode.num_steps()) + " steps");
  }
  const OutDirLock lock = lock_out_dir(o.out, "seil inspect");
  data::BufferConfig config;
  config.seed = o.seed;
  data::write_json(o.out + "/config.json",
                   {{"command", "inspect"},
                    {"data", o.data},
                    {"episode", o.episode},
                    {"step", o.step},
                    {"seed", o.seed},
                    {"rotations", o.rotations},
                    {"observation_size_px", config.observation.size_px},
                    {"observation_extent_m", config.observation.extent_m},
                    {"ts", {{"n", config.ts.breadth_n}, {"m", config.ts.depth_m}, {"sigma", config.ts.sigma}}},
                    {"angles_per_sample", config.rotation.angles_per_sample}});
  // The workspace the file was recorded in, as the trainer builds its buffer (TS stays inside it).
  const data::TrainingBuffer buffer({episode}, config, limits,
                                    sim::simulation_config_of_env_args(header.env_args, o.data).workspace);

  const int scale = 3;
  const float max_depth = static_cast<float>(episode.observations[o.step].robot.pose.z + 0.02);
  nlohmann::json index = nlohmann::json::array();
  std::vector<RgbImage> samples_row, rotations_row;
  int k = 0;
  for (std::size_t i = 0; i < buffer.size(); ++i) {
    const data::TrainingSample& s = buffer.sample(i);
    if (s.step != o.step) continue;
    RgbImage picture = viz::observation_picture(s.image, scale, max_depth);
    viz::draw_action(&picture, s.action, s.image.holding > 0.5f);
    std::string name = s.origin == augment::SampleOrigin::kExpert
                           ? "observation.png"
                           : fmt::format("ts_{:02d}_{}.png", k++, augment::origin_name(s.origin));
    imageio::write_png(o.out + "/" + name, picture);
    samples_row.push_back(picture);
    index.push_back({{"file", name},
                     {"origin", augment::origin_name(s.origin)},
                     {"pose", pose_json(s.robot.pose)},
                     {"action", action_json(s.action, limits)}});
    if (s.origin != augment::SampleOrigin::kExpert) continue;
    // Rotated copies of the expert sample: a quarter turn (exact), then the sample's own angles.
    for (int r = 0; r < o.rotations; ++r) {
      data::TrainingSample turned;
      double theta = M_PI / 2;
      if (r == 0) {
        turned = s;
        turned.image = augment::rotate_image(s.image, theta);
        turned.action = augment::rotate_action(s.action, theta, config.rotation.out_of_box);
      } else {
        const int choice = std::min(r, buffer.choices() - 1);
        theta = buffer.angle(i, choice);
        turned = buffer.augmented(i, choice);
      }
      RgbImage rotated = viz::observation_picture(turned.image, scale, max_depth);
      viz::draw_action(&rotated, turned.action, turned.image.holding > 0.5f);
      name = fmt::format("rotated_{:02d}.png", r);
      imageio::write_png(o.out + "/" + name, rotated);
      rotations_row.push_back(rotated);
      index.push_back({{"file", name},
                       {"origin", "rotated expert"},
                       {"angle_rad", theta},
                       {"action", action_json(turned.action, limits)}});
    }
  }
  const RgbImage top = viz::picture_row(samples_row), bottom = viz::picture_row(rotations_row);
  RgbImage sheet = RgbImage::blank(std::max(top.width, bottom.width), top.height + bottom.height);
  std::fill(sheet.rgb.begin(), sheet.rgb.end(), 255);
  for (int r = 0; r < top.height; ++r) std::copy(top.pixel(r, 0), top.pixel(r, 0) + 3 * top.width, sheet.pixel(r, 0));
  for (int r = 0; r < bottom.height; ++r) {
    std::copy(bottom.pixel(r, 0), bottom.pixel(r, 0) + 3 * bottom.width, sheet.pixel(top.height + r, 0));
  }
  imageio::write_png(o.out + "/sheet.png", sheet);
  data::write_json(o.out + "/index.json", index);
  const nlohmann::json summary = {{"data", o.data},
                                  {"episode", o.episode},
                                  {"step", o.step},
                                  {"pictures", index.size() + 1},
                                  {"samples_of_step", samples_row.size()}};
  data::write_json(o.out + "/summary.json", summary);
  return summary;
}

nlohmann::json inspect_fit(const InspectFitOptions& o) {
  if (o.demos < 0) throw Error("--demos must be 0 (all) or positive, got " + std::to_string(o.demos));
  torch::set_num_threads(2);
  const train::LoadedCheckpoint checkpoint = train::load_checkpoint(o.checkpoint, torch::kCPU);
  const std::string data = o.data.empty() ? checkpoint.meta.data : o.data;
  if (data.empty()) throw Error(o.checkpoint + ": records no demonstration file; name one with --data FILE");
  std::vector<Episode> demos = data::read_demos(data);
  // A run's folder records how many of the file's demonstrations it trained on.
  int count = o.demos;
  std::string source = "--demos";
  const std::string run_config = (std::filesystem::path(o.checkpoint).parent_path() / "config.json").string();
  if (count == 0 && std::filesystem::exists(run_config)) {
    count = train::read_run_config(run_config).max_demos;
    source = run_config + "'s max_demos";
  }
  if (count < 0 || count > static_cast<int>(demos.size())) {
    throw Error(data + ": " + source + " " + std::to_string(count) + " but the file holds " +
                std::to_string(demos.size()) + " demonstrations");
  }
  if (count > 0) demos.resize(count);
  const ActionLimits limits = data::read_demo_header(data).limits;
  // The demonstrations' own steps, projected as the run saw them, without TS.
  data::BufferConfig buffer_config = checkpoint.meta.config.buffer;
  buffer_config.transition_simulation = false;
  const data::TrainingBuffer buffer(demos, buffer_config, limits);
  if (buffer.size() == 0) throw Error(data + ": the demonstrations have no steps");
  const eval::PolicyFit fit =
      eval::measure_policy_fit(*checkpoint.policy, buffer, torch::kCPU, checkpoint.meta.config.precision);
  nlohmann::json dims = nlohmann::json::array();
  for (int d = 0; d < 5; ++d) {
    const eval::DimensionFit& f = fit.dims[d];
    dims.push_back(
        {{"name", eval::action_dimension_names()[d]},
         {"mse", f.mse},
         {"label_variance", f.label_variance},
         {"explained", std::isnan(f.explained()) ? nlohmann::json(nullptr) : nlohmann::json(f.explained())}});
  }
  return {{"checkpoint", o.checkpoint},
          {"data", data},
          {"demos", static_cast<int>(demos.size())},
          {"step", checkpoint.meta.step},
          {"method", checkpoint.meta.config.method},
          {"samples", fit.samples},
          {"mse", fit.mse()},
          {"dims", dims}};
}

std::string describe_fit(const nlohmann::json& fit) {
  std::string text =
      fmt::format("{} ({}, step {}) on {} expert steps of {} demonstrations in {}:\n",
                  fit["checkpoint"].get<std::string>(), fit["method"].get<std::string>(), fit["step"].get<int>(),
                  fit["samples"].get<int>(), fit["demos"].get<int>(), fit["data"].get<std::string>());
  text += "dimension  mse      label variance  explained\n";
  for (const auto& d : fit["dims"]) {
    const std::string explained =
        d["explained"].is_null() ? "-" : std::to_string(d["explained"].get<double>()).substr(0, 6);
    text += fmt::format("{:<9}  {:.5f}  {:.5f}         {}\n", d["name"].get<std::string>(), d["mse"].get<double>(),
                        d["label_variance"].get<double>(), explained);
  }
  text += fmt::format("mean mse {:.5f} (normalised action units, unrotated, without TS)\n", fit["mse"].get<double>());
  return text;
}

}  // namespace seil::jobs
