#pragma once
/// The message layer under the distributed runs: MPI point-to-point messages
/// of bytes, only ever nonblocking probes, receives and sends, so no rank waits forever
/// on one that died (docs/distributed.md). Only the process's main thread
/// calls it (MPI_THREAD_FUNNELED). Built over MPI when the build found mpi.h
/// (comm_mpi.cpp), else comm_none.cpp, whose world has one rank and refuses
/// a distributed run with a message.
#include <cstdint>
#include <string>

namespace specula::dist {

/// True when this build has MPI.
bool haveMpi();
/// True when the process was started by an MPI launcher with more than one
/// rank (Open MPI's, MPICH's or Slurm's environment says so); MPI itself is
/// not started by asking.
bool launchedWithRanks();

/// This process's rank as the launcher's environment gives it, -1 when none.
/// Errors found before the ranks talk (a bad flag, the same on every rank)
/// are printed by rank 0 only.
int launcherRank();

struct Message {
    int source = -1, tag = 0;
    std::string bytes;
};

class Comm {
public:
    /// Starts MPI on first use (throws specula::Error without MPI).
    static Comm& world();
    int rank() const { return m_rank; }
    int size() const { return m_size; }
    /// This host's name.
    const std::string& host() const { return m_host; }
    /// Queues `bytes` for `dest`; the buffer is kept until MPI is done with it.
    void send(int dest, int tag, std::string bytes);
    /// A message that has arrived from anyone, if any; never blocks.
    bool poll(Message& out);
    /// Finishes what was sent where the peer is alive; forgets sends to ranks
    /// marked dead. Never blocks.
    void progress();
    /// Stops sending to `rank` (its pending sends are abandoned).
    void markDead(int rank);
    /// Bytes sent and received by this rank so far.
    uint64_t bytesSent() const { return m_sent; }
    uint64_t bytesReceived() const { return m_received; }
    /// MPI_Finalize (after the last message); safe to call twice. Returns
    /// false, and leaves MPI as it is, once a rank has been marked dead:
    /// Open MPI's finalize waits on every rank of the job, the dead one
    /// included, and under --enable-recovery it did not always return (about
    /// one run in three under load, docs/distributed.md); such a process
    /// leaves by exitRank instead, which the launcher accepts under recovery.
    bool finalize();

private:
    Comm();
    int m_rank = 0, m_size = 1;
    std::string m_host;
    uint64_t m_sent = 0, m_received = 0;
    struct Impl;
    Impl* m_impl = nullptr;
};

}  // namespace specula::dist
