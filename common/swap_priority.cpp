#include "common/swap_priority.h"

#include <sched.h>

#include <cerrno>
#include <cstring>

namespace glcave {

SwapPriority::SwapPriority(int priority, std::function<void(const std::string&)> log)
    : priority_(priority), log_(std::move(log)) {}

SwapPriority::~SwapPriority() {
  lower();
}

void SwapPriority::addThread(int tid) {
  if (tid > 0) threads_.push_back(Thread{tid});
}

void SwapPriority::raise() {
  if (priority_ <= 0 || raised_ || refused_) return;
  sched_param p{};
  p.sched_priority = priority_;
  for (Thread& t : threads_) {
    // pid 0: the calling thread (Linux schedules threads; sched_setscheduler names one).
    const int old = sched_getscheduler(t.tid);
    sched_param old_param{};
    if (old < 0 || sched_getparam(t.tid, &old_param) != 0) old_param.sched_priority = 0;
    if (sched_setscheduler(t.tid, SCHED_FIFO | SCHED_RESET_ON_FORK, &p) != 0) {
      if (errno == ESRCH) continue;  // an added thread that has ended
      const std::string why = std::strerror(errno);
      lower();  // the ones raised already
      refused_ = true;
      if (log_)
        log_("swap priority " + std::to_string(priority_) + ": SCHED_FIFO refused (" + why +
             "; needs CAP_SYS_NICE or an RLIMIT_RTPRIO of that much): swapping at normal "
             "priority");
      return;
    }
    t.old_policy = old < 0 ? SCHED_OTHER : (old & ~SCHED_RESET_ON_FORK);
    t.old_priority = old_param.sched_priority;
    t.raised = true;
    raised_ = true;
  }
  ++times_raised_;
}

void SwapPriority::lower() {
  for (Thread& t : threads_) {
    if (!t.raised) continue;
    sched_param p{};
    p.sched_priority = t.old_priority;
    sched_setscheduler(t.tid, t.old_policy, &p);
    t.raised = false;
  }
  raised_ = false;
}

}  // namespace glcave
