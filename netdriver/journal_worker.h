// The shim's state journal on a thread of its own (netdriver/journal.h): the program's thread
// hands over each batch of records it has just streamed (the buffer is swapped, not copied)
// and goes on; the worker analyses them. Only a snapshot for a joining slave makes the
// program's thread wait, at that frame end, for the worker to catch up (so the snapshot is
// exactly the state after that frame). GLCAVE_JOURNAL_LOG lines are written by the worker.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "netdriver/journal.h"

namespace glcave::nd {

class JournalWorker {
 public:
  // `log`: GLCAVE_JOURNAL_LOG's file or null (owned by the caller), one line per `log_every_us`.
  JournalWorker(std::FILE* log, int64_t log_every_us);
  ~JournalWorker();  // finishes what was handed over, then stops
  JournalWorker(const JournalWorker&) = delete;
  JournalWorker& operator=(const JournalWorker&) = delete;

  // Takes the records (the vector comes back empty, with the capacity of an earlier one).
  // Waits while more than 16 MiB wait for the worker (the memory it may hold back).
  void add(std::vector<uint8_t>& records);
  // Frame `frame` ended.
  void endFrame(uint64_t frame);
  // Waits until everything handed over is analysed, then runs f on the journal (on the
  // caller's thread). False (f not run) when the journal stopped on a malformed record.
  bool caughtUp(const std::function<void(journal::Journal&)>& f);
  // Why the journal stopped, or "".
  std::string failure();

 private:
  struct Item {
    std::vector<uint8_t> records;
    uint64_t end_frame = 0;  // > 0: a frame end
  };
  void run();
  void process(Item& item, std::vector<std::vector<uint8_t>>& back);
  void log(uint64_t frame);

  std::mutex mu_;  // the queue
  std::condition_variable work_, idle_;
  std::deque<Item> queue_;
  std::vector<std::vector<uint8_t>> pool_;
  size_t queued_bytes_ = 0;
  bool busy_ = false, stop_ = false;
  std::mutex jmu_;  // the journal
  journal::Journal journal_;
  std::string failure_;
  std::FILE* log_;
  int64_t log_every_us_, log_t0_ = 0, log_next_ = 0;
  std::thread thread_;
};

}  // namespace glcave::nd
