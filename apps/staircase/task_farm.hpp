#pragma once
// Who runs which sample of an ensemble. One process: a queue. Under mpirun (OpenMPI): rank 0 holds
// the only queue and hands out one index per request, so no sample is run twice or left out, and a
// rank that is free asks again (faster ranks take more samples); the other ranks report each
// outcome back to rank 0, which keeps the manifest and the display. Nothing but MPI point-to-point
// calls and one broadcast: the sample folders themselves are on a file system every rank sees.
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace staircase::cli {

struct SampleOutcome {
  long long index = -1;
  int exit_code = -1;  // -1: killed by a signal
  int signal = 0;
  double seconds = 0.0;
  int rank = 0;
};

class TaskFarm {
 public:
  virtual ~TaskFarm() = default;
  virtual int rank() const { return 0; }
  virtual int ranks() const { return 1; }
  // Processes on this rank's node (for the threads per child).
  virtual int local_ranks() const { return 1; }

  // Rank 0: the samples to hand out, before serve() or take().
  void set_queue(std::deque<long long> queue) { queue_ = std::move(queue); }
  // Rank 0: told of each sample given to a rank, and of each outcome (of every rank).
  std::function<void(long long index, int rank)> on_assign;
  std::function<void(const SampleOutcome&)> on_outcome;

  // A sample for this process to run, or nothing: there is no more work for it.
  virtual std::optional<long long> take();
  // A sample run by this process ended.
  virtual void report(const SampleOutcome& outcome);
  // Rank 0: answers the other ranks' requests and reports waiting now. Others: nothing.
  virtual void serve() {}
  // This process has nothing running and will take no more. Returns true when the whole farm is
  // done (rank 0: every other rank has said so too; others: at once).
  virtual bool finish() { return true; }
  // Rank 0's value on every rank (an exit status, a go or no-go).
  virtual int broadcast(int value) { return value; }

 protected:
  std::optional<long long> pop(int to_rank);
  std::deque<long long> queue_;
};

// Under mpirun with more than one rank (and MPI support built in): the MPI farm (MPI_Init here,
// MPI_Finalize at its destruction); otherwise the local queue. Throws core::InputError when started by
// mpirun with several ranks in a build without MPI.
std::unique_ptr<TaskFarm> make_task_farm();

// True when this process was started by an MPI launcher (mpirun, srun) with more than one rank.
bool launched_by_mpi(int* size = nullptr);

}  // namespace staircase::cli
