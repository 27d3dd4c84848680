// cpu_hog: load for the rostests that measure a command path under load. ~threads threads (default:
// one per core) spin until the process is stopped (SIGINT/SIGTERM, as roslaunch stops its nodes);
// one process, so that nothing outlives it.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  unsigned threads = std::thread::hardware_concurrency();
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    if (a[0] == '_' && std::sscanf(a, "_threads:=%u", &threads) == 1) continue;
  }
  if (threads == 0) threads = 1;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) {
    pool.emplace_back([] {
      volatile unsigned long long x = 0;
      while (!g_stop.load(std::memory_order_relaxed)) x = x + 1;
    });
  }
  for (std::thread& t : pool) t.join();
  return 0;
}
