#include "seil/experiment/slurm_backend.h"

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "seil/core/error.h"
#include "seil/data/json_file.h"

namespace seil::experiment {
namespace {

namespace fs = std::filesystem;

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

struct Captured {
  int status = -1;
  std::string output;
};

// Runs `argv` (a Slurm client) and returns its exit status and everything it printed.
Captured capture(const std::vector<std::string>& argv) {
  std::string line;
  for (const std::string& a : argv) line += (line.empty() ? "" : " ") + quoted(a);
  FILE* pipe = ::popen((line + " 2>&1").c_str(), "r");
  if (pipe == nullptr) throw Error("cannot run " + argv.front());
  Captured c;
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) c.output.append(buffer, n);
  const int status = ::pclose(pipe);
  c.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return c;
}

std::vector<std::string> words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::string first_line(std::string text) {
  text = text.substr(0, text.find('\n'));
  return text;
}

// The next free DIR/slurm/submission_N.
std::string new_submission_folder(const std::string& experiment_dir) {
  for (int n = 1;; ++n) {
    const std::string folder = experiment_dir + "/slurm/submission_" + std::to_string(n);
    if (!fs::exists(folder)) {
      fs::create_directories(folder);
      return folder;
    }
  }
}

// An array script: task i runs line i + 1 of `tasks`. The #SBATCH lines say how it was
// submitted (sbatch's own flags, given after them, take precedence).
std::string array_script(const std::string& what, const std::string& tasks, const std::vector<std::string>& flags) {
  std::string script = "#!/bin/bash\n";
  for (const std::string& f : flags) script += "#SBATCH " + f + "\n";
  script += "# Written by seil experiment: " + what + ", one array task per line of\n# " + tasks +
            " (task i runs line i + 1).\nset -eu\nline=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" " + quoted(tasks) +
            ")\neval \"exec $line\"\n";
  return script;
}

// Submits `script` with `flags`; returns the job id.
std::string sbatch(const std::string& script, const std::vector<std::string>& flags,
                   const std::vector<std::string>& extra) {
  std::vector<std::string> argv = {"sbatch", "--parsable"};
  argv.insert(argv.end(), flags.begin(), flags.end());
  argv.insert(argv.end(), extra.begin(), extra.end());
  argv.push_back(script);
  const Captured c = capture(argv);
  if (c.status != 0) {
    throw Error("sbatch " + script + " failed (exit " + std::to_string(c.status) + "): " + first_line(c.output));
  }
  const std::string id = first_line(c.output).substr(0, first_line(c.output).find(';'));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    throw Error("sbatch " + script + ": expected a job id, got '" + first_line(c.output) + "'");
  }
  return id;
}

nlohmann::json labels_of(const std::vector<Job>& jobs) {
  nlohmann::json labels = nlohmann::json::array();
  for (const Job& j : jobs) labels.push_back(j.label);
  return labels;
}

// Submits `jobs` as one array; returns its job id.
std::string submit_array(const std::string& folder, const std::string& kind, const std::vector<Job>& jobs,
                         std::vector<std::string> flags, const std::vector<std::string>& extra) {
  std::string lines;
  for (const Job& j : jobs) lines += shell_command(j.argv, j.log) + "\n";
  const std::string tasks = folder + "/" + kind + ".tasks";
  data::write_text_file(tasks, lines);
  flags.push_back("--array=0-" + std::to_string(jobs.size() - 1));
  flags.push_back("--output=" + folder + "/" + kind + "_%a.out");
  flags.push_back("--open-mode=append");
  const std::string script = folder + "/" + kind + ".sbatch";
  data::write_text_file(script, array_script(kind, tasks, flags));
  return sbatch(script, flags, extra);
}

}  // namespace

std::string shell_command(const std::vector<std::string>& argv, const std::string& log) {
  std::string line;
  for (const std::string& a : argv) line += quoted(a) + " ";
  return line + ">> " + quoted(log) + " 2>&1";
}

