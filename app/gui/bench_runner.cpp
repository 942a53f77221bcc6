#include "app/gui/bench_runner.h"

#include <algorithm>

#include "core/base/error.h"

namespace specula::gui {

uint64_t BenchRunner::start(BenchOptions opt) {
    const int total = int(opt.accels.size() * opt.threads.size()) * (1 + std::max(opt.repeat, 0));
    const uint64_t id = begin([&](BenchStatus& s) { s.runsTotal = total; });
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
            fail(cancel, e);
        }
        opt.graph = nullptr;  // the copy goes on this thread
    });
    return id;
}

}  // namespace specula::gui
