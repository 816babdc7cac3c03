#pragma once
// A bzip2 stream decoder for the bag reader's chunks (one stream, one call, the output size known), written
// from the format: about 2.5x libbz2's speed on 640x480 image chunks (libbz2 was 87 % of the CPU time of
// reading a bz2 bag). BagScanner's decompress_chunk() uses it, with libbz2 for the obsolete randomised
// blocks; the tests check it against libbz2 on every block size, run length edge cases and corrupt input.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace hylivo::io {

enum class Bz2Status { ok, unsupported, corrupt };

class Bz2Decoder {
 public:
  Bz2Decoder();
  ~Bz2Decoder();
  Bz2Decoder(const Bz2Decoder&) = delete;
  Bz2Decoder& operator=(const Bz2Decoder&) = delete;
  Bz2Decoder(Bz2Decoder&&) noexcept;
  Bz2Decoder& operator=(Bz2Decoder&&) noexcept;

  // Decodes one complete bzip2 stream ("BZh1".."BZh9", blocks, end-of-stream marker with combined CRC)
  // from src into dst.
  // ok:          the stream is complete, every block CRC and the combined CRC match and exactly
  //              dst.size() bytes were produced. Bytes after the end-of-stream marker are ignored.
  // corrupt:     format violation, CRC mismatch, truncated input, output that would exceed or fall
  //              short of dst.size(); `error` gets a short lower-case description.
  // unsupported: a block with the obsolete 'randomised' bit set.
  // Never reads outside src or writes outside dst.
  Bz2Status decompress(std::span<const std::uint8_t> src, std::span<std::uint8_t> dst, std::string& error);

  struct Workspace;  // Huffman tables, selectors, MTF state (defined in the .cpp)

 private:
  void reserve(std::uint32_t block_max);

  std::unique_ptr<Workspace> ws_;
  std::vector<std::uint8_t> block_;  // pre-BWT block (MTF output), later the inverse-BWT output
  std::vector<std::uint32_t> fwd_;   // inverse BWT: (next row << 8) | byte, walked forwards
  std::vector<std::uint32_t> bwd_;   // inverse BWT: (previous row << 8) | byte, walked backwards
  std::uint32_t capacity_ = 0;       // block size the vectors are sized for
};

}  // namespace hylivo::io
