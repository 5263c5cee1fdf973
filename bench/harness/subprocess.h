// Runs this program (or any) as a child process with extra environment variables: the
// bench's thread partitions are read by lavapipe and PoCL once, at start-up, so each
// partition needs a process of its own.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace rg {

// The path of the running executable (/proc/self/exe).
std::string self_executable();

// Runs argv[0] with argv, the current environment plus `env` (which overrides), and
// waits; with `quiet`, its standard output goes to /dev/null (its errors still show).
// Returns the exit status; throws rg::Error if it could not start or was killed.
int run_process(const std::vector<std::string>& argv,
                const std::vector<std::pair<std::string, std::string>>& env, bool quiet = false);

}  // namespace rg
