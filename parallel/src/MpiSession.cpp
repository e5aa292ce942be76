#include "tsfsl/parallel/MpiSession.hpp"

#include <cstdio>
#include <mpi.h>
#include <stdexcept>
#include <string>

namespace tsfsl::parallel {

MpiSession::MpiSession(int& argc, char**& argv) {
    int provided = 0;
    if (MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
        throw std::runtime_error("MPI_Init_thread failed");
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    if (rank_ != 0) {
        if (!std::freopen("/dev/null", "w", stdout) || !std::freopen("/dev/null", "w", stderr))
            throw std::runtime_error("cannot quieten rank " + std::to_string(rank_));
    }
}

MpiSession::~MpiSession() {
    MPI_Finalize();
}

} // namespace tsfsl::parallel
