#include "inspect_command.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "seil/data/demo_file.h"

namespace seil::app {

std::string describe_demo_file(const std::string& path) {
  const DemoFileHeader header = read_demo_header(path);
  std::string text;
  char line[256];
  auto add = [&text, &line] { text += line; };
  std::snprintf(line, sizeof(line), "%s: %lld bytes, format version %d\n", path.c_str(),
                static_cast<long long>(std::filesystem::file_size(path)),
                header.env_args.value("format_version", 0));
  add();
  std::snprintf(line, sizeof(line), "task %s, %d demonstrations, %ld samples (steps)\n",
                header.env_args.value("env_name", std::string("?")).c_str(), header.num_demos, header.total_samples);
  add();
  const nlohmann::json& kwargs = header.env_args["env_kwargs"];
  if (kwargs.contains("simulation")) {
    for (const auto& c : kwargs["simulation"]["cameras"]) {
      std::snprintf(line, sizeof(line), "camera %s: %d x %d px, fovy %.2f deg, at (%.3f, %.3f, %.3f)\n",
                    c["name"].get<std::string>().c_str(), c["resolution"].get<int>(), c["resolution"].get<int>(),
                    c["fovy_deg"].get<double>(), c["eye_W"][0].get<double>(), c["eye_W"][1].get<double>(),
                    c["eye_W"][2].get<double>());
      add();
    }
  }
  for (int i = 0; i < header.num_demos; ++i) {
    const Episode e = read_demo(path, i);
    const Pose& p0 = e.observations.front().robot.pose;
    std::snprintf(line, sizeof(line), "demo_%d: %zu steps, seed %llu, %s, start (%.3f, %.3f, %.3f), %zu cameras\n", i,
                  e.num_steps(), static_cast<unsigned long long>(e.seed), e.success ? "success" : "failure", p0.x,
                  p0.y, p0.z, e.observations.front().frames.size());
    add();
  }
  return text;
}

void add_inspect_command(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("inspect", "print a summary of a demonstration file");
  cmd->add_option("file", *file, "demonstration file (demos.h5)")->required();
  cmd->callback([file] { std::cout << describe_demo_file(*file); });
}

}  // namespace seil::app
