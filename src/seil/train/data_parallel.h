#pragma once
// One training run over several processes (data parallelism), in the launcher convention of
// torchrun: RANK, WORLD_SIZE, LOCAL_RANK, MASTER_ADDR and MASTER_PORT in the environment, so
// that `seil train --nproc N`, srun or any launcher can start the processes. c10d's Gloo
// process group carries the collectives (Debian's libtorch is CPU-only: no NCCL).
//
// Every rank builds the same buffer and draws the same global batch from the same stream, and
// renders only its shard of it; the gradients are averaged with bucketed all-reduce, so that
// the update is the one the whole batch gives in one process (up to the order of the sums).
// Rank 0 evaluates and writes every file.
#include <torch/torch.h>

#include <chrono>
#include <memory>
#include <optional>
#include <string>

namespace c10d {
class ProcessGroupGloo;
}

namespace seil::train {

struct ProcessGroupSpec {
  int rank = 0;
  int world_size = 1;
  int local_rank = 0;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
};

// The process group the environment describes, or nothing when WORLD_SIZE is unset or 1.
// Throws seil::Error naming the variable for a value that is missing, not a number or out of
// range (RANK outside [0, WORLD_SIZE), a port outside [1, 65535]).
std::optional<ProcessGroupSpec> process_group_from_environment();

class DataParallel {
 public:
  // Connects to the other ranks (rank 0 serves the rendezvous store). `timeout` bounds every
  // collective: a rank that stops answering ends the others with an error then; a rank that
  // dies closes its sockets and ends them at once.
  DataParallel(const ProcessGroupSpec& spec, std::chrono::milliseconds timeout);
  ~DataParallel();
  DataParallel(const DataParallel&) = delete;
  DataParallel& operator=(const DataParallel&) = delete;

  int rank() const { return spec_.rank; }
  int world_size() const { return spec_.world_size; }
  bool is_main() const { return spec_.rank == 0; }
  // The rows [begin, end) of a global batch of `batch_size` this rank computes.
  std::pair<int, int> shard(int batch_size) const;

  // Rank 0's values of every parameter and buffer, on every rank.
  void broadcast(torch::nn::Module& module);
  // Every parameter's gradient, averaged over the ranks, in buckets of about 4 MB.
  void average_gradients(torch::nn::Module& module);
  // The sum over ranks of each element of a small float vector (losses, stop flags).
  std::vector<double> sum(const std::vector<double>& values);
  void barrier();

 private:
  void all_reduce(torch::Tensor& flat);

  ProcessGroupSpec spec_;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group_;
};

}  // namespace seil::train
