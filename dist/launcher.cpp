// What the launcher (mpirun, srun) tells a process through its environment,
// read the same way with or without MPI in the build: a build without it can
// then say that it was started as one of several ranks.
#include <cstdlib>

#include "dist/comm.h"

namespace specula::dist {

bool launchedWithRanks() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS"})
        if (const char* s = std::getenv(v))
            if (std::atoi(s) > 1) return true;
    return false;
}

int launcherRank() {
    for (const char* v : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"})
        if (const char* s = std::getenv(v)) return std::atoi(s);
    return -1;
}

}  // namespace specula::dist
