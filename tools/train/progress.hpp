// rotorguard-train's progress over a whole run (every member's epochs).
#pragma once

#include <cstdint>
#include <string>

#include "cnn/trainer.hpp"
#include "util/progress.hpp"

namespace rotorguard::train {

// Progress of a whole run (every member's epochs): on a terminal a bar
// redrawn within each epoch, and a line per epoch either way. The ETA counts
// the run's remaining batches at the rate measured so far, plus a validation
// pass per remaining epoch; early stopping can only make it shorter.
class Progress {
 public:
  using Clock = std::chrono::steady_clock;
  // In a log no bar, a line per epoch (util::ProgressBar; a bar left on the
  // terminal by a run stopped mid-epoch ends its line).
  Progress(bool enabled, int members, int epochs)
      : enabled_(enabled), bar_(enabled, 0.0), members_(members), epochs_(epochs) {}

  void member(int index, std::uint64_t seed) {
    member_ = index;
    label_ = members_ > 1 ? fmt::format("seed {} ({}/{}) ", seed, index + 1, members_) : std::string();
  }

  void batch(const cnn::BatchReport& b) {
    batches_ = b.batches;
    rate_now_ = b.seconds / b.batch;
    const double frac = double(b.batch) / b.batches;
    bar_.draw(frac, fmt::format("{}epoch {}/{} ", label_, b.epoch, epochs_),
              fmt::format(" {:3d}% loss {:.4f} acc {:.4f} {:.0f}s ETA {}", static_cast<int>(frac * 100), b.loss,
                          b.accuracy, b.seconds, util::hms(eta(b.epoch - 1, b.batches - b.batch, true))));
  }

  void epoch(const cnn::EpochReport& e, double validation_s, const cnn::Evaluation& v,
             bool best) {
    train_s_ += e.seconds;
    validation_s_ += validation_s;
    epochs_seen_ += 1;
    batches_seen_ += batches_;
    if (!enabled_) return;
    const std::string rotors =
        v.rotor_accuracy > 0 ? fmt::format("  rotors {:.4f}  effectiveness MAE {:.4f}", v.rotor_accuracy, v.effectiveness_mae) : "";
    bar_.clear();
    fmt::print(stderr, "{}epoch {:3d}/{}  loss {:.4f}  acc {:.4f} | validation loss {:.4f}  acc {:.4f}{}{} | {:.1f} s  ETA {}\n",
               label_, e.epoch, epochs_, e.loss, e.accuracy, v.loss, v.accuracy, rotors, best ? " *" : "  ",
               e.seconds + validation_s, util::hms(eta(e.epoch, 0, false)));
    std::fflush(stderr);
  }

 private:
  // Seconds left when this member has finished `done` epochs and, when
  // `in_epoch`, has `batches_left` batches and the validation pass left of the
  // next one.
  double eta(int done, int batches_left, bool in_epoch) const {
    const double per_batch = batches_seen_ > 0 ? train_s_ / batches_seen_ : rate_now_;
    const double per_validation = epochs_seen_ > 0 ? validation_s_ / epochs_seen_ : 0.0;
    const int current = in_epoch ? 1 : 0;
    const int epochs_left = (epochs_ - done - current) + (members_ - member_ - 1) * epochs_;
    return per_batch * (batches_left + double(epochs_left) * batches_) + per_validation * (epochs_left + current);
  }

  bool enabled_;
  util::ProgressBar bar_;
  int members_, epochs_, member_ = 0, batches_ = 0;
  std::string label_;
  double train_s_ = 0, validation_s_ = 0, rate_now_ = 0;
  long epochs_seen_ = 0, batches_seen_ = 0;
};

}  // namespace rotorguard::train
