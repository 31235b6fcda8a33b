#include "common/swap_priority.h"

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <thread>

namespace glcave {
namespace {

int policyOfThisThread() {
  return sched_getscheduler(0) & ~SCHED_RESET_ON_FORK;
}

TEST(SwapPriority, ZeroNeverTouchesTheScheduler) {
  std::string said;
  SwapPriority p(0, [&](const std::string& l) { said += l; });
  const int before = policyOfThisThread();
  p.raise();
  EXPECT_FALSE(p.raised());
  EXPECT_EQ(policyOfThisThread(), before);
  EXPECT_TRUE(said.empty());
}

// Raised between raise() and lower(), back to the old policy after; or, where this process
// may not use SCHED_FIFO, refused once with one line and never tried again.
TEST(SwapPriority, RaisesTheCallingThreadUntilLowered) {
  std::thread t([] {
    std::vector<std::string> said;
    SwapPriority p(3, [&](const std::string& l) { said.push_back(l); });
    const int before = policyOfThisThread();
    p.raise();
    if (p.refused()) {
      ASSERT_EQ(said.size(), 1u);
      EXPECT_NE(said[0].find("swap priority 3: SCHED_FIFO refused"), std::string::npos) << said[0];
      p.raise();
      EXPECT_EQ(said.size(), 1u) << "a refusal is said once";
      EXPECT_EQ(policyOfThisThread(), before);
      return;
    }
    EXPECT_TRUE(p.raised());
    EXPECT_EQ(policyOfThisThread(), SCHED_FIFO);
    // An added thread (an endpoint's I/O thread) goes up and down with the caller.
    std::atomic<int> tid{0};
    std::atomic<bool> done{false};
    std::thread other([&] {
      tid = static_cast<int>(gettid());
      while (!done) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    });
    while (tid == 0) std::this_thread::yield();
    p.lower();
    p.addThread(tid);
    p.raise();
    EXPECT_EQ(sched_getscheduler(tid) & ~SCHED_RESET_ON_FORK, SCHED_FIFO);
    p.lower();
    EXPECT_EQ(sched_getscheduler(tid) & ~SCHED_RESET_ON_FORK, SCHED_OTHER);
    done = true;
    other.join();
    p.raise();
    sched_param sp{};
    ASSERT_EQ(sched_getparam(0, &sp), 0);
    EXPECT_EQ(sp.sched_priority, 3);
    p.lower();
    EXPECT_FALSE(p.raised());
    EXPECT_EQ(policyOfThisThread(), before);
    p.raise();
    EXPECT_EQ(p.timesRaised(), 4);
    EXPECT_TRUE(said.empty());
  });
  t.join();
}

// Without the right to real-time priority (RLIMIT_RTPRIO 0, no CAP_SYS_NICE after dropping
// root's uid), the raise is refused with one line and the thread stays as it was.
TEST(SwapPriority, RefusedWithoutTheRightSaysSoOnce) {
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    rlimit r{0, 0};
    setrlimit(RLIMIT_RTPRIO, &r);
    if (geteuid() == 0 && setuid(65534) != 0) _exit(77);  // cannot drop root here: skip
    std::vector<std::string> said;
    SwapPriority p(5, [&](const std::string& l) { said.push_back(l); });
    p.raise();
    p.raise();
    const bool ok = p.refused() && !p.raised() && said.size() == 1 &&
                    said[0].find("needs CAP_SYS_NICE") != std::string::npos &&
                    policyOfThisThread() == SCHED_OTHER;
    _exit(ok ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 77) GTEST_SKIP() << "root's uid cannot be dropped here";
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace glcave
