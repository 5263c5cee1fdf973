// Thread partitions between lavapipe and PoCL, timed in child processes.
#include "bench/harness/partitions.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>
#include <utility>

#include "bench/harness/subprocess.h"
#include "host/base/error.h"

namespace rg {

std::vector<PartitionTime> run_partitions(const PartitionSettings& s) {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::pair<unsigned, unsigned>> parts = {{0, 0}};  // 0: the library's default
  for (unsigned lp = 1; lp <= cores; lp = lp < cores ? std::min(cores, lp * 2) : cores + 1)
    for (unsigned cl = 1; cl <= cores; cl = cl < cores ? std::min(cores, cl * 2) : cores + 1)
      parts.emplace_back(lp, cl);
  std::printf("%-14s %-22s %12s %12s %8s %10s\n", "LP_NUM_THREADS", "POCL_MAX_PTHREAD_COUNT",
              "wall s", "--serial s", "gain", "at once");
  std::vector<PartitionTime> out;
  for (const auto& [lp, pocl] : parts) {
    const std::string json =
        s.out + "/partition-" + std::to_string(lp) + "-" + std::to_string(pocl) + ".json";
    std::vector<std::string> argv = {self_executable(), "-q", "bench"};
    argv.insert(argv.end(), s.child_args.begin(), s.child_args.end());
    argv.insert(argv.end(),
                {"--reps", std::to_string(s.reps), "-o", s.out + "/child", "--json", json});
    std::vector<std::pair<std::string, std::string>> env;
    if (lp) env.emplace_back("LP_NUM_THREADS", std::to_string(lp));
    if (pocl) env.emplace_back("POCL_MAX_PTHREAD_COUNT", std::to_string(pocl));
    const int rc = run_process(argv, env, true);
    if (rc != 0)
      throw Error("the bench for partition " + std::to_string(lp) + "/" + std::to_string(pocl) +
                  " failed (exit " + std::to_string(rc) + ")");
    std::ifstream f(json);
    const nlohmann::json j = nlohmann::json::parse(f);
    PartitionTime t{lp, pocl, j["parallel"]["wall_seconds"]["median"],
                    j["serial"]["wall_seconds"]["median"], j["parallel"]["share_of_wall_at_once"]};
    auto name = [](unsigned n) { return n ? std::to_string(n) : std::string("(default)"); };
    std::printf("%-14s %-22s %12.3f %12.3f %8.3f %9.1f%%\n", name(lp).c_str(), name(pocl).c_str(),
                t.wall, t.serial_wall, t.serial_wall / t.wall, 100.0 * t.share_at_once);
    std::fflush(stdout);
    out.push_back(t);
  }
  const auto best = std::min_element(out.begin(), out.end(),
                                     [](const auto& a, const auto& b) { return a.wall < b.wall; });
  std::printf("fastest: LP_NUM_THREADS=%u POCL_MAX_PTHREAD_COUNT=%u (0: the library's default)\n",
              best->lavapipe_threads, best->pocl_threads);
  return out;
}

}  // namespace rg
