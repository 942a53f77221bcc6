#include "dist/session.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "core/base/error.h"
#include "core/base/thread_pool.h"
#include "core/render/renderer.h"
#include "dist/wire.h"

namespace specula::dist {

namespace {

enum Tag : int {
    kHeartbeat = 1,
    kReady = 2,
    kAbort = 3,
    kRequest = 4,
    kAssign = 5,
    kResult = 6,
    kDone = 7,
    kFinal = 8,
    kFinish = 9,
    kItemError = 10,
};

/// The most items one guided answer hands out: a slow rank then holds at
/// most this many when the queue runs dry (the frame's tail).
constexpr int64_t kGuidedCap = 64;

/// How long the main thread sleeps when a poll found nothing: 1 ms, hidden
/// behind the half hand-out a worker still holds when it asks again, and
/// few enough wake-ups (1000/s) to cost the slots about 1% of a core.
void idlePause() {
    usleep(1000);
}

std::string errorText(const std::exception_ptr& e) {
    try {
        std::rethrow_exception(e);
    } catch (const std::exception& x) {
        return x.what();
    } catch (...) {
        return "unknown error";
    }
}

/// Items waiting for a slot, the results the slots produced, and the slots' figures.
struct SlotState {
    std::mutex mu;
    std::condition_variable wake;
    std::deque<size_t> inbox;  // rank 0: the queue itself
    std::deque<std::pair<size_t, std::string>> outbox;
    int running = 0;
    bool stop = false;
    std::exception_ptr error;
    size_t errorItem = 0;
    double busy = 0, idle = 0;
    uint64_t taken = 0;
};

/// The slot threads of one rank for one phase.
class Slots {
public:
    Slots(SlotState& st, const QueueJob& job, int rank, int queue, const std::function<void(size_t)>& onTake,
          const std::atomic<uint64_t>& delivered)
        : m_st(st) {
        for (int s = 0; s < std::max(1, job.slots); ++s)
            m_threads.emplace_back([&st, &job, rank, queue, s, onTake, &delivered] {
                setFlushDenormals();  // as the thread pool's workers, so pixels match bit for bit
                std::unique_lock<std::mutex> lk(st.mu);
                for (;;) {
                    double w0 = nowSeconds();
                    st.wake.wait(lk, [&] { return st.stop || (!st.inbox.empty() && !st.error); });
                    st.idle += nowSeconds() - w0;
                    if (st.stop) break;
                    size_t item = st.inbox.front();
                    st.inbox.pop_front();
                    ++st.running;
                    ++st.taken;
                    if (onTake) onTake(item);
                    testKillPoint(rank, queue, delivered.load());
                    lk.unlock();
                    double t0 = nowSeconds();
                    std::string result;
                    std::exception_ptr err;
                    try {
                        result = job.run(item, s);
                    } catch (...) {
                        err = std::current_exception();
                    }
                    double t1 = nowSeconds();
                    lk.lock();
                    st.busy += t1 - t0;
                    --st.running;
                    if (err) {
                        if (!st.error) {
                            st.error = err;
                            st.errorItem = item;
                        }
                    } else {
                        st.outbox.emplace_back(item, std::move(result));
                    }
                }
            });
    }
    void stop() {
        SlotState& st = m_st;
        {
            std::lock_guard<std::mutex> lk(st.mu);
            st.stop = true;
        }
        st.wake.notify_all();
        for (auto& t : m_threads) t.join();
        m_threads.clear();
    }
    /// On an exception path: the slots finish their item and end before the
    /// state they wait on goes away.
    ~Slots() { stop(); }

private:
    SlotState& m_st;
    std::vector<std::thread> m_threads;
};

/// Messages handled before the loop around them sends its heartbeats and
/// checks the timeouts again: a flood from one rank never silences a rank.
constexpr int kMessagesPerRound = 64;

double envSeconds(const char* name, double fallback) {
    const char* v = std::getenv(name);
    if (!v || !*v) return fallback;
    char* end = nullptr;
    double d = std::strtod(v, &end);
    return end && *end == '\0' && d > 0 ? d : fallback;
}

}  // namespace

void printLine(const std::string& line) {
    const std::string text = line.empty() || line.back() != '\n' ? line + "\n" : line;
    std::cerr.flush();
    for (size_t at = 0; at < text.size();) {
        const ssize_t n = ::write(STDERR_FILENO, text.data() + at, text.size() - at);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return;
        at += size_t(n);
    }
}

void exitRank(int code) {
    std::cout.flush();
    std::cerr.flush();
    std::_Exit(code);
}

void testKillPoint(int rank, int queue, uint64_t delivered) {
    static const char* who = std::getenv("SPECULA_DIST_TEST_SIGKILL_RANK");
    if (!who || std::atoi(who) != rank) return;
    static const char* which = std::getenv("SPECULA_DIST_TEST_SIGKILL_QUEUE");
    if (which && std::atoi(which) != queue) return;
    static const char* after = std::getenv("SPECULA_DIST_TEST_SIGKILL_AFTER");
    uint64_t n = after ? uint64_t(std::atoll(after)) : 1;
    if (delivered >= n) {
        printLine("rank " + std::to_string(rank) + ": SPECULA_DIST_TEST_SIGKILL_RANK: killing myself (SIGKILL) after " +
                  std::to_string(delivered) + " results");
        kill(getpid(), SIGKILL);
    }
}

Session::Session(Comm& comm, std::string verb)
    : m_comm(comm),
      m_verb(std::move(verb)),
      m_timeout(envSeconds("SPECULA_DIST_TIMEOUT", 10)),
      m_lastHeard(size_t(comm.size()), nowSeconds()),
      m_lost(size_t(comm.size()), false) {
    m_lastFromRoot = m_lastBeat = nowSeconds();
}

void Session::stashRequest(const Message& m) {
    Reader rd(m.bytes);
    int32_t p = rd.get<int32_t>(), k = rd.get<int32_t>();
    if (p > m_phase) m_early.emplace_back(p, m.source, k);
}

void Session::heartbeat(double now) {
    if (now - m_lastBeat < m_beat) return;
    m_lastBeat = now;
    if (isRoot()) {
        for (int r = 1; r < size(); ++r)
            if (!m_lost[size_t(r)]) m_comm.send(r, kHeartbeat, {});
    } else {
        m_comm.send(0, kHeartbeat, {});
    }
}

void Session::checkRootAlive(double now) {
    if (now - m_lastFromRoot <= m_timeout) return;
    std::ostringstream line;
    line << "specula " << m_verb << ": rank " << rank() << " on " << m_comm.host() << ": rank 0 has sent nothing for "
         << m_timeout << " s (it died or hangs); stopping";
    printLine(line.str());
    exitRank(1);
}

void Session::declareLost(int r, const std::string& why) {
    m_lost[size_t(r)] = true;
    m_comm.markDead(r);
    printLine("specula " + m_verb + ": rank " + std::to_string(r) + " " + why + "; going on without it");
}

void Session::abortAll(const std::string& message) {
    // The one message of the run, printed before the workers are told to
    // stop: the launcher may kill this rank as soon as they exit.
    printLine("specula " + m_verb + ": error: " + message);
    for (int r = 1; r < size(); ++r)
        if (!m_lost[size_t(r)]) m_comm.send(r, kAbort, message);
    for (int i = 0; i < 200; ++i) {  // let the aborts leave (bounded)
        m_comm.progress();
        usleep(1000);
    }
    exitRank(1);
}

std::vector<RankReady> Session::prepare(const std::function<std::string()>& fn) {
    ++m_phase;
    RankReady mine;
    std::atomic<bool> finished{false};
    std::thread worker([&] {
        try {
            mine.info = fn();
            mine.ok = true;
        } catch (...) {
            mine.error = errorText(std::current_exception());
        }
        finished = true;
    });
    struct Joiner {
        std::thread& t;
        ~Joiner() {
            if (t.joinable()) t.detach();
        }
    } joiner{worker};
    std::vector<RankReady> all(static_cast<size_t>(size()));
    std::vector<std::string> hosts(static_cast<size_t>(size()));
    std::vector<bool> reported(static_cast<size_t>(size()), false);
    hosts[0] = m_comm.host();
    bool sent = false;
    Message m;
    for (;;) {
        bool any = false;
        for (int k = 0; k < kMessagesPerRound && m_comm.poll(m); ++k) {
            any = true;
            double now = nowSeconds();
            if (isRoot()) {
                m_lastHeard[size_t(m.source)] = now;
                if (m.tag == kRequest) stashRequest(m);
                if (m.tag == kReady && !m_lost[size_t(m.source)]) {
                    Reader rd(m.bytes);
                    RankReady rr;
                    rr.ok = rd.get<uint8_t>() != 0;
                    rr.error = rd.str();
                    rr.info = rd.str();
                    hosts[size_t(m.source)] = rd.str();
                    all[size_t(m.source)] = rr;
                    reported[size_t(m.source)] = true;
                }
            } else if (m.source == 0) {
                m_lastFromRoot = now;
                if (m.tag == kAbort) exitRank(1);
            }
        }
        double now = nowSeconds();
        heartbeat(now);
        if (isRoot()) {
            for (int r = 1; r < size(); ++r)
                if (!m_lost[size_t(r)] && !reported[size_t(r)] && now - m_lastHeard[size_t(r)] > m_timeout)
                    declareLost(r, "sent nothing while preparing");
            bool everyone = finished;
            for (int r = 1; r < size(); ++r) everyone = everyone && (reported[size_t(r)] || m_lost[size_t(r)]);
            if (everyone) break;
        } else {
            checkRootAlive(now);
            if (finished && !sent) {
                worker.join();
                sent = true;
                m_comm.send(0, kReady,
                            Writer().put(uint8_t(mine.ok)).str(mine.error).str(mine.info).str(m_comm.host()).take());
                if (mine.ok) return {mine};
            }
        }
        if (!any) idlePause();
    }
    worker.join();
    all[0] = mine;
    for (int r = 0; r < size(); ++r)
        if (!m_lost[size_t(r)] && !all[size_t(r)].ok) {
            std::string where = size() > 1 ? "rank " + std::to_string(r) + " on " + hosts[size_t(r)] + ": " : "";
            abortAll(where + all[size_t(r)].error);
        }
    for (int r = 1; r < size(); ++r)
        if (m_lost[size_t(r)]) all[size_t(r)].error = "lost while preparing";
    return all;
}

QueueOutcome Session::runQueue(const QueueJob& job) {
    ++m_phase;
    ++m_queues;
    const int phase = m_phase;
    QueueOutcome out;
    SlotState st;
    std::atomic<uint64_t> delivered{0};
    const uint64_t sent0 = m_comm.bytesSent(), received0 = m_comm.bytesReceived();
    const double t0 = nowSeconds();
    Message m;

    if (isRoot()) {
        const size_t n = job.items;
        std::vector<char> done(n, 0);
        std::vector<std::set<size_t>> held(static_cast<size_t>(size()));
        std::vector<int64_t> credit(static_cast<size_t>(size()), 0);
        for (const auto& [p, r, k] : m_early)
            if (p == phase) credit[size_t(r)] += k;
        m_early.clear();
        out.ranks.resize(static_cast<size_t>(size()));
        for (int r = 0; r < size(); ++r) {
            out.ranks[size_t(r)].rank = r;
            out.ranks[size_t(r)].lost = m_lost[size_t(r)];
        }
        out.ranks[0].host = m_comm.host();
        for (size_t i = 0; i < n; ++i) st.inbox.push_back(i);
        size_t doneCount = 0;
        const int64_t totalSlots = int64_t(std::max(1, job.slots)) * size();
        auto accept = [&](size_t item, int from, const std::string& bytes) {
            {
                std::lock_guard<std::mutex> lk(st.mu);
                held[size_t(from)].erase(item);
            }
            if (item >= n || done[item]) return;  // a late duplicate from a rank declared dead
            done[item] = 1;
            ++doneCount;
            ++out.ranks[size_t(from)].items;
            job.collect(item, from, bytes);
        };
        Slots slots(
            st, job, 0, m_queues, [&](size_t item) { held[0].insert(item); }, delivered);
        std::vector<std::pair<size_t, std::string>> local;
        std::exception_ptr rootError;
        while (doneCount < n) {
            bool any = false;
            for (int k = 0; k < kMessagesPerRound && m_comm.poll(m); ++k) {
                any = true;
                const size_t src = size_t(m.source);
                m_lastHeard[src] = nowSeconds();
                if (m_lost[src]) continue;
                Reader rd(m.bytes);
                if (m.tag == kRequest) {
                    int32_t p = rd.get<int32_t>(), k = rd.get<int32_t>();
                    if (p == phase) credit[src] += k;
                } else if (m.tag == kResult) {
                    double g0 = nowSeconds();
                    if (rd.get<int32_t>() == phase) {
                        uint64_t item = rd.get<uint64_t>();
                        accept(size_t(item), m.source, rd.str());
                    }
                    out.gatherSeconds += nowSeconds() - g0;
                } else if (m.tag == kItemError) {
                    if (rd.get<int32_t>() == phase) {
                        std::string text = rd.str();
                        slots.stop();
                        abortAll("rank " + std::to_string(m.source) + ": " + text);
                    }
                }
            }
            {
                std::lock_guard<std::mutex> lk(st.mu);
                local.assign(std::make_move_iterator(st.outbox.begin()), std::make_move_iterator(st.outbox.end()));
                st.outbox.clear();
                rootError = st.error;
            }
            if (rootError) {
                slots.stop();
                abortAll("rank 0: " + errorText(rootError));
            }
            for (auto& [item, bytes] : local) {
                accept(item, 0, bytes);
                delivered = delivered + 1;
            }
            any |= !local.empty();
            // Hand out what the workers asked for.
            for (int r = 1; r < size(); ++r) {
                if (m_lost[size_t(r)] || credit[size_t(r)] <= 0) continue;
                std::vector<uint64_t> give;
                {
                    std::lock_guard<std::mutex> lk(st.mu);
                    int64_t count = credit[size_t(r)];
                    if (job.guided)
                        count = std::max(count, std::min(kGuidedCap, int64_t(st.inbox.size()) / (4 * totalSlots)));
                    while (count-- > 0 && !st.inbox.empty()) {
                        give.push_back(st.inbox.front());
                        held[size_t(r)].insert(st.inbox.front());
                        st.inbox.pop_front();
                    }
                    credit[size_t(r)] = std::max<int64_t>(0, credit[size_t(r)] - int64_t(give.size()));
                }
                if (give.empty()) continue;
                Writer w;
                w.put(int32_t(phase)).put(uint64_t(give.size()));
                for (uint64_t g : give) w.put(g);
                m_comm.send(r, kAssign, w.take());
            }
            const double now = nowSeconds();
            heartbeat(now);
            for (int r = 1; r < size(); ++r) {
                if (m_lost[size_t(r)] || now - m_lastHeard[size_t(r)] <= m_timeout) continue;
                declareLost(r, "sent nothing for " + std::to_string(int(m_timeout)) + " s (died or hangs)");
                out.ranks[size_t(r)].lost = true;
                credit[size_t(r)] = 0;
                {
                    std::lock_guard<std::mutex> lk(st.mu);
                    // Back to the front of the queue, in their original order.
                    std::vector<size_t> back;
                    for (size_t item : held[size_t(r)])
                        if (!done[item]) back.push_back(item);
                    st.inbox.insert(st.inbox.begin(), back.begin(), back.end());
                    for (size_t item : back) out.reissued.emplace_back(item, r);
                    held[size_t(r)].clear();
                }
                st.wake.notify_all();
            }
            if (!any) idlePause();
        }
        out.wallSeconds = nowSeconds() - t0;
        slots.stop();
        out.ranks[0].busySeconds = st.busy;
        out.ranks[0].idleSeconds = st.idle;
        std::string payload = job.donePayload ? job.donePayload() : std::string();
        std::vector<bool> final(static_cast<size_t>(size()), false);
        for (int r = 1; r < size(); ++r)
            if (!m_lost[size_t(r)]) m_comm.send(r, kDone, Writer().put(int32_t(phase)).str(payload).take());
        for (;;) {
            bool everyone = true;
            for (int r = 1; r < size(); ++r) everyone = everyone && (final[size_t(r)] || m_lost[size_t(r)]);
            if (everyone) break;
            bool any = false;
            for (int k = 0; k < kMessagesPerRound && m_comm.poll(m); ++k) {
                any = true;
                const size_t src = size_t(m.source);
                m_lastHeard[src] = nowSeconds();
                if (m_lost[src]) continue;
                if (m.tag == kRequest) {
                    stashRequest(m);  // a worker already in the next phase
                    continue;
                }
                if (m.tag != kFinal) continue;
                Reader rd(m.bytes);
                if (rd.get<int32_t>() != phase) continue;
                RankQueueFigures& f = out.ranks[src];
                f.host = rd.str();
                f.busySeconds = rd.get<double>();
                f.idleSeconds = rd.get<double>();
                f.requestSeconds = rd.get<double>();
                f.requests = rd.get<uint64_t>();
                final[src] = true;
            }
            const double now = nowSeconds();
            heartbeat(now);
            for (int r = 1; r < size(); ++r)
                if (!m_lost[size_t(r)] && !final[size_t(r)] && now - m_lastHeard[size_t(r)] > m_timeout) {
                    declareLost(r, "sent nothing after the last item");
                    out.ranks[size_t(r)].lost = true;
                }
            if (!any) idlePause();
        }
        out.bytesMoved = (m_comm.bytesSent() - sent0) + (m_comm.bytesReceived() - received0);
        return out;
    }

    // A worker: ask for items, run them on the slots, send the results back.
    Slots slots(st, job, rank(), m_queues, {}, delivered);
    int64_t requested = 0, lastAssigned = 0;
    double askedAt = -1;
    RankQueueFigures mine;
    const int64_t want = std::max(1, job.slots) + std::max(0, job.prefetch);
    bool finished = false;
    std::vector<std::pair<size_t, std::string>> local;
    std::exception_ptr slotError;
    while (!finished) {
        bool any = false;
        for (int k = 0; k < kMessagesPerRound && m_comm.poll(m); ++k) {
            any = true;
            if (m.source != 0) continue;
            m_lastFromRoot = nowSeconds();
            Reader rd(m.bytes);
            if (m.tag == kAbort) {
                slots.stop();
                exitRank(1);
            }
            if (m.tag == kAssign) {
                if (rd.get<int32_t>() != phase) continue;
                uint64_t k = rd.get<uint64_t>();
                {
                    std::lock_guard<std::mutex> lk(st.mu);
                    for (uint64_t i = 0; i < k; ++i) st.inbox.push_back(size_t(rd.get<uint64_t>()));
                }
                st.wake.notify_all();
                requested = std::max<int64_t>(0, requested - int64_t(k));
                lastAssigned = int64_t(k);  // guided: may be more than asked
                if (askedAt >= 0) {
                    mine.requestSeconds += m_lastFromRoot - askedAt;
                    ++mine.requests;
                }
                askedAt = requested > 0 ? m_lastFromRoot : -1;
            } else if (m.tag == kDone) {
                if (rd.get<int32_t>() != phase) continue;
                out.payload = rd.str();
                finished = true;
                break;
            }
        }
        if (finished) break;
        int64_t outstanding = 0;
        {
            std::lock_guard<std::mutex> lk(st.mu);
            local.assign(std::make_move_iterator(st.outbox.begin()), std::make_move_iterator(st.outbox.end()));
            st.outbox.clear();
            outstanding = int64_t(st.inbox.size()) + st.running;
            slotError = st.error;
        }
        for (auto& [item, bytes] : local) {
            m_comm.send(0, kResult, Writer().put(int32_t(phase)).put(uint64_t(item)).str(bytes).take());
            delivered = delivered + 1;
        }
        any |= !local.empty();
        if (slotError) {
            std::string text = errorText(slotError);
            m_comm.send(0, kItemError, Writer().put(int32_t(phase)).str(text).take());
            slots.stop();
            // Rank 0 prints the message and stops everyone; wait for that, boundedly.
            double w0 = nowSeconds();
            while (nowSeconds() - w0 < m_timeout) {
                if (m_comm.poll(m) && m.source == 0 && m.tag == kAbort) break;
                idlePause();
            }
            exitRank(1);
        }
        // Ask again while half of the last hand-out is still in hand, so the
        // round trip is hidden behind those items.
        const int64_t low = std::max(want, lastAssigned / 2);
        if (outstanding + requested < low) {
            int32_t ask = int32_t(low - outstanding - requested);
            m_comm.send(0, kRequest, Writer().put(int32_t(phase)).put(ask).take());
            if (requested == 0) askedAt = nowSeconds();
            requested += ask;
            any = true;
        }
        const double now = nowSeconds();
        heartbeat(now);
        checkRootAlive(now);
        if (!any) idlePause();
    }
    slots.stop();
    m_comm.send(0, kFinal,
                Writer()
                    .put(int32_t(phase))
                    .str(m_comm.host())
                    .put(st.busy)
                    .put(st.idle)
                    .put(mine.requestSeconds)
                    .put(mine.requests)
                    .take());
    return out;
}

void Session::finish() {
    if (isRoot()) {
        // The ranks lost, so that every survivor knows (Comm::finalize).
        Writer w;
        w.put(int32_t(std::count(m_lost.begin(), m_lost.end(), true)));
        for (int r = 1; r < size(); ++r)
            if (m_lost[size_t(r)]) w.put(int32_t(r));
        const std::string lost = w.take();
        for (int r = 1; r < size(); ++r)
            if (!m_lost[size_t(r)]) m_comm.send(r, kFinish, lost);
        return;
    }
    Message m;
    for (;;) {
        bool any = false;
        for (int k = 0; k < kMessagesPerRound && m_comm.poll(m); ++k) {
            any = true;
            if (m.source != 0) continue;
            m_lastFromRoot = nowSeconds();
            if (m.tag == kFinish) {
                Reader in(m.bytes);
                const int32_t n = in.get<int32_t>();
                for (int32_t i = 0; i < n && i < size(); ++i) {
                    const int32_t r = in.get<int32_t>();
                    if (r > 0 && r < size()) m_comm.markDead(r);
                }
                return;
            }
            if (m.tag == kAbort) exitRank(1);
        }
        const double now = nowSeconds();
        heartbeat(now);
        checkRootAlive(now);
        if (!any) idlePause();
    }
}

}  // namespace specula::dist
