// The message layer of a build without MPI: one rank, and a distributed run
// is refused with a message.
#include <cstdlib>

#include "core/base/error.h"
#include "dist/comm.h"

namespace specula::dist {

bool haveMpi() {
    return false;
}

struct Comm::Impl {};

Comm::Comm() {
    throw Error(
        "this build has no MPI (mpi.h was not found when it was configured): install Open MPI "
        "(libopenmpi-dev, openmpi-bin) and configure again, or run without --distributed");
}

Comm& Comm::world() {
    static Comm c;
    return c;
}

void Comm::send(int, int, std::string) {}
bool Comm::poll(Message&) {
    return false;
}
void Comm::progress() {}
void Comm::markDead(int) {}
bool Comm::finalize() {
    return true;
}

}  // namespace specula::dist
