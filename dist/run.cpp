#include "dist/run.h"

#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "core/base/error.h"

namespace specula::dist {

int runRanks(const char* verb, const std::function<int(Session&)>& body) {
    Comm& comm = Comm::world();
    Session session(comm, verb);
    int code = body(session);
    if (!comm.finalize()) exitRank(code);  // a rank was lost: MPI_Finalize could wait on it
    return code;
}

}  // namespace specula::dist
