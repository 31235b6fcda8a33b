#include "protocol/fdp_sim.h"

#include <algorithm>

namespace glcave::fdp {

std::vector<uint8_t> testMessage(uint64_t seed, uint64_t i, size_t max_size) {
  std::mt19937_64 g(seed * 0x9E3779B97F4A7C15ull + i);
  size_t size;
  switch (g() % 8) {
    case 0:
      size = g() % 4;
      break;  // tiny, including empty
    case 1:
      size = max_size;
      break;  // the largest
    case 2:
      size = g() % (max_size + 1);
      break;  // anywhere
    default:
      size = g() % std::min<size_t>(max_size + 1, 4096);
      break;
  }
  std::vector<uint8_t> m(size);
  for (size_t k = 0; k < size; k += 8) {
    uint64_t v = g();
    for (size_t j = 0; j < 8 && k + j < size; ++j) m[k + j] = static_cast<uint8_t>(v >> (8 * j));
  }
  return m;
}

Sender& SimNet::addSender(SenderConfig c) {
  sender_ = std::make_unique<Sender>(std::move(c));
  return *sender_;
}

Receiver& SimNet::addReceiver(ReceiverConfig c) {
  receivers_.push_back(std::make_unique<Receiver>(std::move(c)));
  alive_.push_back(true);
  rx_free_.push_back(0);
  rx_waiting_.push_back(0);
  return *receivers_.back();
}

void SimNet::deliverTo(int dest, std::span<const uint8_t> bytes, bool faults, double depart) {
  std::uniform_real_distribution<double> u(0, 1);
  int copies = 1;
  if (faults) {
    if ((dest >= 0 || link_.loss_to_sender) && u(rng_) < link_.loss) return;
    if (u(rng_) < link_.duplicate) copies = 2;
  }
  for (int c = 0; c < copies; ++c) {
    Pending p;
    double arrive = depart + double(link_.delay) +
                    (link_.jitter > 0 ? double(rng_() % static_cast<uint64_t>(link_.jitter)) : 0);
    if (dest >= 0 && link_.receiver_rate > 0) {
      // The receiver's queue: handled in arrival order, one after another.
      auto r = static_cast<size_t>(dest);
      double start = std::max(arrive, rx_free_[r]);
      double backlog_bytes = (start - arrive) * link_.receiver_rate / 1e6;
      if (link_.receiver_queue > 0 && backlog_bytes > double(link_.receiver_queue)) {
        ++queue_drops_;
        continue;
      }
      rx_free_[r] = start + double(bytes.size()) * 1e6 / link_.receiver_rate;
      arrive = rx_free_[r];
      ++rx_waiting_[r];
    }
    p.at = static_cast<Micros>(arrive + 0.999);
    p.order = order_++;
    p.dest = dest;
    p.bytes.assign(bytes.begin(), bytes.end());
    if (faults && !p.bytes.empty() && u(rng_) < link_.corrupt)
      p.bytes[rng_() % p.bytes.size()] ^= static_cast<uint8_t>(1u << (rng_() % 8));
    queue_.push(std::move(p));
  }
}

void SimNet::send(int from, Route route, std::span<const uint8_t> bytes) {
  double depart = double(now_);
  if (from == -1) {
    if (capture_on_) capture_.emplace_back(bytes.begin(), bytes.end());
    if (link_.sender_rate > 0) {
      tx_free_ = std::max(tx_free_, depart) + double(bytes.size()) * 1e6 / link_.sender_rate;
      depart = tx_free_;
    }
    uint32_t dest = 0;
    if (route == Route::kMember && bytes.size() >= kHeaderDestOffset + 4)
      for (size_t i = 0; i < 4; ++i)
        dest |= static_cast<uint32_t>(bytes[kHeaderDestOffset + i]) << (8 * i);
    for (size_t r = 0; r < receivers_.size(); ++r)
      if (dest == 0 || receivers_[r]->config().node_id == dest)
        deliverTo(static_cast<int>(r), bytes, true, depart);
    return;
  }
  if (!alive_[static_cast<size_t>(from)]) return;
  deliverTo(-1, bytes, true, depart);
  if (route == Route::kGroup) {
    for (size_t r = 0; r < receivers_.size(); ++r)
      if (static_cast<int>(r) != from) deliverTo(static_cast<int>(r), bytes, true, depart);
  }
}

Emit SimNet::emitFor(int from) {
  return [this, from](Route route, std::span<const uint8_t> bytes) { send(from, route, bytes); };
}

void SimNet::injectToReceivers(std::vector<uint8_t> bytes) {
  for (size_t r = 0; r < receivers_.size(); ++r)
    deliverTo(static_cast<int>(r), bytes, false, double(now_));
}

void SimNet::injectToSender(std::vector<uint8_t> bytes) {
  deliverTo(-1, bytes, false, double(now_));
}

bool SimNet::run(Micros until, const std::function<bool()>& done,
                 const std::function<void(Micros)>& step) {
  Emit sender_emit = emitFor(-1);
  std::vector<Emit> receiver_emit;
  for (size_t r = 0; r < receivers_.size(); ++r)
    receiver_emit.push_back(emitFor(static_cast<int>(r)));
  while (!done()) {
    if (now_ > until) return false;
    // Everyone does what is due now, then the test's producer and consumers act.
    if (sender_) sender_->poll(now_, sender_emit);
    for (size_t r = 0; r < receivers_.size(); ++r)
      if (alive_[r]) receivers_[r]->poll(now_, receiver_emit[r]);
    step(now_);
    if (sender_) sender_->poll(now_, sender_emit);

    Micros next = until + 1;
    if (sender_) next = std::min(next, sender_->nextDeadline(now_));
    for (size_t r = 0; r < receivers_.size(); ++r)
      if (alive_[r]) next = std::min(next, receivers_[r]->nextDeadline(now_));
    if (!queue_.empty()) next = std::min(next, queue_.top().at);
    next = std::min(next, now_ + 1000);  // the test's step runs at least every 1 ms
    now_ = std::max(next, now_ + 1);
    while (!queue_.empty() && queue_.top().at <= now_) {
      Pending p = queue_.top();
      queue_.pop();
      ++deliveries_;
      if (p.dest == -1) {
        if (sender_) sender_->onDatagram(p.bytes, now_);
      } else {
        auto r = static_cast<size_t>(p.dest);
        if (link_.receiver_rate > 0) {
          --rx_waiting_[r];
          receivers_[r]->setBacklog(rx_waiting_[r] >= 64);
        }
        if (alive_[r]) receivers_[r]->onDatagram(p.bytes, now_);
      }
    }
  }
  return true;
}

}  // namespace glcave::fdp
