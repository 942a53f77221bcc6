// The message layer over MPI (built when the build found mpi.h).
#include <mpi.h>
#include <unistd.h>

#include <cstdlib>
#include <list>
#include <set>

#include "core/base/error.h"
#include "dist/comm.h"

namespace specula::dist {

bool haveMpi() {
    return true;
}

struct Comm::Impl {
    struct Pending {
        int dest;
        std::string bytes;
        MPI_Request request;
    };
    std::list<Pending> pending;  // a list: the buffers must not move while MPI holds them
    /// The front: a probed message still arriving while its request is set
    /// (MPI sets a completed one to MPI_REQUEST_NULL). Behind it, those whose
    /// sender died before the end: MPI may still write into their buffers,
    /// so they are kept, never freed or moved.
    struct Receiving {
        int source = -1, tag = 0;
        std::string bytes;
        MPI_Request request = MPI_REQUEST_NULL;
    };
    std::list<Receiving> receiving = std::list<Receiving>(1);
    std::set<int> dead;
    bool finalized = false;
    bool receivingActive() const { return receiving.front().request != MPI_REQUEST_NULL; }
    /// Gives up the message being received (its sender is dead).
    void abandon() {
        if (receivingActive()) receiving.emplace_front();  // the abandoned one stays behind it, untouched
    }
};

Comm::Comm() : m_impl(new Impl) {
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (!initialized) {
        int provided = 0;
        if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
            throw Error("MPI could not be started");
    }
    // Errors come back as codes instead of aborting the job: a dead peer is
    // then handled by the heartbeat timeouts of the work queue.
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    MPI_Comm_rank(MPI_COMM_WORLD, &m_rank);
    MPI_Comm_size(MPI_COMM_WORLD, &m_size);
    char name[256] = {};
    gethostname(name, sizeof name - 1);
    m_host = name;
}

Comm& Comm::world() {
    static Comm c;
    return c;
}

void Comm::send(int dest, int tag, std::string bytes) {
    if (m_impl->dead.count(dest)) return;
    m_sent += bytes.size();
    m_impl->pending.push_back({dest, std::move(bytes), MPI_REQUEST_NULL});
    Impl::Pending& p = m_impl->pending.back();
    if (MPI_Isend(p.bytes.data(), int(p.bytes.size()), MPI_BYTE, dest, tag, MPI_COMM_WORLD, &p.request) !=
        MPI_SUCCESS) {
        m_impl->pending.pop_back();  // the peer is gone; the queue's timeout notices
        return;
    }
    progress();
}

bool Comm::poll(Message& out) {
    progress();
    // A matched probe and a nonblocking receive: a large message arrives in
    // pieces, and a blocking MPI_Recv of one whose sender dies half-way
    // would wait forever; this one is tested again on the next poll.
    Impl::Receiving& rx = m_impl->receiving.front();
    if (!m_impl->receivingActive()) {
        int flag = 0;
        MPI_Message message;
        MPI_Status st;
        if (MPI_Improbe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &message, &st) != MPI_SUCCESS || !flag)
            return false;
        int count = 0;
        if (MPI_Get_count(&st, MPI_BYTE, &count) != MPI_SUCCESS || count < 0) count = 0;
        rx.source = st.MPI_SOURCE;
        rx.tag = st.MPI_TAG;
        rx.bytes.assign(size_t(count), '\0');
        if (MPI_Imrecv(rx.bytes.data(), count, MPI_BYTE, &message, &rx.request) != MPI_SUCCESS) {
            rx.request = MPI_REQUEST_NULL;
            return false;
        }
    }
    if (m_impl->dead.count(rx.source)) {
        m_impl->abandon();
        return false;
    }
    int done = 0;
    if (MPI_Test(&rx.request, &done, MPI_STATUS_IGNORE) != MPI_SUCCESS) {
        m_impl->abandon();  // the peer is gone; the queue's timeout notices
        return false;
    }
    if (!done) return false;
    out.source = rx.source;
    out.tag = rx.tag;
    out.bytes = std::move(rx.bytes);
    rx.bytes.clear();
    m_received += out.bytes.size();
    return true;
}

void Comm::progress() {
    for (auto it = m_impl->pending.begin(); it != m_impl->pending.end();) {
        int done = 0;
        if (m_impl->dead.count(it->dest) || MPI_Test(&it->request, &done, MPI_STATUS_IGNORE) != MPI_SUCCESS) done = 1;
        it = done ? m_impl->pending.erase(it) : std::next(it);
    }
}

void Comm::markDead(int rank) {
    m_impl->dead.insert(rank);
    if (m_impl->receiving.front().source == rank) m_impl->abandon();
    for (auto& p : m_impl->pending)
        if (p.dest == rank && p.request != MPI_REQUEST_NULL) MPI_Request_free(&p.request);
}

bool Comm::finalize() {
    if (m_impl->finalized) return true;
    m_impl->finalized = true;
    // Sends still in flight to live peers are finished first (bounded: a peer
    // that stopped reading is given a few seconds).
    for (int i = 0; i < 3000 && !m_impl->pending.empty(); ++i) {
        progress();
        usleep(1000);
    }
    if (!m_impl->dead.empty()) return false;
    MPI_Finalize();
    return true;
}

}  // namespace specula::dist
