# tools/mpi/: qloss-mpi, the data-parallel `qloss train` over MPI (QLOSS_MPI, top-level CMakeLists.txt).
# Linked dynamically: Open MPI is a set of shared libraries that dlopen their transports and
# launchers at run time (Debian ships no static libmpi), so this binary needs libopenmpi3 (and
# libgomp) on every machine it runs on, where `qloss` stays one static file.
# qloss_mpi_comm: the communicator alone (mpi_comm.h), for qloss-mpi and tests/tools/mpi_sum_check.cpp.
add_library(qloss_mpi_comm STATIC mpi_comm.cpp)
target_link_libraries(qloss_mpi_comm PUBLIC qloss_nn MPI::MPI_CXX)
add_executable(qloss-mpi mpi_main.cpp)
target_link_libraries(qloss-mpi PRIVATE qloss_tools qloss_mpi_comm)
set_target_properties(qloss-mpi PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
