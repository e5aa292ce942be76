// The collective steps of the distributed build, over MPI_COMM_WORLD, on byte buffers and plain
// numbers. Messages of any size: they go in pieces of at most 1 GiB (MPI counts are int).
#pragma once

#include "ByteBuffer.hpp"

#include <cstdint>
#include <exception>
#include <string>
#include <vector>

namespace tsfsl::parallel::detail {

int worldRank();
int worldSize();

// out[r]: what this rank sends rank r. Returns in[r]: what rank r sent this rank.
std::vector<Bytes> exchange(std::vector<Bytes> out);

// Every rank's `mine`, on rank 0 (elsewhere: empty).
std::vector<Bytes> gatherToRoot(const Bytes& mine);

// Rank 0's `b` on every rank.
void broadcast(Bytes& b);

void send(const Bytes& b, int to);
Bytes receive(int from);

std::int64_t sumOf(std::int64_t v);
std::int64_t maxOf(std::int64_t v);
double maxOf(double v);
void minMaxOf(double lo[3], double hi[3]); // in place: the minimum of lo, the maximum of hi

// Called by every rank after a stage: if any rank failed (`error` not null), every rank throws
// std::runtime_error with the message of the lowest failing rank, so that none waits forever
// in the next collective for one that gave up.
void agree(std::exception_ptr error);

} // namespace tsfsl::parallel::detail
