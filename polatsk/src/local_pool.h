// Local backend: a TBB work-stealing pool (private header).
#pragma once

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <memory>
#include <optional>

#include "polatsk/pool.h"

namespace polatsk {

class LocalPool final : public Pool {
 public:
  LocalPool(int threads, std::shared_ptr<BlobStore> blobs);
  RunStatus run(std::vector<Task> tasks, ResultFn on_result, nytr::ProgressFn progress) override;
  int worker_count() const override { return workers_; }
  BlobStore& blobs() override { return *blobs_; }
  std::string describe() const override;

 private:
  // Only when more threads than cores are asked for: TBB caps its workers at the core count otherwise.
  std::optional<tbb::global_control> oversubscribe_;
  tbb::task_arena arena_;
  int workers_;
  std::shared_ptr<BlobStore> blobs_;
};

}  // namespace polatsk
