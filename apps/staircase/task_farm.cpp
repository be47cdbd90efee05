#include "task_farm.hpp"

#include <cstdlib>
#include <string>

#include "staircase/core/errors.hpp"

namespace staircase::cli {

std::optional<long long> TaskFarm::pop(int to_rank) {
  if (queue_.empty()) return std::nullopt;
  const long long k = queue_.front();
  queue_.pop_front();
  if (on_assign) on_assign(k, to_rank);
  return k;
}

std::optional<long long> TaskFarm::take() { return pop(0); }

void TaskFarm::report(const SampleOutcome& outcome) {
  if (on_outcome) on_outcome(outcome);
}

bool launched_by_mpi(int* size) {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE"}) {
    if (const char* v = std::getenv(name)) {
      const int n = std::atoi(v);
      if (size) *size = n;
      return n > 1;
    }
  }
  return false;
}

#ifndef STAIRCASE_WITH_MPI
std::unique_ptr<TaskFarm> make_task_farm() {
  int size = 1;
  if (launched_by_mpi(&size))
    throw core::InputError("started by mpirun with " + std::to_string(size) +
                         " ranks, but this staircase was built without MPI (install libopenmpi-dev and "
                         "reconfigure), so every rank would run every sample; run it without mpirun");
  return std::make_unique<TaskFarm>();
}
#endif

}  // namespace staircase::cli
