#include "app/gui/aov_runner.h"

#include "core/render/renderer.h"
#include "core/base/thread_pool.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstdlib>

namespace specula::gui {

AovRunner::~AovRunner() { reset(); }

void AovRunner::join() {
    if (m_thread.joinable()) m_thread.join();
}

void AovRunner::reset() {
    m_cancel = true;
    join();
    std::lock_guard<std::mutex> lock(m_mutex);
    m_job = AovJob{};
    m_done.reset();
    m_error.clear();
}

uint64_t AovRunner::start(AovJob job) {
    reset();
    m_cancel = false;
    m_job = std::move(job);
    const uint64_t id = ++m_lastId;
    m_running = true;
    // The worker reads m_job, which nobody changes until it is joined.
    m_thread = std::thread([this] {
        int nice = 5;
        if (const char* e = std::getenv("SPECULA_RENDER_NICE")) nice = std::atoi(e);
        if (nice > 0) setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), nice > 19 ? 19 : nice);
        auto out = std::make_shared<AovBuffers>();
        std::string error;
        bool complete = false;
        try {
            ThreadPool pool(m_job.settings.threads);
            RenderControl control;
            control.cancel = &m_cancel;
            complete = computeAovs(*m_job.scene, *m_job.accel, m_job.settings, pool, *out, control);
        } catch (const std::exception& e) {
            error = e.what();
        }
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            if (complete) m_done = std::move(out);
            m_error = error;
        }
        m_running = false;
        if (m_wake) m_wake();
    });
    return id;
}

bool AovRunner::running() const { return m_running.load(); }

std::shared_ptr<const AovBuffers> AovRunner::take() {
    if (m_running.load()) return nullptr;
    join();
    std::lock_guard<std::mutex> lock(m_mutex);
    m_job = AovJob{};
    return std::move(m_done);
}

std::string AovRunner::error() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_error;
}

}  // namespace specula::gui
