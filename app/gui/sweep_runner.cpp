#include "app/gui/sweep_runner.h"

#include <chrono>
#include <thread>

namespace specula::gui {

const char* toString(SweepState s) {
    switch (s) {
        case SweepState::Idle:
            return "idle";
        case SweepState::Running:
            return "running";
        case SweepState::Done:
            return "done";
        case SweepState::Cancelled:
            return "cancelled";
        case SweepState::Failed:
            return "failed";
    }
    return "?";
}

SweepRunner::~SweepRunner() {
    m_worker.cancel();
    m_worker.join();
}

void SweepRunner::set(const std::function<void(SweepStatus&)>& f) {
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        f(m_status);
    }
    if (m_wake) m_wake();
}

uint64_t SweepRunner::start(SweepOptions opt) {
    m_worker.cancel();
    m_worker.join();
    const uint64_t id = m_nextId++;
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_status = SweepStatus{};
        m_status.state = SweepState::Running;
        m_status.id = id;
        m_status.message = "starting";
    }
    opt.onRender = [this](int done, int total) {
        set([&](SweepStatus& s) {
            s.rendersDone = done;
            s.rendersTotal = total;
        });
    };
    // The options move into a shared holder: BackgroundJob takes a copyable function.
    auto held = std::make_shared<SweepOptions>(std::move(opt));
    m_worker.start([this, held](const std::atomic<bool>& cancel) {
        SweepOptions& opt = *held;
        try {
            auto result = std::make_shared<const SweepResult>(runSweep(
                opt, [this](const std::string& line) { set([&](SweepStatus& s) { s.message = line; }); }, &cancel));
            set([&](SweepStatus& s) {
                s.state = SweepState::Done;
                s.message = "done";
                s.result = result;
            });
        } catch (const std::exception& e) {
            const bool cancelled = cancel.load();
            std::string what = e.what();
            set([&](SweepStatus& s) {
                s.state = cancelled ? SweepState::Cancelled : SweepState::Failed;
                s.message = cancelled ? "cancelled" : what;
            });
        }
        opt.graph = nullptr;  // the copy goes on this thread; it never had GL objects
    });
    return id;
}

void SweepRunner::cancel() {
    m_worker.cancel();
}

void SweepRunner::reset() {
    m_worker.cancel();
    m_worker.join();
    std::lock_guard<std::mutex> lock(m_mutex);
    m_status = SweepStatus{};
}

bool SweepRunner::wait(double timeoutSeconds) {
    auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeoutSeconds);
    while (running()) {
        if (std::chrono::steady_clock::now() > until) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    m_worker.join();
    return true;
}

SweepStatus SweepRunner::status() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_status;
}

bool SweepRunner::running() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_status.state == SweepState::Running;
}

}  // namespace specula::gui
