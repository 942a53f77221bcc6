#pragma once
/// How a distributed verb starts and ends on every rank (dist/run.cpp).
#include <functional>

#include "dist/session.h"

namespace specula::dist {

/// Runs `body` on this rank with a session over the MPI job, then
/// MPI_Finalize, and returns its exit code. Workers that rank 0 stops, or
/// that lose rank 0, end inside (exitRank); after a run that lost a rank
/// every survivor ends by exitRank with that code, without MPI_Finalize
/// (Comm::finalize).
int runRanks(const char* verb, const std::function<int(Session&)>& body);

}  // namespace specula::dist
