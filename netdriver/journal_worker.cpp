#include "netdriver/journal_worker.h"

#include <chrono>

namespace glcave::nd {
namespace {
constexpr size_t kMaxQueued = size_t{16} << 20;
int64_t micros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

JournalWorker::JournalWorker(std::FILE* log, int64_t log_every_us)
    : log_(log), log_every_us_(log_every_us) {
  thread_ = std::thread([this] { run(); });
}

JournalWorker::~JournalWorker() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  work_.notify_all();
  thread_.join();
}

void JournalWorker::add(std::vector<uint8_t>& records) {
  if (records.empty()) return;
  std::unique_lock<std::mutex> lock(mu_);
  idle_.wait(lock, [&] { return queued_bytes_ <= kMaxQueued; });
  Item item;
  item.records.swap(records);
  if (!pool_.empty()) {
    records.swap(pool_.back());
    pool_.pop_back();
  }
  queued_bytes_ += item.records.size();
  queue_.push_back(std::move(item));
  work_.notify_one();
}

void JournalWorker::endFrame(uint64_t frame) {
  std::lock_guard<std::mutex> lock(mu_);
  Item item;
  item.end_frame = frame;
  queue_.push_back(std::move(item));
  work_.notify_one();
}

bool JournalWorker::caughtUp(const std::function<void(journal::Journal&)>& f) {
  std::unique_lock<std::mutex> lock(mu_);
  idle_.wait(lock, [&] { return queue_.empty() && !busy_; });
  std::lock_guard<std::mutex> jl(jmu_);
  if (!failure_.empty()) return false;
  f(journal_);
  return true;
}

std::string JournalWorker::failure() {
  std::lock_guard<std::mutex> jl(jmu_);
  return failure_;
}

void JournalWorker::run() {
  std::vector<std::vector<uint8_t>> back;  // buffers for the pool
  for (;;) {
    Item item;
    {
      std::unique_lock<std::mutex> lock(mu_);
      work_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, and everything is done
      item = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
    }
    const size_t bytes = item.records.size();
    back.clear();
    process(item, back);
    if (item.records.capacity()) back.push_back(std::move(item.records));  // (not taken)
    {
      std::lock_guard<std::mutex> lock(mu_);
      busy_ = false;
      queued_bytes_ -= bytes;
      for (auto& v : back)
        if (pool_.size() < 4) {
          v.clear();
          pool_.push_back(std::move(v));
        }
    }
    idle_.notify_all();
  }
}

// The journal may keep the batch's buffer (its bulk records, by reference); it gives back the
// buffers it no longer needs, for the pool.
void JournalWorker::process(Item& item, std::vector<std::vector<uint8_t>>& back) {
  std::lock_guard<std::mutex> jl(jmu_);
  if (!failure_.empty()) return;
  if (!item.records.empty()) {
    std::string e;
    if (!journal_.addBatch(item.records, &e)) {
      failure_ = e;
      std::fprintf(stderr, "glcave: %s; the state journal is off from here\n", e.c_str());
    }
    journal_.takeRecycled(back);
    return;
  }
  journal_.endFrame(item.end_frame);
  log(item.end_frame);
}

// With jmu_ held: one GLCAVE_JOURNAL_LOG line when it is due (after a compaction, so the size
// is what a joining slave would get).
void JournalWorker::log(uint64_t frame) {
  if (!log_) return;
  int64_t now = micros();
  if (log_t0_ == 0) log_t0_ = now;
  if (now < log_next_) return;
  log_next_ = now + log_every_us_;
  journal_.compact();
  auto st = journal_.stats();
  long rss = 0;
  if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
    long size = 0, pages = 0;
    if (std::fscanf(f, "%ld %ld", &size, &pages) == 2) rss = pages * 4;
    std::fclose(f);
  }
  std::fprintf(log_, "%.1f %llu %zu %zu %zu %llu %llu %zu %ld\n",
               static_cast<double>(now - log_t0_) / 1e6, static_cast<unsigned long long>(frame),
               st.records, st.bytes, st.live_objects,
               static_cast<unsigned long long>(st.records_added),
               static_cast<unsigned long long>(st.bytes_added), st.unclassified, rss);
  std::fflush(log_);
}

}  // namespace glcave::nd
