// ProcessGroupGloo.hpp is guarded by USE_C10D_GLOO, which Torch's CMake package defines for its users
// (Debian's libtorch is built with Gloo).
#include "policy/flow2act/distributed.h"

#include <cstdlib>
#include <stdexcept>
#include <string>

#include <torch/csrc/distributed/c10d/FileStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

namespace mjbench::flow2act {
namespace {

// c10::Error's what() carries a C++ backtrace; messages here are one line.
std::string FirstLine(const std::exception& e) {
  const auto* c10_error = dynamic_cast<const c10::Error*>(&e);
  std::string text = c10_error ? c10_error->what_without_backtrace() : e.what();
  const size_t end = text.find('\n');
  return end == std::string::npos ? text : text.substr(0, end);
}

long EnvironmentInteger(const char* name, long min, long max, bool required, long fallback) {
  const char* value = std::getenv(name);
  if (!value || !*value) {
    if (required) throw std::invalid_argument(std::string("train --srun: ") + name + " is not set (run under srun)");
    return fallback;
  }
  size_t used = 0;
  long v = 0;
  try {
    v = std::stol(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || value[used] != '\0' || v < min || v > max) {
    throw std::invalid_argument(std::string("train --srun: ") + name + "='" + std::string(value).substr(0, 40) +
                                "', expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return v;
}

}  // namespace

DataParallelOptions DataParallelFromSlurmEnvironment() {
  DataParallelOptions o;
  o.world_size = static_cast<int>(EnvironmentInteger("SLURM_NTASKS", 1, 1 << 20, true, 1));
  o.rank = static_cast<int>(EnvironmentInteger("SLURM_PROCID", 0, o.world_size - 1, true, 0));
  o.master_port = static_cast<int>(EnvironmentInteger("MASTER_PORT", 1, 65535, false, 29500));
  const char* master = std::getenv("MASTER_ADDR");
  if (o.world_size > 1 && (!master || !*master)) {
    throw std::invalid_argument(
        "train --srun: MASTER_ADDR is not set; export the first node of the job, e.g. "
        "MASTER_ADDR=$(scontrol show hostnames \"$SLURM_JOB_NODELIST\" | head -n 1)");
  }
  if (master) o.master_addr = master;
  if (const char* interface = std::getenv("GLOO_SOCKET_IFNAME")) o.interface = interface;
  return o;
}

struct DataParallel::Group {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> process_group;
};

DataParallel::DataParallel(const DataParallelOptions& options) : rank_(options.rank), world_size_(options.world_size) {
  if (world_size_ < 1 || rank_ < 0 || rank_ >= world_size_) {
    throw std::invalid_argument("DataParallel: rank " + std::to_string(rank_) + " of world size " +
                                std::to_string(world_size_) + ", expected 0 <= rank < world size");
  }
  if (world_size_ == 1) return;
  if (options.store_file.empty() == options.master_addr.empty()) {
    throw std::invalid_argument("DataParallel: give exactly one rendezvous, a store file or a master address");
  }
  const std::string where =
      options.store_file.empty() ? options.master_addr + ":" + std::to_string(options.master_port) : options.store_file;
  group_ = std::make_unique<Group>();
  try {
    if (!options.store_file.empty()) {
      group_->store = c10::make_intrusive<c10d::FileStore>(options.store_file, world_size_);
      group_->store->setTimeout(options.timeout);
    } else {
      c10d::TCPStoreOptions tcp;
      tcp.port = static_cast<uint16_t>(options.master_port);
      tcp.isServer = rank_ == 0;
      tcp.numWorkers = static_cast<size_t>(world_size_);
      tcp.waitWorkers = true;
      tcp.timeout = options.timeout;
      group_->store = c10::make_intrusive<c10d::TCPStore>(options.master_addr, tcp);
    }
    auto gloo = c10d::ProcessGroupGloo::Options::create(options.timeout);
    if (!options.interface.empty()) {
      gloo->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(options.interface));
    } else if (!options.host_name.empty()) {
      gloo->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(options.host_name));
    } else {
      gloo->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
    }
    gloo->threads = 1;  // one all-reduce at a time
    group_->process_group = c10::make_intrusive<c10d::ProcessGroupGloo>(group_->store, rank_, world_size_, gloo);
  } catch (const std::exception& e) {
    throw std::runtime_error("train: rank " + std::to_string(rank_) + " of " + std::to_string(world_size_) +
                             " could not join the process group at " + where + ": " + FirstLine(e));
  }
}

DataParallel::~DataParallel() = default;

void DataParallel::AverageGradients(const std::vector<torch::Tensor>& parameters, std::vector<double>& stats) {
  if (world_size_ == 1) return;
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> parts;
  std::vector<float> tail;  // per parameter: 1 if it has a gradient here; then the stats
  for (const torch::Tensor& p : parameters) {
    const torch::Tensor& grad = p.grad();
    parts.push_back(grad.defined() ? grad.detach().reshape(-1).to(torch::kFloat)
                                   : torch::zeros({p.numel()}, torch::kFloat));
    tail.push_back(grad.defined() ? 1.0f : 0.0f);
  }
  for (double s : stats) tail.push_back(static_cast<float>(s));
  parts.push_back(torch::tensor(tail, torch::kFloat));
  std::vector<torch::Tensor> buffer{torch::cat(parts)};
  try {
    group_->process_group->allreduce(buffer)->wait();
  } catch (const std::exception& e) {
    throw std::runtime_error("train: rank " + std::to_string(rank_) + ": gradient all-reduce failed (did another " +
                             "rank stop?): " + FirstLine(e));
  }
  const torch::Tensor mean = buffer[0].div_(static_cast<double>(world_size_));
  const float* flags = mean.data_ptr<float>() + (mean.numel() - static_cast<int64_t>(tail.size()));
  int64_t offset = 0;
  for (size_t i = 0; i < parameters.size(); ++i) {
    torch::Tensor p = parameters[i];
    const int64_t n = p.numel();
    if (flags[i] > 0) {
      const torch::Tensor values = mean.slice(0, offset, offset + n).view(p.sizes()).to(p.scalar_type());
      if (p.grad().defined()) {
        p.mutable_grad().copy_(values);
      } else {
        p.mutable_grad() = values.clone();
      }
    }
    offset += n;
  }
  for (size_t i = 0; i < stats.size(); ++i) stats[i] = flags[parameters.size() + i];
}

void DataParallel::BroadcastFromRoot(const std::vector<torch::Tensor>& tensors) {
  if (world_size_ == 1) return;
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> parts;
  for (const torch::Tensor& t : tensors) parts.push_back(t.detach().reshape(-1).to(torch::kFloat));
  std::vector<torch::Tensor> buffer{torch::cat(parts)};
  try {
    group_->process_group->broadcast(buffer)->wait();
  } catch (const std::exception& e) {
    throw std::runtime_error("train: rank " + std::to_string(rank_) + ": broadcast failed: " + FirstLine(e));
  }
  int64_t offset = 0;
  for (const torch::Tensor& t : tensors) {
    const int64_t n = t.numel();
    torch::Tensor target = t;
    target.detach().copy_(buffer[0].slice(0, offset, offset + n).view(t.sizes()));
    offset += n;
  }
}

void DataParallel::Barrier() {
  if (world_size_ == 1) return;
  try {
    group_->process_group->barrier()->wait();
  } catch (const std::exception& e) {
    throw std::runtime_error("train: rank " + std::to_string(rank_) + ": barrier failed: " + FirstLine(e));
  }
}

}  // namespace mjbench::flow2act
