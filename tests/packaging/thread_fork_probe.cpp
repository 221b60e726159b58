// myoface-thread-fork-probe: starts a thread and forks a child, the two things a test
// binary does that go through glibc's thread-stack bookkeeping (pthread_create's stack
// cache, fork's reclaim of the parent's stacks in the child).
//
// Why it exists: under QEMU user-mode emulation the dynamic loader is whatever QEMU's -L
// prefix supplies (toolchains/common-linux-cross.cmake), while libc.so.6 is whatever that
// loader then finds. When the two come from different glibc builds (the cross toolchain's
// libc6-arm64-cross 2.36-8cross1 loader with Debian 12's libc6:arm64 2.36-9+deb12u15),
// their private struct _rtld_global disagrees and pthread_create / fork loop forever, so
// every program linking libcamera (lttng-ust starts threads in a constructor) hung before
// main. This probe is the cheap canary for that: it finishes in well under a second, or
// the test times out. Natively it just passes.
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <thread>

int main() {
  std::atomic<int> ran{0};
  std::thread worker([&ran] { ran.store(1); });
  worker.join();
  if (ran.load() != 1) {
    std::fprintf(stderr, "thread-fork-probe: the thread did not run\n");
    return 1;
  }
  pid_t pid = fork();
  if (pid < 0) {
    std::perror("thread-fork-probe: fork");
    return 1;
  }
  if (pid == 0) _exit(42);  // the child only proves it started
  int status = 0;
  if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 42) {
    std::fprintf(stderr, "thread-fork-probe: the child did not exit with 42 (status %d)\n", status);
    return 1;
  }
  std::printf("thread and fork ok\n");
  return 0;
}
