// The MPI task farm of `staircase ensemble` (task_farm.hpp), built when CMake finds MPI.
#include <mpi.h>

#include <array>
#include <cstdlib>

#include "task_farm.hpp"

namespace staircase::cli {
namespace {

// Messages to rank 0; the reply to a request carries the index, or -1 when the queue is empty.
enum Tag : int { kRequest = 1, kAssign = 2, kReport = 3, kDone = 4 };

class MpiTaskFarm final : public TaskFarm {
 public:
  MpiTaskFarm() {
    MPI_Init(nullptr, nullptr);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    MPI_Comm local;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &local);
    MPI_Comm_size(local, &local_size_);
    MPI_Comm_free(&local);
  }
  ~MpiTaskFarm() override { MPI_Finalize(); }

  int rank() const override { return rank_; }
  int ranks() const override { return size_; }
  int local_ranks() const override { return local_size_; }

  std::optional<long long> take() override {
    if (rank_ == 0) return pop(0);
    long long none = 0, index = -1;
    MPI_Send(&none, 1, MPI_LONG_LONG, 0, kRequest, MPI_COMM_WORLD);
    MPI_Recv(&index, 1, MPI_LONG_LONG, 0, kAssign, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (index < 0) return std::nullopt;
    return index;
  }

  void report(const SampleOutcome& o) override {
    if (rank_ == 0) return TaskFarm::report(o);
    const std::array<double, 5> message = {static_cast<double>(o.index), static_cast<double>(o.exit_code),
                                           static_cast<double>(o.signal), o.seconds, static_cast<double>(rank_)};
    MPI_Send(message.data(), 5, MPI_DOUBLE, 0, kReport, MPI_COMM_WORLD);
  }

  void serve() override {
    if (rank_ != 0) return;
    while (true) {
      int waiting = 0;
      MPI_Status status;
      MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &waiting, &status);
      if (!waiting) return;
      const int from = status.MPI_SOURCE;
      if (status.MPI_TAG == kReport) {
        std::array<double, 5> m{};
        MPI_Recv(m.data(), 5, MPI_DOUBLE, from, kReport, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        SampleOutcome o;
        o.index = static_cast<long long>(m[0]);
        o.exit_code = static_cast<int>(m[1]);
        o.signal = static_cast<int>(m[2]);
        o.seconds = m[3];
        o.rank = static_cast<int>(m[4]);
        TaskFarm::report(o);
      } else {
        long long ignored = 0;
        MPI_Recv(&ignored, 1, MPI_LONG_LONG, from, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (status.MPI_TAG == kDone) {
          ++done_;
        } else {
          const long long index = pop(from).value_or(-1);
          MPI_Send(&index, 1, MPI_LONG_LONG, from, kAssign, MPI_COMM_WORLD);
        }
      }
    }
  }

  bool finish() override {
    if (rank_ != 0) {
      if (!said_done_) {
        long long none = 0;
        MPI_Send(&none, 1, MPI_LONG_LONG, 0, kDone, MPI_COMM_WORLD);
        said_done_ = true;
      }
      return true;
    }
    serve();
    return done_ == size_ - 1;
  }

  int broadcast(int value) override {
    MPI_Bcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD);
    return value;
  }

 private:
  int rank_ = 0;
  int size_ = 1;
  int local_size_ = 1;
  int done_ = 0;
  bool said_done_ = false;
};

}  // namespace

std::unique_ptr<TaskFarm> make_task_farm() {
  if (!launched_by_mpi()) return std::make_unique<TaskFarm>();
  return std::make_unique<MpiTaskFarm>();
}

}  // namespace staircase::cli
