#include "MpiExchange.hpp"

#include <algorithm>
#include <mpi.h>
#include <stdexcept>

namespace tsfsl::parallel::detail {
namespace {

constexpr std::size_t kPiece = std::size_t{1} << 30;

void sendPieces(const std::byte* data, std::size_t n, int to, int tag) {
    for (std::size_t at = 0; at < n; at += kPiece)
        MPI_Send(data + at, static_cast<int>(std::min(kPiece, n - at)), MPI_BYTE, to, tag,
                 MPI_COMM_WORLD);
}

void receivePieces(std::byte* data, std::size_t n, int from, int tag) {
    for (std::size_t at = 0; at < n; at += kPiece)
        MPI_Recv(data + at, static_cast<int>(std::min(kPiece, n - at)), MPI_BYTE, from, tag,
                 MPI_COMM_WORLD, MPI_STATUS_IGNORE);
}

} // namespace

int worldRank() {
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
}

int worldSize() {
    int s = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &s);
    return s;
}

std::vector<Bytes> exchange(std::vector<Bytes> out) {
    const int n = worldSize(), me = worldRank();
    if (out.size() != static_cast<std::size_t>(n))
        throw std::invalid_argument("exchange: one buffer per rank expected");
    std::vector<std::uint64_t> sizes(out.size()), inSizes(out.size());
    for (std::size_t r = 0; r < out.size(); ++r)
        sizes[r] = out[r].size();
    MPI_Alltoall(sizes.data(), 1, MPI_UINT64_T, inSizes.data(), 1, MPI_UINT64_T, MPI_COMM_WORLD);
    std::vector<Bytes> in(out.size());
    in[static_cast<std::size_t>(me)] = std::move(out[static_cast<std::size_t>(me)]);
    // pairwise rounds: in round k, send to me + k and receive from me - k (no deadlock: each
    // message is received by a posted MPI_Irecv before the blocking sends)
    for (int k = 1; k < n; ++k) {
        const int to = (me + k) % n, from = (me - k + n) % n;
        Bytes& dst = in[static_cast<std::size_t>(from)];
        dst.resize(inSizes[static_cast<std::size_t>(from)]);
        const Bytes& src = out[static_cast<std::size_t>(to)];
        std::vector<MPI_Request> requests;
        for (std::size_t at = 0; at < dst.size(); at += kPiece) {
            requests.emplace_back();
            MPI_Irecv(dst.data() + at, static_cast<int>(std::min(kPiece, dst.size() - at)),
                      MPI_BYTE, from, k, MPI_COMM_WORLD, &requests.back());
        }
        sendPieces(src.data(), src.size(), to, k);
        MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
        Bytes().swap(out[static_cast<std::size_t>(to)]);
    }
    return in;
}

std::vector<Bytes> gatherToRoot(const Bytes& mine) {
    const int n = worldSize(), me = worldRank();
    std::vector<Bytes> all;
    if (me != 0) {
        send(mine, 0);
        return all;
    }
    all.resize(static_cast<std::size_t>(n));
    all[0] = mine;
    for (int r = 1; r < n; ++r)
        all[static_cast<std::size_t>(r)] = receive(r);
    return all;
}

void broadcast(Bytes& b) {
    std::uint64_t size = b.size();
    MPI_Bcast(&size, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
    b.resize(size);
    for (std::size_t at = 0; at < size; at += kPiece)
        MPI_Bcast(b.data() + at, static_cast<int>(std::min(kPiece, size - at)), MPI_BYTE, 0,
                  MPI_COMM_WORLD);
}

void send(const Bytes& b, int to) {
    const std::uint64_t size = b.size();
    MPI_Send(&size, 1, MPI_UINT64_T, to, 0, MPI_COMM_WORLD);
    sendPieces(b.data(), b.size(), to, 1);
}

Bytes receive(int from) {
    std::uint64_t size = 0;
    MPI_Recv(&size, 1, MPI_UINT64_T, from, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    Bytes b(size);
    receivePieces(b.data(), b.size(), from, 1);
    return b;
}

std::int64_t sumOf(std::int64_t v) {
    std::int64_t s = 0;
    MPI_Allreduce(&v, &s, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
    return s;
}

std::int64_t maxOf(std::int64_t v) {
    std::int64_t s = 0;
    MPI_Allreduce(&v, &s, 1, MPI_INT64_T, MPI_MAX, MPI_COMM_WORLD);
    return s;
}

double maxOf(double v) {
    double s = 0;
    MPI_Allreduce(&v, &s, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    return s;
}

void minMaxOf(double lo[3], double hi[3]) {
    MPI_Allreduce(MPI_IN_PLACE, lo, 3, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
    MPI_Allreduce(MPI_IN_PLACE, hi, 3, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
}

void agree(std::exception_ptr error) {
    const int me = worldRank(), n = worldSize();
    int mine = error ? me : n, first = n;
    MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (first == n) return;
    std::string what;
    if (me == first) {
        try {
            std::rethrow_exception(error);
        } catch (const std::exception& e) {
            what = e.what();
        } catch (...) {
            what = "unknown error";
        }
    }
    int size = static_cast<int>(what.size());
    MPI_Bcast(&size, 1, MPI_INT, first, MPI_COMM_WORLD);
    what.resize(static_cast<std::size_t>(size));
    MPI_Bcast(what.data(), size, MPI_CHAR, first, MPI_COMM_WORLD);
    if (me == first) std::rethrow_exception(error);
    throw std::runtime_error(what);
}

} // namespace tsfsl::parallel::detail
