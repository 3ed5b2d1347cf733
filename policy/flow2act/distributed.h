// Data-parallel training (issue 20 item 3): ranks that each compute the gradient of their slice of the global
// batch and average the gradients with an all-reduce over libtorch's c10d Gloo process group, so that every
// rank takes the same optimiser step. The c10d and Gloo headers stay in distributed.cc; this header is plain
// C++ and torch tensors.
//
// Rendezvous: a c10d FileStore (ranks on one machine, or any filesystem every rank sees) or a c10d TCPStore
// served by rank 0 at master_addr:master_port (ranks on several machines, as under srun).
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace mjbench::flow2act {

struct DataParallelOptions {
  int rank = 0;
  int world_size = 1;  // 1: no process group, every call is local
  // Exactly one rendezvous when world_size > 1: a file path (FileStore) or master_addr (TCPStore).
  std::string store_file;
  std::string master_addr;
  int master_port = 29500;
  // Where Gloo's own connections bind: a network interface name (GLOO_SOCKET_IFNAME), else the host name
  // (host_name; empty: this machine's, which must resolve to an address the other ranks can reach).
  std::string interface;
  std::string host_name;
  // How long a rank waits for the others to join, and for one collective.
  std::chrono::milliseconds timeout{std::chrono::minutes(10)};
};

// The ranks of a Slurm step (srun): rank SLURM_PROCID of SLURM_NTASKS, rendezvous at MASTER_ADDR
// (required) : MASTER_PORT (default 29500), Gloo on GLOO_SOCKET_IFNAME when set. Throws
// std::invalid_argument naming the variable that is missing or malformed.
DataParallelOptions DataParallelFromSlurmEnvironment();

class DataParallel {
 public:
  // Joins the process group (blocks until every rank has joined, or throws std::runtime_error after the
  // timeout). world_size 1 joins nothing.
  explicit DataParallel(const DataParallelOptions& options);
  ~DataParallel();
  DataParallel(const DataParallel&) = delete;
  DataParallel& operator=(const DataParallel&) = delete;

  int rank() const { return rank_; }
  int world_size() const { return world_size_; }
  bool is_root() const { return rank_ == 0; }

  // Replaces every parameter's gradient by its mean over the ranks, and `stats` (per-rank scalars, for
  // example the loss terms) by their means, in one all-reduce. A gradient undefined on every rank stays
  // undefined; one undefined on some ranks only counts as zeros there (what one process with the whole batch
  // would have). All ranks get bit-identical results.
  void AverageGradients(const std::vector<torch::Tensor>& parameters, std::vector<double>& stats);
  // Overwrites `tensors` (float, in place) on every rank with rank 0's values.
  void BroadcastFromRoot(const std::vector<torch::Tensor>& tensors);
  void Barrier();

 private:
  struct Group;
  int rank_ = 0;
  int world_size_ = 1;
  std::unique_ptr<Group> group_;
};

}  // namespace mjbench::flow2act