SlurmSubmission submit_to_slurm(const std::vector<Job>& collect, const std::vector<Job>& train, const SlurmOptions& o) {
  SlurmSubmission s;
  s.folder = new_submission_folder(o.experiment_dir);
  const std::vector<std::string> extra = words(o.extra_args);
  const std::string name = "--job-name=" + o.job_name;
  // A dependency that can no longer be met (a failed collection) cancels the dependent job
  // instead of leaving it pending for ever.
  const std::string cancel = "--kill-on-invalid-dep=yes";
  if (!collect.empty()) s.collect_job = submit_array(s.folder, "collect", collect, {name, "--cpus-per-task=1"}, extra);
  if (!train.empty()) {
    std::vector<std::string> flags = {name, "--cpus-per-task=" + std::to_string(o.cpus_per_task), "--requeue"};
    if (!s.collect_job.empty()) flags.insert(flags.end(), {"--dependency=afterok:" + s.collect_job, cancel});
    s.train_job = submit_array(s.folder, "train", train, flags, extra);
  }
  const std::string last = !s.train_job.empty() ? s.train_job : s.collect_job;
  if (!o.aggregate_argv.empty() && !last.empty()) {
    const Job aggregate{"aggregate", o.aggregate_argv, o.experiment_dir + "/aggregate.log"};
    s.aggregate_job = submit_array(s.folder, "aggregate", {aggregate},
                                   {name, "--cpus-per-task=1", "--dependency=afterany:" + last, cancel}, extra);
  }
  data::write_json(s.folder + "/submitted.json", {{"collect_job", s.collect_job},
                                                  {"collect", labels_of(collect)},
                                                  {"train_job", s.train_job},
                                                  {"train", labels_of(train)},
                                                  {"aggregate_job", s.aggregate_job}});
  return s;
}

std::map<std::string, std::string> active_slurm_jobs(const std::string& experiment_dir, const std::string& job_name) {
  // Array job id -> the labels of its tasks, in task order.
  std::map<std::string, std::vector<std::string>> labels;
  const std::string slurm_dir = experiment_dir + "/slurm";
  if (fs::exists(slurm_dir)) {
    for (const auto& entry : fs::directory_iterator(slurm_dir)) {
      const std::string file = entry.path().string() + "/submitted.json";
      if (!fs::exists(file)) continue;
      const nlohmann::json s = data::read_json_file(file, "a Slurm submission record");
      for (const char* kind : {"collect", "train"}) {
        const std::string id = s.value(std::string(kind) + "_job", std::string());
        if (!id.empty()) labels[id] = s.at(kind).get<std::vector<std::string>>();
      }
      const std::string aggregate = s.value("aggregate_job", std::string());
      if (!aggregate.empty()) labels[aggregate] = {"aggregate"};
    }
  }
  std::map<std::string, std::string> active;
  if (labels.empty()) return active;
  const Captured c = capture({"squeue", "--noheader", "--array", "--name=" + job_name,
                              std::string("--states=") + kUnfinishedJobStates, "--format=%F %K %T"});
  if (c.status != 0) throw Error("squeue failed (exit " + std::to_string(c.status) + "): " + first_line(c.output));
  std::istringstream in(c.output);
  for (std::string line; std::getline(in, line);) {
    const std::vector<std::string> w = words(line);
    if (w.size() != 3 || labels.count(w[0]) == 0) continue;
    const std::vector<std::string>& tasks = labels[w[0]];
    // A task id is a number; "N/A" (not an array) or a range ("0-3", still pending as one
    // record) stands for every task.
    if (w[1].find_first_not_of("0123456789") == std::string::npos) {
      const std::size_t k = std::stoul(w[1]);
      if (k < tasks.size()) active[tasks[k]] = w[2];
    } else {
      for (const std::string& t : tasks) active[t] = w[2];
    }
  }
  return active;
}

}  // namespace seil::experiment
