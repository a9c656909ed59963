// A fixed team of threads that run one job together and wait for each other:
// run(job) calls job(i) once for every i in [0, size()), i = 0 on the caller,
// and returns when every call has returned. The trainer hands each index a
// fixed share of a batch, so which thread does what never depends on timing.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace rotorguard::cnn {

class WorkerPool {
 public:
  // threads >= 1; starts threads - 1 workers.
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int size() const noexcept { return static_cast<int>(workers_.size()) + 1; }
  // From one thread at a time. The job must not throw; it must outlive the call.
  void run(const std::function<void(int)>& job);

 private:
  void work(int index);

  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int)>* job_ = nullptr;
  std::uint64_t generation_ = 0;  // one per run(): a worker runs each generation once
  int running_ = 0;               // workers still inside the current job
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace rotorguard::cnn
