#include "frustum3d/core/base/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace frustum3d {

void ParallelFor(size_t total, int threads, const std::function<void(size_t)>& body,
                 const std::function<void(size_t, size_t)>& progress) {
    if (total == 0) return;
    const size_t hardware = std::max(1u, std::thread::hardware_concurrency());
    const size_t workers = std::min(total, threads > 0 ? size_t(threads) : hardware);

    std::atomic<size_t> next{0};
    std::atomic<bool> failed{false};
    std::mutex mutex;
    std::condition_variable changed;
    size_t done = 0;
    size_t running = workers;
    std::exception_ptr error;

    auto work = [&] {
        while (!failed) {
            const size_t i = next++;
            if (i >= total) break;
            try {
                body(i);
            } catch (...) {
                std::lock_guard lock(mutex);
                if (!error) error = std::current_exception();
                failed = true;
            }
            {
                std::lock_guard lock(mutex);
                ++done;
            }
            changed.notify_one();
        }
        {
            std::lock_guard lock(mutex);
            --running;
        }
        changed.notify_one();
    };

    std::vector<std::thread> pool;
    pool.reserve(workers);
    for (size_t t = 0; t < workers; ++t) pool.emplace_back(work);
    {
        std::unique_lock lock(mutex);
        size_t reported = 0;
        while (true) {
            changed.wait(lock, [&] { return done != reported || running == 0; });
            if (done != reported) {
                reported = done;
                if (progress && !failed) {
                    lock.unlock();
                    progress(reported, total);
                    lock.lock();
                }
            }
            if (running == 0) break;
        }
    }
    for (auto& thread : pool) thread.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace frustum3d
