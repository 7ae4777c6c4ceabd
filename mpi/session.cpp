#include "mpi/session.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdint>
#include <cstdlib>
#include <thread>

#include <mpi.h>

namespace mgtcal::mpi {

namespace {

constexpr int kTagUnit = 1;    ///< process 0 -> worker: a unit, or none (stop)
constexpr int kTagResult = 2;  ///< worker -> process 0: an encoded unit
/// Pauses between polls, growing from the first to the last while nothing arrives: the processes
/// wait without spinning a core, which on a machine shared by several would slow the ones working.
constexpr auto kFirstPoll = std::chrono::microseconds(50);
constexpr auto kLastPoll = std::chrono::microseconds(2000);

/// Polls `done` until it is true, pausing longer each time.
template <class Done>
void wait_until(Done&& done) {
  auto pause = kFirstPoll;
  while (!done()) {
    std::this_thread::sleep_for(pause);
    pause = std::min(2 * pause, kLastPoll);
  }
}

void check(int code, const char* what) {
  if (code != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

class MpiTransport : public experiment::UnitTransport {
 public:
  MpiTransport(int rank, int size) : rank_(rank), size_(size) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  void send_unit(int worker, const std::optional<experiment::Unit>& unit) override {
    std::uint64_t message[5] = {unit ? 1u : 0u, 0, 0, 0, 0};
    if (unit) {
      message[1] = unit->point, message[2] = unit->first, message[3] = unit->count, message[4] = unit->point_trials;
    }
    check(MPI_Send(message, 5, MPI_UINT64_T, worker, kTagUnit, MPI_COMM_WORLD), "send of a unit");
  }

  std::optional<std::pair<int, std::string>> poll_result() override {
    int flag = 0;
    MPI_Status status;
    check(MPI_Iprobe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &flag, &status), "probe");
    if (!flag) return std::nullopt;
    int bytes = 0;
    check(MPI_Get_count(&status, MPI_BYTE, &bytes), "size of a result");
    std::string data(static_cast<std::size_t>(bytes), '\0');
    check(MPI_Recv(data.data(), bytes, MPI_BYTE, status.MPI_SOURCE, kTagResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
          "receive of a result");
    return std::make_pair(status.MPI_SOURCE, std::move(data));
  }

  std::optional<experiment::Unit> receive_unit() override {
    wait_until([] {
      int flag = 0;
      check(MPI_Iprobe(0, kTagUnit, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE), "probe");
      return flag != 0;
    });
    std::uint64_t message[5];
    check(MPI_Recv(message, 5, MPI_UINT64_T, 0, kTagUnit, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "receive of a unit");
    if (message[0] == 0) return std::nullopt;
    experiment::Unit unit;
    unit.point = message[1], unit.first = message[2], unit.count = message[3], unit.point_trials = message[4];
    return unit;
  }

  void send_result(const std::string& bytes) override {
    if (bytes.size() > static_cast<std::size_t>(INT_MAX)) {
      throw experiment::RunError("a unit of " + std::to_string(bytes.size()) + " bytes is too large for one MPI message; "
                          "use a smaller --unit-trials");
    }
    // Non-blocking, then polled, so that waiting for process 0 to take it does not spin.
    MPI_Request request;
    check(MPI_Isend(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, 0, kTagResult, MPI_COMM_WORLD, &request),
          "send of a result");
    wait_until([&request] {
      int done = 0;
      check(MPI_Test(&request, &done, MPI_STATUS_IGNORE), "send of a result");
      return done != 0;
    });
  }

 private:
  int rank_;
  int size_;
};

}  // namespace

bool launched_by_mpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

Session::Session(int* argc, char*** argv) {
  if (!launched_by_mpi()) return;
  int provided = 0;
  check(MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided), "initialisation");
  active_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  transport_ = std::make_unique<MpiTransport>(rank_, size_);
}

Session::~Session() {
  if (!active_) return;
  MPI_Request request;
  if (MPI_Ibarrier(MPI_COMM_WORLD, &request) == MPI_SUCCESS) {
    wait_until([&request] {
      int done = 0;
      return MPI_Test(&request, &done, MPI_STATUS_IGNORE) != MPI_SUCCESS || done != 0;
    });
  }
  MPI_Finalize();
}

void Session::abort(int code) {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);
}

}  // namespace mgtcal::mpi
