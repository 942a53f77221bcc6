#include "app/gui/sweep_runner.h"

namespace specula::gui {

uint64_t SweepRunner::start(SweepOptions opt) {
    const uint64_t id = begin([](SweepStatus&) {});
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
            fail(cancel, e);
        }
        opt.graph = nullptr;  // the copy goes on this thread; it never had GL objects
    });
    return id;
}

}  // namespace specula::gui
