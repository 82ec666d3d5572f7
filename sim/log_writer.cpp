#include "log_writer.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace damperctl::sim {

namespace {
template <typename T>
void put(std::vector<unsigned char>& b, T v) {
  const std::size_t n = b.size();
  b.resize(n + sizeof v);
  std::memcpy(b.data() + n, &v, sizeof v);
}
template <typename T>
T get(const unsigned char*& p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  p += sizeof v;
  return v;
}
}  // namespace

LogWriter::LogWriter(const std::string& path) : path_(path) {
  log_ = lcm_eventlog_create(path.c_str(), "w");
  if (!log_) throw std::runtime_error("--log: cannot create '" + path + "': " + std::strerror(errno));
  front_.reserve(1 << 20);
  thread_ = std::thread([this] { run(); });
}

LogWriter::~LogWriter() { close(); }

void LogWriter::write(std::int64_t timestamp_us, const char* channel, const void* data, std::size_t len) {
  const std::uint32_t clen = static_cast<std::uint32_t>(std::strlen(channel));
  std::lock_guard<std::mutex> lock(mutex_);
  put(front_, timestamp_us);
  put(front_, clen);
  put(front_, static_cast<std::uint32_t>(len));
  const std::size_t n = front_.size();
  front_.resize(n + clen + len);
  std::memcpy(front_.data() + n, channel, clen);
  if (len) std::memcpy(front_.data() + n + clen, data, len);
  ++queued_;
  ready_.notify_one();
}

void LogWriter::run() {
  std::vector<unsigned char> back;
  back.reserve(1 << 20);
  std::vector<char> channel;
  for (;;) {
    bool done;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      ready_.wait(lock, [this] { return done_ || !front_.empty(); });
      back.swap(front_);
      done = done_;
    }
    const unsigned char* p = back.data();
    const unsigned char* end = p + back.size();
    while (p < end) {
      lcm_eventlog_event_t ev;
      std::memset(&ev, 0, sizeof ev);
      ev.timestamp = get<std::int64_t>(p);
      const std::uint32_t clen = get<std::uint32_t>(p);
      const std::uint32_t dlen = get<std::uint32_t>(p);
      channel.assign(reinterpret_cast<const char*>(p), reinterpret_cast<const char*>(p) + clen);
      channel.push_back('\0');
      p += clen;
      ev.channellen = static_cast<std::int32_t>(clen);
      ev.channel = channel.data();
      ev.datalen = static_cast<std::int32_t>(dlen);
      ev.data = const_cast<unsigned char*>(p);
      p += dlen;
      if (lcm_eventlog_write_event(log_, &ev) != 0) failed_ = true;
    }
    back.clear();
    if (done) return;
  }
}

bool LogWriter::close() {
  if (closed_) return !failed_;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
    ready_.notify_one();
  }
  thread_.join();
  if (std::fflush(log_->f) != 0) failed_ = true;
  lcm_eventlog_destroy(log_);
  log_ = nullptr;
  closed_ = true;
  return !failed_;
}

}  // namespace damperctl::sim
