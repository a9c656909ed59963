// The recorder's account of each plant's steps, without DDS: which steps of
// a plant came (a batch per plant and step, numbered from 0), how many are
// missing between consecutive batches (a real-time stream the recorder
// could not keep up with, a lossy link), and which plants sent their final
// step. A plant's first batch starts its count wherever it is (a recorder
// started or resumed mid-run misses nothing it could have had).
#pragma once

#include <cstdint>
#include <map>
#include <set>

namespace rotorguard::recorder {

class StepLedger {
 public:
  // One batch of plant `plant_id`: step `step`, the plant's last when `last`.
  // A step at or behind the next expected one (a repeat) counts no gap.
  void on_batch(std::uint32_t plant_id, std::uint64_t step, bool last) {
    auto [it, fresh] = next_step_.try_emplace(plant_id, step);
    if (!fresh && step > it->second) gaps_ += step - it->second;
    it->second = step + 1;
    ++batches_;
    if (last) finished_.insert(plant_id);
  }

  std::uint64_t batches() const noexcept { return batches_; }
  std::uint64_t step_gaps() const noexcept { return gaps_; }
  std::size_t plants() const noexcept { return next_step_.size(); }
  // Plants that sent batches but not their final step.
  std::size_t unfinished_plants() const noexcept { return next_step_.size() - finished_.size(); }

 private:
  std::map<std::uint32_t, std::uint64_t> next_step_;  // by plant
  std::set<std::uint32_t> finished_;                  // plants whose last batch came
  std::uint64_t batches_ = 0, gaps_ = 0;
};

}  // namespace rotorguard::recorder
