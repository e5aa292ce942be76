// MpiSession: MPI for the lifetime of a tool run (MPI_Init_thread, MPI_Finalize), over
// MPI_COMM_WORLD. MPI itself stays out of the public headers: a tool that runs on one rank
// includes nothing of it.
#pragma once

namespace tsfsl::parallel {

class MpiSession {
public:
    // Initialises MPI (funnelled threads: only the main thread calls MPI; oneTBB's workers do not).
    // Every rank but 0 then sends its standard output and error to /dev/null: the ranks decide
    // alike (errors are agreed on), so rank 0 speaks for all of them.
    MpiSession(int& argc, char**& argv);
    ~MpiSession();
    MpiSession(const MpiSession&) = delete;
    MpiSession& operator=(const MpiSession&) = delete;

    [[nodiscard]] int rank() const { return rank_; }
    [[nodiscard]] int size() const { return size_; }

private:
    int rank_ = 0, size_ = 1;
};

} // namespace tsfsl::parallel
