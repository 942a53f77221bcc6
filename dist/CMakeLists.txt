# The distributed runs over MPI (frames over tiles, sweep rows over ranks):
# not engine code. It may use the engine and eval/; nothing below it includes
# it. Built over MPI when mpi.h is found, else with comm_none.cpp, whose
# distributed runs stop with a message; every other path works either way.
# Only MPI's C API is called (from C++, hence the CXX component).
find_package(MPI COMPONENTS CXX QUIET)
set(SPECULA_DIST_SOURCES bench_dist.cpp frame.cpp launcher.cpp render_dist.cpp run.cpp session.cpp sweep_dist.cpp)
if(MPI_CXX_FOUND)
  add_library(specula_dist STATIC ${SPECULA_DIST_SOURCES} comm_mpi.cpp)
  target_link_libraries(specula_dist PUBLIC specula_eval specula_core PRIVATE MPI::MPI_CXX)
  message(STATUS "Specula: MPI found (${MPI_CXX_LIBRARIES}): --distributed is built")
else()
  add_library(specula_dist STATIC ${SPECULA_DIST_SOURCES} comm_none.cpp)
  target_link_libraries(specula_dist PUBLIC specula_eval specula_core)
  message(STATUS "Specula: no MPI found: --distributed will say so")
endif()
target_link_libraries(specula_dist PRIVATE Threads::Threads)
set(SPECULA_HAVE_MPI ${MPI_CXX_FOUND} PARENT_SCOPE)
