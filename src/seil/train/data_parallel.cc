#include "seil/train/data_parallel.h"

#include <cstdlib>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include "seil/core/environment.h"
#include "seil/core/error.h"

namespace seil::train {
namespace {

constexpr std::size_t kBucketBytes = 4 << 20;

// An integer environment variable in [lo, hi], or `fallback` when it is unset.
int int_variable(const char* name, int lo, int hi, std::optional<int> fallback) {
  if (const std::optional<int> v = environment_int(name, lo, hi)) return *v;
  if (fallback) return *fallback;
  throw Error(std::string(name) + ": not set (a distributed run needs RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT)");
}

bool is_loopback(const std::string& address) {
  return address == "localhost" || address.rfind("127.", 0) == 0 || address == "::1";
}

}  // namespace

std::optional<ProcessGroupSpec> process_group_from_environment() {
  const int world = int_variable("WORLD_SIZE", 1, 65536, 1);
  if (world == 1) return std::nullopt;
  ProcessGroupSpec spec;
  spec.world_size = world;
  spec.rank = int_variable("RANK", 0, world - 1, std::nullopt);
  spec.local_rank = int_variable("LOCAL_RANK", 0, world - 1, spec.rank);
  const char* addr = std::getenv("MASTER_ADDR");
  if (addr == nullptr || *addr == '\0') throw Error("MASTER_ADDR: not set (the address of rank 0)");
  spec.master_addr = addr;
  spec.master_port = int_variable("MASTER_PORT", 1, 65535, std::nullopt);
  return spec;
}

DataParallel::DataParallel(const ProcessGroupSpec& spec, std::chrono::milliseconds timeout) : spec_(spec) {
  try {
    c10d::TCPStoreOptions store_options;
    store_options.port = static_cast<std::uint16_t>(spec.master_port);
    store_options.isServer = spec.rank == 0;
    store_options.numWorkers = spec.world_size;
    store_options.timeout = timeout;
    auto store = c10::make_intrusive<c10d::TCPStore>(spec.master_addr, store_options);
    auto options = c10d::ProcessGroupGloo::Options::create(timeout);
    // On one machine every rank talks over loopback; across machines, over the interface
    // GLOO_SOCKET_IFNAME names, else the one this host's name resolves to.
    if (const char* interface = std::getenv("GLOO_SOCKET_IFNAME")) {
      options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(interface));
    } else if (is_loopback(spec.master_addr)) {
      options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    } else {
      options->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
    }
    options->threads = 1;
    group_ = c10::make_intrusive<c10d::ProcessGroupGloo>(store, spec.rank, spec.world_size, options);
  } catch (const std::exception& e) {
    const std::string why = e.what();
    throw Error("rank " + std::to_string(spec.rank) + " of " + std::to_string(spec.world_size) +
                ": cannot join the process group at " + spec.master_addr + ":" + std::to_string(spec.master_port) +
                " (" + why.substr(0, why.find('\n')) + ")");
  }
}

DataParallel::~DataParallel() = default;

std::pair<int, int> DataParallel::shard(int batch_size) const {
  if (batch_size % spec_.world_size != 0) {
    throw Error("batch_size " + std::to_string(batch_size) + " does not split evenly over " +
                std::to_string(spec_.world_size) + " processes: use a multiple of " + std::to_string(spec_.world_size));
  }
  const int per_rank = batch_size / spec_.world_size;
  return {spec_.rank * per_rank, (spec_.rank + 1) * per_rank};
}

void DataParallel::all_reduce(torch::Tensor& flat) {
  std::vector<torch::Tensor> tensors = {flat};
  try {
    group_->allreduce(tensors)->wait();
  } catch (const std::exception& e) {
    const std::string why = e.what();
    throw Error("rank " + std::to_string(spec_.rank) + ": another rank stopped answering (" +
                why.substr(0, why.find('\n')) + ")");
  }
}

void DataParallel::broadcast(torch::nn::Module& module) {
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> all;
  for (const torch::Tensor& p : module.parameters()) all.push_back(p);
  for (const torch::Tensor& b : module.buffers()) all.push_back(b);
  for (torch::Tensor& t : all) {
    std::vector<torch::Tensor> one = {t};
    group_->broadcast(one)->wait();
  }
}

void DataParallel::average_gradients(torch::nn::Module& module) {
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> bucket;
  std::size_t bytes = 0;
  auto flush = [&] {
    if (bucket.empty()) return;
    std::vector<torch::Tensor> flat_parts;
    for (const torch::Tensor& g : bucket) flat_parts.push_back(g.reshape(-1));
    torch::Tensor flat = torch::cat(flat_parts);
    all_reduce(flat);
    flat.div_(spec_.world_size);
    std::int64_t offset = 0;
    for (torch::Tensor& g : bucket) {
      const std::int64_t n = g.numel();
      g.copy_(flat.narrow(0, offset, n).view_as(g));
      offset += n;
    }
    bucket.clear();
    bytes = 0;
  };
  for (const torch::Tensor& p : module.parameters()) {
    if (!p.requires_grad()) continue;
    torch::Tensor g = p.mutable_grad();
    if (!g.defined()) {
      // A parameter this rank's shard did not reach still takes part, with a zero gradient,
      // so that every rank reduces the same buckets.
      g = torch::zeros_like(p);
      p.mutable_grad() = g;
    }
    bucket.push_back(g);
    bytes += static_cast<std::size_t>(g.numel()) * g.element_size();
    if (bytes >= kBucketBytes) flush();
  }
  flush();
}

std::vector<double> DataParallel::sum(const std::vector<double>& values) {
  torch::Tensor t = torch::tensor(values, torch::kFloat64);
  all_reduce(t);
  return std::vector<double>(t.data_ptr<double>(), t.data_ptr<double>() + t.numel());
}

void DataParallel::barrier() {
  try {
    group_->barrier()->wait();
  } catch (const std::exception& e) {
    const std::string why = e.what();
    throw Error("rank " + std::to_string(spec_.rank) + ": another rank stopped answering (" +
                why.substr(0, why.find('\n')) + ")");
  }
}

}  // namespace seil::train
