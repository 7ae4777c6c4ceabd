#include "mpi/session.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

#include <mpi.h>

namespace mgtcal::mpi {

namespace {

constexpr int kTagUnit = 1;      ///< process 0 -> worker: a unit, or none (stop)
constexpr int kTagResult = 2;    ///< worker -> process 0: an encoded unit
constexpr int kTagIdentity = 3;  ///< worker -> process 0, first: the run identity it computes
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

// A unit is one message, whose size MPI counts in an int; an identity is a few hundred bytes.
static_assert(experiment::kMaxUnitBytes <= static_cast<std::size_t>(INT_MAX));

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

  // Results are received without blocking: a worker stopped (SIGSTOP) in the middle of sending a
  // large one would otherwise hold process 0 in MPI_Recv, and its units could not be handed on.
  std::optional<std::pair<int, std::string>> poll_result() override {
    for (;;) {  // every result that has begun to arrive, received from now on
      int flag = 0;
      MPI_Message message;
      MPI_Status status;
      check(MPI_Improbe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &flag, &message, &status), "probe");
      if (!flag) break;
      int bytes = 0;
      check(MPI_Get_count(&status, MPI_BYTE, &bytes), "size of a result");
      auto result = std::make_unique<Arriving>();
      result->source = status.MPI_SOURCE;
      result->data.resize(static_cast<std::size_t>(bytes));
      check(MPI_Imrecv(result->data.data(), bytes, MPI_BYTE, &message, &result->request), "receive of a result");
      arriving_.push_back(std::move(result));
    }
    for (auto it = arriving_.begin(); it != arriving_.end(); ++it) {
      int done = 0;
      check(MPI_Test(&(*it)->request, &done, MPI_STATUS_IGNORE), "receive of a result");
      if (!done) continue;
      std::pair<int, std::string> result((*it)->source, std::move((*it)->data));
      arriving_.erase(it);
      return result;
    }
    return std::nullopt;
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

  void send_identity(const std::string& identity) override { send_bytes(identity, kTagIdentity, "identity"); }

  std::string receive_identity(int worker) override {
    MPI_Status status;
    wait_until([&] {
      int flag = 0;
      check(MPI_Iprobe(worker, kTagIdentity, MPI_COMM_WORLD, &flag, &status), "probe");
      return flag != 0;
    });
    int bytes = 0;
    check(MPI_Get_count(&status, MPI_BYTE, &bytes), "size of an identity");
    std::string data(static_cast<std::size_t>(bytes), '\0');
    check(MPI_Recv(data.data(), bytes, MPI_BYTE, worker, kTagIdentity, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
          "receive of an identity");
    return data;
  }

  void send_result(const std::string& bytes) override { send_bytes(bytes, kTagResult, "result"); }

 private:
  /// Sends `bytes` to process 0, non-blocking and then polled, so that waiting for process 0 to
  /// take them does not spin.
  static void send_bytes(const std::string& bytes, int tag, const char* what) {
    MPI_Request request;
    check(MPI_Isend(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, 0, tag, MPI_COMM_WORLD, &request), what);
    wait_until([&request, what] {
      int done = 0;
      check(MPI_Test(&request, &done, MPI_STATUS_IGNORE), what);
      return done != 0;
    });
  }

  /// A result being received (its buffer must stay where it is until the receive completes).
  struct Arriving {
    int source = 0;
    std::string data;
    MPI_Request request = MPI_REQUEST_NULL;
  };

  int rank_;
  int size_;
  std::vector<std::unique_ptr<Arriving>> arriving_;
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
