#include "core/base/thread_pool.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

namespace specula {

void setFlushDenormals() {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

int ThreadPool::hardwareThreads() {
    unsigned n = std::thread::hardware_concurrency();
    return n == 0 ? 1 : int(n);
}

ThreadPool::ThreadPool(int threads) {
    int n = threads > 0 ? threads : hardwareThreads();
    m_workers.reserve(size_t(n));
    for (int i = 0; i < n; ++i) m_workers.emplace_back([this, i] { workerLoop(i); });
}

ThreadPool::~ThreadPool() {
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_quit = true;
    }
    m_wake.notify_all();
    for (auto& t : m_workers) t.join();
}

void ThreadPool::parallelFor(size_t count, const std::function<void(size_t, int)>& fn) {
    if (count == 0) return;
    std::unique_lock<std::mutex> lock(m_mutex);
    m_job = &fn;
    m_count = count;
    m_next = 0;
    m_finished = 0;
    ++m_generation;
    m_wake.notify_all();
    m_done.wait(lock, [this] { return m_finished == m_count && m_active == 0; });
    m_job = nullptr;
}

void ThreadPool::workerLoop(int id) {
    setFlushDenormals();
    unsigned long seen = 0;
    std::unique_lock<std::mutex> lock(m_mutex);
    for (;;) {
        m_wake.wait(lock, [&] { return m_quit || (m_generation != seen && m_job && m_next < m_count); });
        if (m_quit) return;
        seen = m_generation;
        ++m_active;
        while (m_next < m_count) {
            size_t index = m_next++;
            const auto* job = m_job;
            lock.unlock();
            (*job)(index, id);
            lock.lock();
            ++m_finished;
        }
        --m_active;
        if (m_finished == m_count && m_active == 0) m_done.notify_all();
    }
}

}  // namespace specula
