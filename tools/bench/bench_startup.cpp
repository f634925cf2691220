// Start-up time of the slambot binary: the whole process (spawn, dynamic loading of every
// shared library it links, static initialisation, exit) for `slambot --version` and for
// `slambot validate` of a small scenario, against /bin/true spawned the same way in the same
// run (the baseline: what any process costs here). Issue 19 asks for under 50 ms for verbs that
// need neither OpenCV's video and codec modules nor OSMesa; this measures where it stands.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "ratio_reporter.hpp"

extern char** environ;

namespace {

// Spawn argv with stdout and stderr to /dev/null and wait; false if it did not exit 0.
bool runQuiet(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return false;
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

void spawnLoop(benchmark::State& state, const std::vector<std::string>& args) {
  for (auto _ : state)
    if (!runQuiet(args)) {
      state.SkipWithError(("failed: " + args[0]).c_str());
      break;
    }
}

void BM_TrivialProcess(benchmark::State& state) { spawnLoop(state, {"/bin/true"}); }
void BM_SlambotVersion(benchmark::State& state) { spawnLoop(state, {SLAMBOT_BINARY, "--version"}); }
void BM_SlambotValidate(benchmark::State& state) {
  spawnLoop(state, {SLAMBOT_BINARY, "validate", SLAMBOT_SOURCE_DIR "/scenarios/room_static.yaml"});
}

BENCHMARK(BM_TrivialProcess)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SlambotVersion)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SlambotValidate)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) { return slambot_bench::runWithRatios(argc, argv, "BM_TrivialProcess/real_time"); }
