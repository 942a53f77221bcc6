#include "app/gui/sweep_runner.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>

namespace specula::gui {

const char* toString(SweepState s) {
    switch (s) {
    case SweepState::Idle: return "idle";
    case SweepState::Running: return "running";
    case SweepState::Done: return "done";
    case SweepState::Cancelled: return "cancelled";
    case SweepState::Failed: return "failed";
    }
    return "?";
}

SweepRunner::~SweepRunner() {
    cancel();
    join();
}

void SweepRunner::join() {
    if (m_thread.joinable()) m_thread.join();
}

void SweepRunner::set(const std::function<void(SweepStatus&)>& f) {
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        f(m_status);
    }
    if (m_wake) m_wake();
}

uint64_t SweepRunner::start(SweepOptions opt) {
    cancel();
    join();
    m_cancel = false;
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
    m_thread = std::thread([this, opt = std::move(opt)]() mutable {
        // Like the render thread (SPECULA_RENDER_NICE): leave the UI thread
        // the CPU; the sweep's pool workers inherit the priority.
        int nice = 5;
        if (const char* e = std::getenv("SPECULA_RENDER_NICE")) nice = std::atoi(e);
        if (nice > 0) setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), nice > 19 ? 19 : nice);
        try {
            auto result = std::make_shared<const SweepResult>(runSweep(
                opt, [this](const std::string& line) { set([&](SweepStatus& s) { s.message = line; }); },
                &m_cancel));
            set([&](SweepStatus& s) {
                s.state = SweepState::Done;
                s.message = "done";
                s.result = result;
            });
        } catch (const std::exception& e) {
            const bool cancelled = m_cancel.load();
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

void SweepRunner::cancel() { m_cancel = true; }

void SweepRunner::reset() {
    cancel();
    join();
    std::lock_guard<std::mutex> lock(m_mutex);
    m_status = SweepStatus{};
}

bool SweepRunner::wait(double timeoutSeconds) {
    auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeoutSeconds);
    while (running()) {
        if (std::chrono::steady_clock::now() > until) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    join();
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
