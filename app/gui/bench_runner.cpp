#include "app/gui/bench_runner.h"

#include <chrono>
#include <thread>

#include "core/base/error.h"

namespace specula::gui {

const char* toString(BenchState s) {
    switch (s) {
        case BenchState::Idle:
            return "idle";
        case BenchState::Running:
            return "running";
        case BenchState::Done:
            return "done";
        case BenchState::Cancelled:
            return "cancelled";
        case BenchState::Failed:
            return "failed";
    }
    return "?";
}

BenchRunner::~BenchRunner() {
    m_worker.cancel();
    m_worker.join();
}

void BenchRunner::set(const std::function<void(BenchStatus&)>& f) {
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        f(m_status);
    }
    if (m_wake) m_wake();
}

uint64_t BenchRunner::start(BenchOptions opt) {
    m_worker.cancel();
    m_worker.join();
    const uint64_t id = m_nextId++;
    const int total = int(opt.accels.size() * opt.threads.size()) * (1 + std::max(opt.repeat, 0));
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_status = BenchStatus{};
        m_status.state = BenchState::Running;
        m_status.id = id;
        m_status.runsTotal = total;
        m_status.message = "starting";
    }
    auto held = std::make_shared<BenchOptions>(std::move(opt));
    m_worker.start([this, held](const std::atomic<bool>& cancel) {
        BenchOptions& opt = *held;
        // runBench reports after every run; throwing there stops it between runs.
        opt.progress = [this, &cancel](const std::string& line) {
            set([&](BenchStatus& s) {
                ++s.runsDone;
                s.message = line;
            });
            if (cancel.load()) throw Error("bench: cancelled");
        };
        try {
            auto report = std::make_shared<const BenchReport>(runBench(opt));
            set([&](BenchStatus& s) {
                s.state = BenchState::Done;
                s.message = "done";
                s.report = report;
            });
        } catch (const std::exception& e) {
            const bool cancelled = cancel.load();
            std::string what = e.what();
            set([&](BenchStatus& s) {
                s.state = cancelled ? BenchState::Cancelled : BenchState::Failed;
                s.message = cancelled ? "cancelled" : what;
            });
        }
        opt.graph = nullptr;  // the copy goes on this thread
    });
    return id;
}

bool BenchRunner::wait(double timeoutSeconds) {
    auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeoutSeconds);
    while (running()) {
        if (std::chrono::steady_clock::now() > until) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    m_worker.join();
    return true;
}

BenchStatus BenchRunner::status() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_status;
}

bool BenchRunner::running() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_status.state == BenchState::Running;
}

}  // namespace specula::gui
