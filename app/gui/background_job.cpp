#include "app/gui/background_job.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>

namespace specula::gui {

void lowerWorkerPriority() {
    int nice = 5;
    if (const char* e = std::getenv("SPECULA_RENDER_NICE")) nice = std::atoi(e);
    if (nice > 0) setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), std::min(nice, 19));
}

const char* toString(JobState s) {
    switch (s) {
        case JobState::Idle:
            return "idle";
        case JobState::Running:
            return "running";
        case JobState::Done:
            return "done";
        case JobState::Cancelled:
            return "cancelled";
        case JobState::Failed:
            return "failed";
    }
    return "?";
}

BackgroundJob::~BackgroundJob() {
    cancel();
    join();
}

void BackgroundJob::join() {
    if (m_thread.joinable()) m_thread.join();
}

void BackgroundJob::start(std::function<void(const std::atomic<bool>& cancel)> work) {
    cancel();
    join();
    m_cancel = false;
    m_thread = std::thread([this, work = std::move(work)] {
        lowerWorkerPriority();
        work(m_cancel);
    });
}

}  // namespace specula::gui
