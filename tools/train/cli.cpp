#include "train/run.hpp"

namespace rotorguard::train {

const char* train_about() {
  return "rotorguard-train: trains the 1D CNN on the IMU windows of a recording (rotorguard-campaign's "
         "output). Flights are split into train, validation and test by the preset's seed (no flight in two "
         "splits); normalisation comes from the train flights; training stops early when the validation accuracy "
         "has not improved for `patience` epochs and keeps the best epoch. The model file holds the "
         "architecture, weights, normalisation, window, classes, this command line, the data fingerprint and "
         "the split (rotorguard-eval evaluates its test flights). Presets: config/models/paper.yaml (the "
         "paper's network and training on 16-sample IMU windows), paper_rows.yaml (the same on single rows "
         "of the paper's export columns, as the paper classified them), default.yaml (the streaming network rotorguard-inference runs by default), family.yaml (the same network with per-rotor condition and effectiveness heads) and pooled.yaml (a mean over a 512 ms window, the earlier default).";
}

void add_train_options(CLI::App& app, TrainRequest& r) {
  app.add_option("--data", r.data, "Recording (.sqlite); required unless --combine")->check(CLI::ExistingFile);
  app.add_option("--preset", r.preset, "paper, paper_rows, default, pooled, family (the default network with per-rotor condition and effectiveness heads, for the family-double campaign), px4-250, px4-100, ardupilot, ardupilot-25 (for autopilot IMU streams), family-commands, finetune (with --init): any name in config/models; or a training YAML; required unless --combine");
  app.add_option("-o,--out", r.out, "Model file to write")->required();
  app.add_option("--epochs", r.epochs, "Override the preset's epochs")->check(CLI::Range(1, 100000));
  app.add_option("--threads", r.threads, "Override the preset's worker threads")->check(CLI::Range(1, 256));
  app.add_option("--patience", r.patience, "Override the preset's early-stopping patience (0: run every epoch)")
      ->check(CLI::Range(0, 100000));
  app.add_option("--members", r.members,
                 "Override the preset's members: networks trained with seeds seed, seed+1, ..; more than one make an "
                 "ensemble (its logits are their mean)")
      ->check(CLI::Range(1, 16));
  app.add_option("--combine", r.combine,
                 "Instead of training: join these trained models (same recording, split, input, normalisation and "
                 "classes) into one ensemble in --out, the same as training them with --members; one model: the "
                 "same model with the decision rule given (--min-fault-probability, --min-fault-probability-for, "
                 "--weight-for)")
      ->check(CLI::ExistingFile)->expected(1, 16);
  app.add_option("--init", r.init_path,
                 "Fine-tune: start every network from this model's weights (member k from its member k) and keep "
                 "its network, input window, channels and normalisation; the preset gives the training (a "
                 "fine-tuning preset such as config/models/finetune.yaml has no network of its own)")
      ->check(CLI::ExistingFile);
  app.add_option("--min-fault-probability", r.min_fault_probability,
                 "Override the preset's decision.min_fault_probability (with --combine: the first model's): a fault "
                 "label below this probability counts as hover; 0 is argmax")
      ->check(CLI::Range(0.0, 0.99));
  app.add_option("--min-fault-probability-for", r.min_fault_probability_for,
                 "COND=P: condition COND's own threshold (stabilize, abrupt, destabilize, loss_signal, failure) "
                 "over the common one, into the model file; repeatable. --min-fault-probability alone clears the "
                 "preset's (or first model's) own thresholds")
      ->take_all();
  app.add_option("--weight-for", r.weight_for,
                 "COND=W: into the model file, a weight W (in [0.001, 1000]; 1: none) on the probability of each "
                 "of condition COND's labels before the argmax and the thresholds, a prior shift chosen on the "
                 "validation flights (README, \"The decision rule: a condition's weight\"); repeatable; each COND given "
                 "replaces its own in the preset's decision.weight_for (with --init or --combine: the model's)")
      ->take_all();
  app.add_flag("!--no-progress", r.progress, "No progress bar (on a terminal) and no line per epoch");
  app.add_option("--dump-windows", r.dump,
                 "Also write the normalised train windows as PREFIX.x.f32 (N x channels x window float32 LE), "
                 "PREFIX.y.i32 (labels, int32 LE) and PREFIX.json (shapes, class weights, r.preset), for other "
                 "frameworks (bench/train_vs_pytorch.sh)");
}

}  // namespace rotorguard::train
