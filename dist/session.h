#pragma once
/// A run over the ranks of an MPI job: the phases every rank goes through
/// together, with rank 0 in charge. A phase is either a preparation (every
/// rank loads its scene; rank 0 learns who is ready) or a work queue (rank 0
/// hands out items on request, renders some itself, and collects the
/// results). Rank 0 never waits on one rank: it polls, and a rank silent for
/// longer than the timeout is declared dead and its unfinished items go back
/// to the queue. Workers likewise give up when rank 0 falls silent.
/// Design and protocol: docs/distributed.md.
#include <cstdint>
#include <functional>
#include <string>
#include <tuple>
#include <vector>

#include "dist/comm.h"

namespace specula::dist {

/// Ends a worker rank at once with `code` (its message, if any, already
/// printed), without MPI_Finalize, whose closing handshake would wait for a
/// rank 0 that is gone, and without waiting for its slots.
[[noreturn]] void exitRank(int code);
/// One line to stderr in one write(): ranks share the launcher's stderr,
/// and a line written piecemeal interleaves with another rank's.
void printLine(const std::string& line);

/// The outcome of the preparation on one rank.
struct RankReady {
    bool ok = false;
    std::string error;  // when !ok
    std::string info;   // the caller's figures (load, build times...), any bytes
};

struct QueueJob {
    size_t items = 0;
    int slots = 1;     // items a rank works on at once (a thread each)
    int prefetch = 0;  // items a worker asks for beyond its free slots (hides the round trip)
    /// Guided self-scheduling: a request is answered with
    /// min(64, remaining / (4 x all slots)) items (at least what was asked),
    /// so hand-outs shrink to single items as the queue empties (frames:
    /// many short tiles; rows are handed out one at a time).
    bool guided = false;
    /// Runs one item on any rank, on a slot thread; returns its result bytes.
    std::function<std::string(size_t item, int slot)> run;
    /// Rank 0, main thread: one result, as it arrives (once per item).
    std::function<void(size_t item, int rank, const std::string& result)> collect;
    /// Rank 0: bytes sent to every worker with the end of the phase (e.g. the
    /// assembled image the next phase needs); workers get them from runQueue.
    std::function<std::string()> donePayload;
};

struct RankQueueFigures {
    int rank = 0;
    std::string host;
    bool lost = false;          // died (or fell silent) during the run
    uint64_t items = 0;         // results delivered
    double busySeconds = 0;     // slots running items
    double idleSeconds = 0;     // slots waiting for an item
    double requestSeconds = 0;  // summed round trips from asking for items to getting them
    uint64_t requests = 0;
};

struct QueueOutcome {
    std::vector<RankQueueFigures> ranks;  // rank 0 only: every rank
    /// Items re-run because the rank holding them died: (item, dead rank).
    std::vector<std::pair<size_t, int>> reissued;
    double wallSeconds = 0;    // first hand-out to the last result
    double gatherSeconds = 0;  // rank 0's main thread receiving and placing results
    uint64_t bytesMoved = 0;   // every byte to and from rank 0 in this phase
    std::string payload;       // workers: donePayload's bytes
};

class Session {
public:
    /// `verb` names the command in messages ("render", "sweep").
    Session(Comm& comm, std::string verb);
    bool isRoot() const { return m_comm.rank() == 0; }
    int rank() const { return m_comm.rank(); }
    int size() const { return m_comm.size(); }
    Comm& comm() { return m_comm; }

    /// Every rank runs `prepare` (on a thread, while this one keeps up the
    /// heartbeats). On rank 0: returns every rank's outcome (a rank that
    /// never answered is marked lost); if any failed, tells the workers to
    /// stop and ends with exit code 1 after printing one line naming the first failed rank and its
    /// message. On a worker: returns its own outcome, or throws RankExit when
    /// rank 0 stops the run.
    std::vector<RankReady> prepare(const std::function<std::string()>& prepare);

    /// One work-queue phase; every rank calls it with the same job.
    QueueOutcome runQueue(const QueueJob& job);

    /// Rank 0: tells the workers the run is over and which ranks were lost
    /// (they return from finish() and exit 0). Workers: wait for that.
    void finish();

    /// Ranks declared dead so far.
    const std::vector<bool>& lost() const { return m_lost; }
    /// Seconds of silence after which a peer counts as dead
    /// (SPECULA_DIST_TIMEOUT, default 10).
    double timeout() const { return m_timeout; }

private:
    void heartbeat(double now);
    void checkRootAlive(double now);
    void declareLost(int rank, const std::string& why);
    /// Rank 0: a request for a phase not begun yet, kept for it.
    void stashRequest(const Message& m);
    /// Rank 0: prints `message` as the run's error, stops the workers, exits 1.
    [[noreturn]] void abortAll(const std::string& message);

    Comm& m_comm;
    std::string m_verb;
    int m_phase = 0;   // preparations and queues, in order
    int m_queues = 0;  // work queues so far
    double m_timeout = 10, m_beat = 0.2;
    double m_lastBeat = 0, m_lastFromRoot = 0;
    std::vector<double> m_lastHeard;
    std::vector<bool> m_lost;
    std::vector<std::tuple<int, int, int64_t>> m_early;  // (phase, rank, items) asked for ahead
};

/// Test hook, for the fault tests only (tests/distributed_test.cpp): when
/// SPECULA_DIST_TEST_SIGKILL_RANK names this rank, it kills itself with
/// SIGKILL as it takes an item in work queue SPECULA_DIST_TEST_SIGKILL_QUEUE
/// (1 = the run's first; unset: any) after delivering
/// SPECULA_DIST_TEST_SIGKILL_AFTER results (default 1), so it dies holding
/// unfinished work. Unset, it does nothing.
void testKillPoint(int rank, int queue, uint64_t delivered);

}  // namespace specula::dist
