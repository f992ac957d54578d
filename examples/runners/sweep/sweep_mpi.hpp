#pragma once
// granlayer-sweep across MPI ranks: rank 0 decides which points are left, every rank runs its
// share, and rank 0 gathers the rows into the sweep file.
//
// Nothing finished is lost if the job dies: each rank also writes its rows, as they end, to a
// file of its own beside the sweep file (FILE.part<rank>). Once rank 0 has gathered and written
// them the part files go; a job that died leaves them, and the next run's rank 0 folds their rows
// into FILE before deciding what is left (when it can see them: on a shared file system).
#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "sweep/sweep_file.hpp"

namespace granlayer::programs {

/// Whether an MPI launcher (mpirun, mpiexec, srun) started this process. A program started
/// alone runs without MPI at all: initialising MPI as a singleton would start Open MPI's daemon,
/// which wants ssh even on one machine, and costs half a second.
inline bool launched_by_mpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMI_RANK", "PMIX_RANK"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

class MpiSession {
 public:
  MpiSession(int& argc, char**& argv) {
    // Only the main thread calls MPI; the worker threads run engines.
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  ~MpiSession() { MPI_Finalize(); }

  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }

  /// Ends every rank's run at once (an error on one rank would otherwise leave the others
  /// waiting for it forever).
  [[noreturn]] static void abort(int code) {
    MPI_Abort(MPI_COMM_WORLD, code);
    std::exit(code);
  }

 private:
  int rank_ = 0, size_ = 1;
};

inline std::string part_path(const std::string& out, int rank) {
  return out + ".part" + std::to_string(rank);
}

/// Rank 0: moves the rows of part files left by a job that died into `out` (skipping any
/// already there), then removes them. Returns the keys now in `out`.
inline std::set<std::string> fold_parts(const std::string& out, std::FILE* log) {
  std::set<std::string> done = done_keys(out, true, log);
  const std::filesystem::path directory =
      std::filesystem::absolute(out).parent_path();
  const std::string prefix = std::filesystem::path(out).filename().string() + ".part";
  std::vector<std::filesystem::path> parts;
  for (const auto& entry : std::filesystem::directory_iterator(directory)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && name.size() > prefix.size() &&
        name.find_first_not_of("0123456789", prefix.size()) == std::string::npos) {
      parts.push_back(entry.path());
    }
  }
  if (parts.empty()) return done;
  SweepWriter writer(out);
  for (const auto& part : parts) {
    const SweepTable table = read_sweep_file(part.string(), false, log);
    std::size_t moved = 0;
    for (const auto& row : table.rows) {
      if (done.insert(row_key(row)).second) {
        std::string line;
        for (const std::string& field : row) {
          if (!line.empty()) line += ',';
          line += field;
        }
        writer.append(line);
        ++moved;
      }
    }
    if (log) std::fprintf(log, "granlayer-sweep: %zu rows recovered from %s, left by an earlier run\n",
                          moved, part.string().c_str());
    std::filesystem::remove(part);
  }
  return done;
}

/// Every rank: runs its share of the points rank 0 found left and returns the number of points
/// that failed over all ranks (on rank 0; 0 elsewhere). `run` runs a list of points, handing each
/// finished row to its callback, and returns how many failed.
inline int run_points_mpi(
    const MpiSession& mpi, const std::vector<HardScene>& points, const std::string& out,
    const std::function<int(const std::vector<HardScene>&, const std::function<void(const std::string&)>&)>& run) {
  // Rank 0 decides what is left; the others learn it as a list of indices.
  std::vector<unsigned long long> todo;
  if (mpi.rank() == 0) {
    const std::set<std::string> done = fold_parts(out, stderr);
    for (std::size_t k = 0; k < points.size(); ++k) {
      if (!done.contains(point_key(points[k]))) todo.push_back(k);
    }
    std::fprintf(stderr, "granlayer-sweep: %zu points, %zu already done, %zu to run on %d ranks\n",
                 points.size(), points.size() - todo.size(), todo.size(), mpi.size());
  }
  unsigned long long count = todo.size();
  MPI_Bcast(&count, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  todo.resize(count);
  MPI_Bcast(todo.data(), int(count), MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);

  std::vector<HardScene> mine;
  for (std::size_t k = std::size_t(mpi.rank()); k < todo.size(); k += std::size_t(mpi.size())) {
    mine.push_back(points[todo[k]]);
  }
  std::string rows;  // this rank's finished rows, each with its line end
  int failed = 0;
  {
    SweepWriter part(part_path(out, mpi.rank()));
    std::mutex rows_mutex;
    failed = run(mine, [&](const std::string& row) {
      part.append(row);
      const std::lock_guard lock(rows_mutex);
      rows += row + "\n";
    });
  }

  // Rank 0 gathers every rank's rows and writes them to the sweep file.
  int length = int(rows.size());
  std::vector<int> lengths(std::size_t(mpi.size())), offsets(std::size_t(mpi.size()));
  MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::string gathered;
  if (mpi.rank() == 0) {
    int total = 0;
    for (std::size_t r = 0; r < lengths.size(); ++r) {
      offsets[r] = total;
      total += lengths[r];
    }
    gathered.resize(std::size_t(total));
  }
  MPI_Gatherv(rows.data(), length, MPI_CHAR, gathered.data(), lengths.data(), offsets.data(),
              MPI_CHAR, 0, MPI_COMM_WORLD);
  if (mpi.rank() == 0) {
    SweepWriter writer(out);
    std::size_t start = 0;
    while (start < gathered.size()) {
      const std::size_t end = gathered.find('\n', start);
      writer.append(gathered.substr(start, end - start));
      start = end + 1;
    }
  }
  // Only once the rows are in the sweep file may the part files go.
  MPI_Barrier(MPI_COMM_WORLD);
  std::filesystem::remove(part_path(out, mpi.rank()));
  int total_failed = 0;
  MPI_Reduce(&failed, &total_failed, 1, MPI_INT, MPI_SUM, 0, MPI_COMM_WORLD);
  return total_failed;
}

}  // namespace granlayer::programs
