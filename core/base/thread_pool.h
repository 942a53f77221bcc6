#pragma once
/// A fixed pool of worker threads for tile rendering.
///
/// Our own rather than oneTBB's scheduler because the renderer needs three
/// things TBB does not give directly: tiles handed out in a fixed
/// centre-first order (progressive display), a stop flag checked between
/// tiles, and an exact worker count for the thread-scaling measurements.
/// Each worker sets FTZ/DAZ once when it starts. Embree's BVH builder still
/// uses TBB internally.
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace specula {

class ThreadPool {
public:
    /// `threads` <= 0: one per hardware thread.
    explicit ThreadPool(int threads);
    ~ThreadPool();
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    int size() const { return int(m_workers.size()); }

    /// Runs fn(index, worker) for index in [0, count), each index once, on
    /// the workers; returns when all are done. Work items are taken in
    /// increasing index order. Not reentrant.
    void parallelFor(size_t count, const std::function<void(size_t, int)>& fn);

    static int hardwareThreads();

private:
    void workerLoop(int id);

    std::vector<std::thread> m_workers;
    std::mutex m_mutex;
    std::condition_variable m_wake, m_done;
    const std::function<void(size_t, int)>* m_job = nullptr;
    size_t m_count = 0, m_next = 0, m_finished = 0;
    unsigned long m_generation = 0;
    int m_active = 0;
    bool m_quit = false;
};

/// Sets flush-to-zero and denormals-are-zero for the calling thread.
void setFlushDenormals();

}  // namespace specula
