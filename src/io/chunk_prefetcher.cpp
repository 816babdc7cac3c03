#include "chunk_prefetcher.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <fmt/format.h>

namespace hylivo::io::detail {

struct ChunkPrefetcher::State {
  int fd = -1;
  std::string path;
  std::string open_error;
  std::vector<ChunkRecord> chunks;
  std::vector<std::uint32_t> sequence;
  std::size_t budget = 0;

  std::mutex mutex;
  std::condition_variable work;   ///< workers: a chunk may be started, or stop
  std::condition_variable ready;  ///< reader: a chunk is decompressed
  std::vector<std::shared_ptr<const ChunkData>> slots;  ///< per sequence position
  std::size_t next = 0;        ///< next position to start
  std::size_t wanted = 0;      ///< position the reader waits for (valid while waiting)
  bool waiting = false;
  std::size_t in_flight = 0;   ///< uncompressed bytes of chunks started and not yet freed
  bool stop = false;

  ~State() {
    if (fd >= 0) ::close(fd);
  }
  [[nodiscard]] std::size_t size_at(std::size_t pos) const { return chunks[sequence[pos]].size; }
  /// Under the lock: whether the chunk at `next` may be started now.
  [[nodiscard]] bool can_start() const {
    if (next >= sequence.size()) return false;
    return in_flight == 0 || in_flight + size_at(next) <= budget || (waiting && next <= wanted);
  }
  void returned(std::size_t bytes) {
    {
      const std::lock_guard lock(mutex);
      in_flight -= bytes;
    }
    work.notify_all();
  }
};

namespace {

/// Reads exactly `size` bytes at `offset`; false on a read error or a short file.
bool read_at(int fd, std::uint64_t offset, std::uint8_t* out, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::pread(fd, out, size, static_cast<off_t>(offset));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    out += n;
    size -= static_cast<std::size_t>(n);
    offset += static_cast<std::uint64_t>(n);
  }
  return true;
}

}  // namespace

ChunkPrefetcher::ChunkPrefetcher(const std::filesystem::path& path, std::vector<ChunkRecord> chunks,
                                 std::vector<std::uint32_t> sequence, int threads, std::size_t budget_bytes)
    : state_(std::make_shared<State>()) {
  State& s = *state_;
  s.path = path.string();
  s.fd = ::open(s.path.c_str(), O_RDONLY | O_CLOEXEC);
  if (s.fd < 0) s.open_error = std::strerror(errno);
  s.chunks = std::move(chunks);
  s.sequence = std::move(sequence);
  s.budget = budget_bytes;
  s.slots.resize(s.sequence.size());
  for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { worker(); });
}

ChunkPrefetcher::~ChunkPrefetcher() {
  {
    const std::lock_guard lock(state_->mutex);
    state_->stop = true;
  }
  state_->work.notify_all();
  for (auto& t : threads_) t.join();
  // The chunks' deleters lock the state: free them outside the lock.
  std::vector<std::shared_ptr<const ChunkData>> slots;
  {
    const std::lock_guard lock(state_->mutex);
    slots.swap(state_->slots);
  }
}

std::shared_ptr<const ChunkData> ChunkPrefetcher::load(std::size_t pos, std::vector<std::uint8_t>& compressed) {
  State& s = *state_;
  const ChunkRecord& c = s.chunks[s.sequence[pos]];
  const std::size_t bytes = c.size;
  std::shared_ptr<ChunkData> data(new ChunkData, [state = state_, bytes](const ChunkData* p) {
    delete p;
    state->returned(bytes);
  });
  const auto damaged = [&](const std::string& what) {
    data->error = fmt::format("damaged at byte {}: {}", c.offset, what);
    data->bytes.clear();
  };
  if (s.fd < 0) {
    damaged(fmt::format("cannot open '{}' again ({})", s.path, s.open_error));
  } else if (c.compression == "none") {
    data->bytes.resize(c.data_len);
    if (!read_at(s.fd, c.data_pos, data->bytes.data(), c.data_len)) damaged("read error (file changed?)");
  } else {
    compressed.resize(c.data_len);
    std::string error;
    if (!read_at(s.fd, c.data_pos, compressed.data(), c.data_len)) {
      damaged("read error (file changed?)");
    } else if (!decompress_chunk(c.compression, compressed, c.size, data->bytes, error)) {
      damaged(error);
    }
  }
  return data;
}

void ChunkPrefetcher::worker() {
  State& s = *state_;
  std::vector<std::uint8_t> compressed;
  std::unique_lock lock(s.mutex);
  for (;;) {
    s.work.wait(lock, [&] { return s.stop || s.next >= s.sequence.size() || s.can_start(); });
    if (s.stop || s.next >= s.sequence.size()) return;
    const std::size_t pos = s.next++;
    s.in_flight += s.size_at(pos);
    lock.unlock();
    std::shared_ptr<const ChunkData> data = load(pos, compressed);
    lock.lock();
    s.slots[pos] = std::move(data);
    s.ready.notify_all();
  }
}

std::shared_ptr<const ChunkData> ChunkPrefetcher::get(std::size_t pos) {
  State& s = *state_;
  if (threads_.empty()) {
    std::vector<std::uint8_t>& compressed = sync_compressed_;
    while (s.next <= pos) {
      const std::size_t p = s.next++;
      {
        const std::lock_guard lock(s.mutex);
        s.in_flight += s.size_at(p);
      }
      s.slots[p] = load(p, compressed);
    }
    return s.slots[pos];
  }
  std::unique_lock lock(s.mutex);
  if (!s.slots[pos]) {
    s.waiting = true;
    s.wanted = pos;
    s.work.notify_all();
    s.ready.wait(lock, [&] { return s.slots[pos] != nullptr; });
    s.waiting = false;
  }
  return s.slots[pos];
}

void ChunkPrefetcher::release(std::size_t pos) {
  std::shared_ptr<const ChunkData> drop;  // freed after the lock is released
  const std::lock_guard lock(state_->mutex);
  drop = std::move(state_->slots[pos]);
}

}  // namespace hylivo::io::detail
