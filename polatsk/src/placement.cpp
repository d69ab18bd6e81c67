#include "placement.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace polatsk::placement {

void Predictor::observe(int node, const std::string& name, double cost, double seconds) {
  double units = cost > 0 ? cost : 1.0;
  double rate = std::max(seconds, 1e-7) / units;
  auto [it, inserted] = rate_.try_emplace({node, name}, rate);
  if (!inserted) it->second = (1 - alpha_) * it->second + alpha_ * rate;
}

double Predictor::predict(int node, const std::string& name, double cost) const {
  double units = cost > 0 ? cost : 1.0;
  if (auto it = rate_.find({node, name}); it != rate_.end()) return it->second * units;
  // Borrow from the learned nodes, scaled by calibrated speed (faster node -> shorter run).
  auto sp = speed_.find(node);
  double sum = 0;
  int n = 0;
  for (const auto& [key, rate] : rate_) {
    if (key.second != name) continue;
    auto other = speed_.find(key.first);
    double scale = (sp != speed_.end() && other != speed_.end() && sp->second > 0) ? other->second / sp->second : 1.0;
    sum += rate * scale;
    ++n;
  }
  return n ? sum / n * units : -1.0;
}

void Predictor::forget(int node) {
  std::erase_if(rate_, [node](const auto& kv) { return kv.first.first == node; });
  std::erase_if(cold_, [node](const auto& kv) { return kv.first.first == node; });
  speed_.erase(node);
}

void Predictor::observe_cold(int node, const std::string& name, double seconds) {
  // Several first tasks of one batch (a node with several threads) wait for the same setup: the
  // batch's figure is the largest of them, folded in at the next new_batch().
  Cold& c = cold_[{node, name}];
  c.batch = c.seen ? std::max(c.batch, seconds) : std::max(seconds, 0.0);
  c.seen = true;
}

double Predictor::cold(int node, const std::string& name) const {
  auto it = cold_.find({node, name});
  if (it == cold_.end()) return 0.0;
  const Cold& c = it->second;
  return c.learned ? c.seconds : c.batch;
}

// A figure not renewed for a batch shrinks by this: a node whose cold start looked too dear for
// three or four batches in a row is tried again.
constexpr double kColdDecay = 0.75;

void Predictor::new_batch(std::span<const std::string> names) {
  // The batch that ended folds in what it saw; of its own names, the figures it did not renew
  // shrink (a batch of another name could not have renewed them).
  for (auto& [key, c] : cold_) {
    bool in_last = std::find(last_names_.begin(), last_names_.end(), key.second) != last_names_.end();
    if (c.seen)
      c.seconds = c.learned ? (1 - alpha_) * c.seconds + alpha_ * c.batch : c.batch;
    else if (in_last)
      c.seconds *= kColdDecay;
    c.learned = c.learned || c.seen;
    c.seen = false;
  }
  last_names_.assign(names.begin(), names.end());
}

int pick_fine(std::span<const FineCandidate> candidates, std::mt19937_64& rng) {
  if (candidates.empty()) return -1;
  double total = 0;
  for (const auto& c : candidates) total += std::max(c.weight, 0.0);
  if (!(total > 0)) {
    std::uniform_int_distribution<size_t> any(0, candidates.size() - 1);
    return candidates[any(rng)].node;
  }
  double x = std::uniform_real_distribution<double>(0.0, total)(rng);
  for (const auto& c : candidates) {
    double w = std::max(c.weight, 0.0);
    if (x < w) return c.node;
    x -= w;
  }
  for (auto it = candidates.rbegin(); it != candidates.rend(); ++it)
    if (it->weight > 0) return it->node;
  return candidates.back().node;
}

// A prediction is not exact: around its predicted end a task is not about to end any more surely
// than a quarter of its prediction away (without the floor, a straggler looked 0 s from done at
// its predicted end, and an idle node waited for it through a window as wide as two copies).
constexpr double kLeftFloor = 0.25;

double time_left(double predicted, double elapsed) {
  return std::max(std::abs(predicted - elapsed), kLeftFloor * predicted);
}

int pick_coarse(std::span<const CoarseCandidate> candidates, size_t pending) {
  // A free node with no prediction learns one now.
  for (const auto& c : candidates)
    if (c.free_slots > 0 && c.predicted < 0) return c.node;
  // The best free node: shortest predicted run.
  int best = -1;
  double best_run = std::numeric_limits<double>::infinity();
  for (const auto& c : candidates)
    if (c.free_slots > 0 && c.predicted < best_run) best = c.node, best_run = c.predicted;
  if (best < 0) return -1;
  // When would the rest of the cluster finish this task if it stayed in the queue? The pending
  // tasks before it are shared by the others at their throughput (slots / run time), then it runs
  // on the one that frees first.
  double throughput = 0, soonest = std::numeric_limits<double>::infinity();
  for (const auto& c : candidates) {
    if (c.node == best || c.predicted < 0) continue;
    double run = std::max(c.predicted, 1e-9);
    throughput += c.slots / run;
    soonest = std::min(soonest, c.slot_free_in + run);
  }
  if (throughput <= 0) return best;  // nobody else: take it
  double ahead = pending > 0 ? double(pending - 1) : 0.0;
  double elsewhere = ahead / throughput + soonest;
  return best_run <= elsewhere ? best : -1;
}

int pick_speculative(std::span<const RunningCopy> running, double predicted_here, int max_copies, double overrun) {
  int pick = -1;
  double latest = -1;  // expected remaining time of the pick's original
  for (size_t i = 0; i < running.size(); ++i) {
    const RunningCopy& r = running[i];
    if (r.copies >= max_copies) continue;
    bool stalled = r.predicted >= 0 && r.elapsed > overrun * r.predicted + 0.05;
    // An original past its prediction is not about to end: time_left gives it as long again as it
    // has overrun (a slow node whose speed the prediction took from its calibration, or a task
    // dearer than its name's mean), so a faster idle node still copies it.
    double remaining = r.predicted >= 0 ? time_left(r.predicted, r.elapsed) : -1;
    bool faster = predicted_here >= 0 && remaining >= 0 && predicted_here < remaining;
    // No prediction there (the node's first task of this name, the one its speed is learned from):
    // once it has run longer than a whole copy here would take, that node is slower than this one
    // for it, and the copy is the better bet (Spark's rule for stragglers, against this node's own
    // measured time instead of the batch's median).
    bool outrun = r.predicted < 0 && predicted_here >= 0 && r.elapsed > predicted_here + 0.01;
    if (!stalled && !faster && !outrun) continue;
    double key = stalled ? 1e30 + r.elapsed : (outrun ? r.elapsed : remaining);
    if (key > latest) latest = key, pick = int(i);
  }
  return pick;
}

}  // namespace polatsk::placement
