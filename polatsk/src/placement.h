// Placement policies of the cluster backend (private header; polatsk/README.md, "Placement").
//
// Pure functions and a small learner, with no sockets, so they are tested in isolation:
//   * fine tasks: a node drawn at random, weighted by its measured throughput (the seed's rule);
//   * coarse tasks: the node whose predicted completion time is earliest, where run times are
//     learned online per (node, task name) from measured runs;
//   * speculation: once nothing is pending, a running task whose copy on an idle node would finish
//     sooner than the original is expected to (or that has overrun its prediction) is run again.
#pragma once

#include <cstdint>
#include <map>
#include <random>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace polatsk::placement {

// Run-time learner: exponentially weighted mean of seconds per cost unit, per (node, task name).
// A task of cost 0 counts as one unit.
class Predictor {
 public:
  explicit Predictor(double smoothing = 0.3) : alpha_(smoothing) {}
  void observe(int node, const std::string& name, double cost, double seconds);
  // Predicted seconds of a task of `cost` on `node`. Unknown on that node: another node's learned
  // figure scaled by the ratio of the nodes' calibrated speeds; nothing learned at all: -1.
  double predict(int node, const std::string& name, double cost) const;
  bool known(int node, const std::string& name) const { return rate_.count({node, name}) != 0; }
  void set_speed(int node, double speed) { speed_[node] = speed; }
  void forget(int node);

  // A node's first tasks of a batch wait for what the batch's tasks share there (the blobs they
  // fetch, the objects and states built from them; SetupScope) and for the round trip: `seconds`
  // is how much longer such a task took, as the client saw it, than the run time the node
  // reported. Learned per (node, name) like run times; 0 until seen. The figure of a node that
  // got no first task in a batch of that name (its last figure made it look too dear) shrinks by a
  // quarter when that batch ends (at the next new_batch()), so it is tried again and its figure
  // renewed: a scene built once is dearer than a pass's state restored each time, and only the
  // latter recurs.
  void observe_cold(int node, const std::string& name, double seconds);
  double cold(int node, const std::string& name) const;
  void new_batch(std::span<const std::string> names);  // the names of the batch that starts

 private:
  struct Cold {
    double seconds = 0;    // learned over the batches before this one
    double batch = 0;      // the largest seen in this batch
    bool seen = false;     // observed in this batch
    bool learned = false;  // `seconds` holds a figure
  };
  double alpha_;
  std::map<std::pair<int, std::string>, double> rate_;  // seconds per cost unit
  std::map<std::pair<int, std::string>, Cold> cold_;
  std::vector<std::string> last_names_;  // of the batch running since the last new_batch()
  std::map<int, double> speed_;
};

struct FineCandidate {
  int node;
  double weight;  // throughput: threads / predicted seconds, or threads * calibrated speed
};
// A node drawn with probability proportional to weight; -1 when there is no candidate. Candidates
// with weight <= 0 are drawn only when every weight is <= 0 (then uniformly).
int pick_fine(std::span<const FineCandidate> candidates, std::mt19937_64& rng);

struct CoarseCandidate {
  int node;
  int free_slots;       // threads not busy with (or promised to) a task of this batch
  int slots;            // threads
  double slot_free_in;  // seconds until its earliest busy slot frees (0 with free slots)
  double predicted;     // predicted run time of the task there; < 0 = unknown
};
// Expected seconds left of a task predicted to take `predicted` (>= 0) that has run `elapsed`: the
// prediction's remainder, or once the task has overrun it by x (the prediction failed: a stalled or
// slowed node, or a task far dearer than its name's mean), another x; never less than a quarter of
// the prediction (near its predicted end a task is not sure to end at once). A slot held by an overdue task
// must not look about to free, or a coarse task would wait for it instead of going to a free node.
double time_left(double predicted, double elapsed);

// The node to give the next of `pending` waiting coarse tasks to now, or -1 to keep it waiting
// (a faster node would finish it sooner even after the tasks queued before it). A node with a free
// slot and an unknown prediction is chosen first (its run time is learned from it).
int pick_coarse(std::span<const CoarseCandidate> candidates, size_t pending);

struct RunningCopy {
  uint64_t task;
  int node;
  double elapsed;    // seconds since it started there
  double predicted;  // its predicted run time there (< 0 unknown)
  int copies;        // copies of the task running now
};
// Among running tasks, the one to copy to an idle node whose predicted run time for it is
// `predicted_here` (< 0 unknown): the copy must be expected to finish before the original (whose
// time left is time_left's), or the
// original must have overrun its prediction by `overrun` times (a stalled node), or, with no
// prediction for the original (its node's first task of the name), have run longer than
// `predicted_here` already (that node is slower than this one). At most
// `max_copies` copies of a task run at once. Returns the index into `running`, or -1.
int pick_speculative(std::span<const RunningCopy> running, double predicted_here, int max_copies = 2,
                     double overrun = 3.0);

}  // namespace polatsk::placement
