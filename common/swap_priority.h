// Real-time priority around the swap. On a node that shares its cores with other work, a
// thread woken by the barrier's last Ready waits for the scheduler to get to it, and that wait
// (milliseconds under load) is the swap spread's tail, and so is the wait of the FDP I/O
// thread that reads that Ready off the socket first. SwapPriority raises the calling thread
// and the threads added to it (the endpoint's I/O thread) to SCHED_FIFO while the node waits
// at the barrier, and puts them back once the swap is due. glcave-slave and the shim render the
// frame to glFinish before the barrier (docs/slave-display.md "Swap lock"), so the swap call
// only presents and they lower when it has returned; without that finish (--no-swap-finish,
// GLCAVE_SWAP_FINISH=0) they lower just before the swap call, which then renders the frame
// (milliseconds of CPU on llvmpipe, which at SCHED_FIFO would hold off the other nodes'
// wake-ups on the same cores).
// Either way the rest of the frame (replay, llvmpipe's threads, the program) runs at normal
// priority and cannot starve the node. The raise is refused without CAP_SYS_NICE or an
// RLIMIT_RTPRIO: then one line says so and the node goes on at normal priority.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace glcave {

class SwapPriority {
 public:
  // priority 0: raise() and lower() do nothing; 1..99: the SCHED_FIFO priority. `log` gets the
  // one line of a refusal (and nothing else).
  SwapPriority(int priority, std::function<void(const std::string&)> log);
  ~SwapPriority();
  SwapPriority(const SwapPriority&) = delete;
  SwapPriority& operator=(const SwapPriority&) = delete;

  // Another thread raised and lowered with the caller (a kernel thread id, gettid()); 0 is
  // ignored.
  void addThread(int tid);
  // Before the barrier: the calling thread and the added ones to SCHED_FIFO (with
  // SCHED_RESET_ON_FORK, so a child they start does not inherit it). Refused once: never
  // tried again.
  void raise();
  // When the swap is due: each thread back to the policy and priority it had at raise().
  void lower();

  int priority() const { return priority_; }
  bool raised() const { return raised_; }
  bool refused() const { return refused_; }
  int timesRaised() const { return times_raised_; }

 private:
  int priority_;
  std::function<void(const std::string&)> log_;
  bool raised_ = false, refused_ = false;
  int times_raised_ = 0;
  struct Thread {
    int tid = 0;  // 0: whichever thread calls raise()
    int old_policy = 0, old_priority = 0;
    bool raised = false;
  };
  std::vector<Thread> threads_{Thread{}};
};

}  // namespace glcave
