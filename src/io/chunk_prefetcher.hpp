#pragma once
// Reads and decompresses the chunks of a bag ahead of their use, on worker
// threads (internal to io). Chunks are started strictly in the order they are
// first needed and handed out by position in that order, so what a reader gets
// never depends on the thread count or on timing. The decompressed chunks held
// at once (ready, in use, or being decompressed) are bounded in bytes; a chunk
// the reader waits for is always started, so an oversized chunk cannot stall it.
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "bag_scanner.hpp"

namespace hylivo::io::detail {

struct ChunkData {
  std::vector<std::uint8_t> bytes;  ///< uncompressed chunk
  std::string error;                ///< set when the chunk cannot be read or decompressed
};

class ChunkPrefetcher {
 public:
  /// `sequence`: indices into `chunks` in the order they are first needed.
  /// threads == 0: every chunk is read on the calling thread when asked for.
  ChunkPrefetcher(const std::filesystem::path& path, std::vector<ChunkRecord> chunks,
                  std::vector<std::uint32_t> sequence, int threads, std::size_t budget_bytes);
  ~ChunkPrefetcher();
  ChunkPrefetcher(const ChunkPrefetcher&) = delete;
  ChunkPrefetcher& operator=(const ChunkPrefetcher&) = delete;

  /// The chunk at position `pos` of the sequence (waits for it). Positions are
  /// asked for in non-decreasing order of first need.
  std::shared_ptr<const ChunkData> get(std::size_t pos);
  /// The reader is done with position `pos`: the prefetcher drops its reference.
  void release(std::size_t pos);

 private:
  struct State;
  void worker();
  std::shared_ptr<const ChunkData> load(std::size_t pos, std::vector<std::uint8_t>& compressed);

  std::shared_ptr<State> state_;  ///< shared with the chunks' deleters
  std::vector<std::thread> threads_;
  std::vector<std::uint8_t> sync_compressed_;  ///< threads == 0: the reader's read buffer
};

}  // namespace hylivo::io::detail
