#pragma once
// Parallel work across frames: a small pool that hands out indices and reports progress.

#include <cstddef>
#include <functional>

namespace frustum3d {

/// Calls `body(i)` for i in [0, total) on `threads` workers (0 = hardware concurrency), in no set
/// order. `progress(done, total)` runs on the calling thread as items finish (may be empty). The
/// first exception thrown by `body` stops the hand-out of new items and is rethrown here.
void ParallelFor(size_t total, int threads, const std::function<void(size_t)>& body,
                 const std::function<void(size_t, size_t)>& progress = {});

}  // namespace frustum3d
