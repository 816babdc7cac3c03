// bzip2 decoder, written from the format description.
//
// Pipeline per block:
//   1. header: symbol map, selectors (MTF-coded unary), delta-coded Huffman code lengths
//   2. Huffman decode with a per-group primary lookup table (kFastBits) and a canonical
//      limit search for longer codes; RUNA/RUNB zero runs become memset fills of the MTF
//      front byte; other symbols go through a byte-array MTF. Byte histogram on the fly.
//   3. inverse BWT: one scatter pass builds two packed vectors (next row << 8 | byte) and
//      (previous row << 8 | byte); the walk then follows two independent chains at once,
//      forwards from orig_ptr and backwards from orig_ptr, meeting in the middle.
//   4. RLE1 decode (SSE2 scan for 4 equal bytes, bulk memcpy/memset) straight into dst,
//      then slicing-by-8 CRC over the produced bytes.
#include "bz2_decoder.hpp"

#include <array>
#include <bit>
#include <cstring>

#if defined(__SSE2__) && !defined(BZ2_NO_SIMD)
#include <emmintrin.h>
#endif

#if defined(__GNUC__) || defined(__clang__)
#define BZ2_ALWAYS_INLINE __attribute__((always_inline))
#else
#define BZ2_ALWAYS_INLINE
#endif

namespace hylivo::io {
namespace {

constexpr std::uint32_t kMaxCodeLen = 20;
constexpr std::uint32_t kMaxAlpha = 258;
constexpr std::uint32_t kMaxGroups = 6;
constexpr std::uint32_t kMaxSelectorsUsed = 18002;
constexpr std::uint32_t kGroupSize = 50;
constexpr std::uint32_t kFastBits = 10;
constexpr std::uint32_t kLenShift = 9;  // table entry = sym | len << 9; len == 0 -> slow path
constexpr std::uint32_t kPad = 64;      // readable slack after the block buffer

constexpr std::uint64_t kBlockMagic = 0x314159265359ull;
constexpr std::uint64_t kEndMagic = 0x177245385090ull;

// ---------------------------------------------------------------------------------------------
// CRC-32, polynomial 0x04C11DB7, MSB first (bzip2 flavour), slicing by 8.
struct CrcTables {
  std::array<std::array<std::uint32_t, 256>, 8> t{};
};

constexpr CrcTables make_crc_tables() {
  CrcTables r{};
  for (std::uint32_t b = 0; b < 256; ++b) {
    std::uint32_t c = b << 24;
    for (int k = 0; k < 8; ++k) c = (c & 0x80000000u) ? (c << 1) ^ 0x04C11DB7u : (c << 1);
    r.t[0][b] = c;
  }
  for (std::uint32_t k = 1; k < 8; ++k)
    for (std::uint32_t b = 0; b < 256; ++b) {
      const std::uint32_t prev = r.t[k - 1][b];
      r.t[k][b] = (prev << 8) ^ r.t[0][prev >> 24];
    }
  return r;
}

constexpr CrcTables kCrc = make_crc_tables();

inline std::uint32_t load_be32(const std::uint8_t* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) |
         std::uint32_t(p[3]);
}

inline std::uint64_t load_be64(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  if constexpr (std::endian::native == std::endian::little) {
#if defined(__GNUC__) || defined(__clang__)
    v = __builtin_bswap64(v);
#else
    v = ((v & 0x00000000000000FFull) << 56) | ((v & 0x000000000000FF00ull) << 40) |
        ((v & 0x0000000000FF0000ull) << 24) | ((v & 0x00000000FF000000ull) << 8) |
        ((v & 0x000000FF00000000ull) >> 8) | ((v & 0x0000FF0000000000ull) >> 24) |
        ((v & 0x00FF000000000000ull) >> 40) | ((v & 0xFF00000000000000ull) >> 56);
#endif
  }
  return v;
}

[[gnu::noinline]] std::uint32_t crc_update(std::uint32_t crc, const std::uint8_t* p, std::size_t n) {
  const auto& t = kCrc.t;
  while (n >= 8) {
    const std::uint32_t a = crc ^ load_be32(p);
    const std::uint32_t b = load_be32(p + 4);
    crc = t[7][a >> 24] ^ t[6][(a >> 16) & 0xFF] ^ t[5][(a >> 8) & 0xFF] ^ t[4][a & 0xFF] ^
          t[3][b >> 24] ^ t[2][(b >> 16) & 0xFF] ^ t[1][(b >> 8) & 0xFF] ^ t[0][b & 0xFF];
    p += 8;
    n -= 8;
  }
  while (n--) crc = (crc << 8) ^ t[0][(crc >> 24) ^ *p++];
  return crc;
}

// ---------------------------------------------------------------------------------------------
// MSB-first bit reader. `buf` holds `bits` valid bits left-aligned (bits below them are either
// zero or the genuine following stream bits). Past the end of src it feeds virtual zero bytes and
// counts them, so truncation is detected afterwards by truncated().
// Tops `buf` up to at least 56 valid bits (the state of a BitReader, or the decode loop's local copy of it,
// which stays in registers).
BZ2_ALWAYS_INLINE inline void refill_bits(const std::uint8_t*& p, const std::uint8_t* end, std::uint64_t& buf,
                                          std::uint32_t& bits, std::size_t& virt) {
  if (end - p >= 8) {
    buf |= load_be64(p) >> bits;
    p += (63 - bits) >> 3;
    bits |= 56;
  } else {
    while (bits <= 48) {
      std::uint64_t v = 0;
      if (p < end)
        v = *p++;
      else
        ++virt;
      buf |= v << (56 - bits);
      bits += 8;
    }
  }
}

struct BitReader {
  const std::uint8_t* p;
  const std::uint8_t* end;
  std::uint64_t buf = 0;
  std::uint32_t bits = 0;
  std::size_t virt = 0;

  void refill() { refill_bits(p, end, buf, bits, virt); }
  // 1 <= n <= 32
  std::uint32_t get(std::uint32_t n) {
    if (bits < n) refill();
    const std::uint32_t v = std::uint32_t(buf >> (64 - n));
    buf <<= n;
    bits -= n;
    return v;
  }
  bool truncated() const { return virt * 8 > bits; }
};

// ---------------------------------------------------------------------------------------------
struct HuffTable {
  std::uint16_t fast[1u << kFastBits];
  std::uint64_t limit[kMaxCodeLen + 2];  // left-justified (32 bit) end of the codes of length L
  std::uint32_t start[kMaxCodeLen + 2];  // left-justified first code of length L
  std::uint32_t base[kMaxCodeLen + 2];   // index into perm of the first code of length L
  std::uint16_t perm[kMaxAlpha];         // symbols sorted by (length, symbol)
  std::uint32_t max_len;
};

bool build_table(HuffTable& t, const std::uint8_t* lens, std::uint32_t alpha_size) {
  std::uint32_t count[kMaxCodeLen + 2] = {};
  for (std::uint32_t i = 0; i < alpha_size; ++i) count[lens[i]]++;
  std::uint64_t kraft = 0;
  for (std::uint32_t L = 1; L <= kMaxCodeLen; ++L) kraft += std::uint64_t(count[L]) << (kMaxCodeLen - L);
  if (kraft > (std::uint64_t(1) << kMaxCodeLen)) return false;  // over-subscribed: not a prefix code

  std::uint32_t off[kMaxCodeLen + 2];
  off[1] = 0;
  for (std::uint32_t L = 1; L <= kMaxCodeLen; ++L) off[L + 1] = off[L] + count[L];
  for (std::uint32_t L = 1; L <= kMaxCodeLen + 1; ++L) t.base[L] = off[L];
  for (std::uint32_t i = 0; i < alpha_size; ++i) t.perm[off[lens[i]]++] = std::uint16_t(i);

  std::uint32_t code = 0;
  t.max_len = 0;
  for (std::uint32_t L = 1; L <= kMaxCodeLen; ++L) {
    t.start[L] = code << (32 - L);
    t.limit[L] = std::uint64_t(code + count[L]) << (32 - L);
    code = (code + count[L]) << 1;
    if (count[L]) t.max_len = L;
  }

  std::memset(t.fast, 0, sizeof(t.fast));
  for (std::uint32_t L = 1; L <= kFastBits; ++L) {
    const std::uint32_t first = t.start[L] >> (32 - L);
    const std::uint32_t span = 1u << (kFastBits - L);
    for (std::uint32_t k = 0; k < count[L]; ++k) {
      const std::uint16_t e = std::uint16_t(t.perm[t.base[L] + k] | (L << kLenShift));
      std::uint16_t* dst = t.fast + ((first + k) << (kFastBits - L));
      for (std::uint32_t s = 0; s < span; ++s) dst[s] = e;
    }
  }
  return true;
}

// Codes longer than kFastBits (and invalid bit patterns of incomplete codes). -1 if invalid.
[[gnu::noinline]] int decode_slow(const HuffTable& t, std::uint64_t buf) {
  const std::uint32_t w = std::uint32_t(buf >> 32);
  for (std::uint32_t L = kFastBits + 1; L <= t.max_len; ++L)
    if (w < t.limit[L])
      return int(t.perm[t.base[L] + ((w - t.start[L]) >> (32 - L))] | (L << kLenShift));
  return -1;
}

// Move mtf[idx] (== b) to the front, shifting mtf[0..idx) up by one. mtf is 16-byte aligned
// and 256 bytes long.
inline void mtf_to_front(std::uint8_t* mtf, std::uint32_t idx, std::uint8_t b) {
#if defined(__SSE2__) && !defined(BZ2_NO_SIMD)
  // kMasks4[i]: 64 bytes, 0xFF at positions <= i (the ones that shift)
  struct Masks4 {
    alignas(16) std::uint8_t m[64][4][16];
    constexpr Masks4() : m{} {
      for (int i = 0; i < 64; ++i)
        for (int k = 0; k < 64; ++k) m[i][k / 16][k % 16] = k <= i ? 255 : 0;
    }
  };
  alignas(16) static constexpr Masks4 kMasks4Obj{};
  const auto& kMasks4 = kMasks4Obj.m;
  __m128i* M = reinterpret_cast<__m128i*>(mtf);
  const __m128i bv = _mm_cvtsi32_si128(int(b));
  if (idx < 64) {  // branch-free for the four first chunks
    const __m128i* mk = reinterpret_cast<const __m128i*>(kMasks4[idx]);
    const __m128i c0 = _mm_load_si128(M);
    const __m128i c1 = _mm_load_si128(M + 1);
    const __m128i c2 = _mm_load_si128(M + 2);
    const __m128i c3 = _mm_load_si128(M + 3);
    const __m128i s0 = _mm_or_si128(_mm_slli_si128(c0, 1), bv);
    const __m128i s1 = _mm_or_si128(_mm_slli_si128(c1, 1), _mm_srli_si128(c0, 15));
    const __m128i s2 = _mm_or_si128(_mm_slli_si128(c2, 1), _mm_srli_si128(c1, 15));
    const __m128i s3 = _mm_or_si128(_mm_slli_si128(c3, 1), _mm_srli_si128(c2, 15));
    const __m128i m0 = _mm_load_si128(mk), m1 = _mm_load_si128(mk + 1);
    const __m128i m2 = _mm_load_si128(mk + 2), m3 = _mm_load_si128(mk + 3);
    _mm_store_si128(M, _mm_or_si128(_mm_and_si128(m0, s0), _mm_andnot_si128(m0, c0)));
    _mm_store_si128(M + 1, _mm_or_si128(_mm_and_si128(m1, s1), _mm_andnot_si128(m1, c1)));
    _mm_store_si128(M + 2, _mm_or_si128(_mm_and_si128(m2, s2), _mm_andnot_si128(m2, c2)));
    _mm_store_si128(M + 3, _mm_or_si128(_mm_and_si128(m3, s3), _mm_andnot_si128(m3, c3)));
    return;
  }
  const __m128i mask = _mm_load_si128(reinterpret_cast<const __m128i*>(kMasks4[idx & 15][0]));
  std::uint32_t hi = idx >> 4;
  __m128i cur = _mm_load_si128(M + hi);
  __m128i lower = _mm_load_si128(M + hi - 1);
  __m128i sh = _mm_or_si128(_mm_slli_si128(cur, 1), _mm_srli_si128(lower, 15));
  _mm_store_si128(M + hi, _mm_or_si128(_mm_and_si128(mask, sh), _mm_andnot_si128(mask, cur)));
  cur = lower;
  for (--hi; hi > 0; --hi) {
    lower = _mm_load_si128(M + hi - 1);
    _mm_store_si128(M + hi, _mm_or_si128(_mm_slli_si128(cur, 1), _mm_srli_si128(lower, 15)));
    cur = lower;
  }
  _mm_store_si128(M, _mm_or_si128(_mm_slli_si128(cur, 1), bv));
#else
  std::memmove(mtf + 1, mtf, idx);
  mtf[0] = b;
#endif
}

// First j >= i with in[j] == in[j+1] == in[j+2] == in[j+3] and j + 3 < n, else n.
// in must be readable up to in[n + 32).
inline std::uint32_t find_run4(const std::uint8_t* in, std::uint32_t i, std::uint32_t n) {
#if defined(__SSE2__) && !defined(BZ2_NO_SIMD)
  while (i + 3 < n) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i + 1));
    const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i + 2));
    const __m128i d = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i + 3));
    const __m128i eq = _mm_and_si128(_mm_and_si128(_mm_cmpeq_epi8(a, b), _mm_cmpeq_epi8(b, c)),
                                     _mm_cmpeq_epi8(c, d));
    const unsigned mask = unsigned(_mm_movemask_epi8(eq));
    if (mask) {
      const std::uint32_t r = i + std::uint32_t(std::countr_zero(mask));
      return r + 3 < n ? r : n;
    }
    i += 16;
  }
  return n;
#else
  for (; i + 3 < n; ++i)
    if (in[i] == in[i + 1] && in[i] == in[i + 2] && in[i] == in[i + 3]) return i;
  return n;
#endif
}

}  // namespace

// ---------------------------------------------------------------------------------------------
struct Bz2Decoder::Workspace {
  HuffTable tables[kMaxGroups];
  std::uint8_t selectors[kMaxSelectorsUsed];
  std::uint8_t lens[kMaxGroups][kMaxAlpha];
  alignas(64) std::uint8_t mtf[256 + 64];
  std::uint32_t counts[256];
};

Bz2Decoder::Bz2Decoder() = default;
Bz2Decoder::~Bz2Decoder() = default;
Bz2Decoder::Bz2Decoder(Bz2Decoder&&) noexcept = default;
Bz2Decoder& Bz2Decoder::operator=(Bz2Decoder&&) noexcept = default;

void Bz2Decoder::reserve(std::uint32_t block_max) {
  if (!ws_) ws_ = std::make_unique<Workspace>();
  if (capacity_ >= block_max) return;
  block_.assign(std::size_t(block_max) + kPad, 0);
  fwd_.assign(block_max, 0);
  bwd_.assign(block_max, 0);
  capacity_ = block_max;
}

namespace {

// Huffman + MTF stage of one block: fills block[0..n) with the BWT last column and
// ws.counts with its histogram. Returns nullptr on success or an error string.
[[gnu::noinline]] const char* decode_block(Bz2Decoder::Workspace& ws, BitReader& br, std::uint8_t* block,
                                          std::uint32_t block_max, std::uint32_t& n_out) {
  // --- symbol map
  std::uint8_t seq_to_unseq[256];
  std::uint32_t n_in_use = 0;
  const std::uint32_t used16 = br.get(16);
  for (std::uint32_t i = 0; i < 16; ++i) {
    if (used16 & (0x8000u >> i)) {
      const std::uint32_t m = br.get(16);
      for (std::uint32_t j = 0; j < 16; ++j)
        if (m & (0x8000u >> j)) seq_to_unseq[n_in_use++] = std::uint8_t(i * 16 + j);
    }
  }
  if (n_in_use == 0) return "no symbols in use";
  const std::uint32_t alpha_size = n_in_use + 2;

  // --- selectors
  const std::uint32_t n_groups = br.get(3);
  if (n_groups < 2 || n_groups > kMaxGroups) return "bad huffman group count";
  const std::uint32_t n_selectors = br.get(15);
  if (n_selectors == 0) return "bad selector count";
  {
    std::uint8_t pos[kMaxGroups] = {0, 1, 2, 3, 4, 5};
    for (std::uint32_t s = 0; s < n_selectors; ++s) {
      std::uint32_t j = 0;
      while (br.get(1)) {
        if (++j >= n_groups) return "bad selector";
      }
      const std::uint8_t v = pos[j];
      for (; j > 0; --j) pos[j] = pos[j - 1];
      pos[0] = v;
      if (s < kMaxSelectorsUsed) ws.selectors[s] = v;
    }
  }
  const std::uint32_t n_sel_used = n_selectors < kMaxSelectorsUsed ? n_selectors : kMaxSelectorsUsed;

  // --- code lengths and tables
  for (std::uint32_t t = 0; t < n_groups; ++t) {
    std::uint32_t curr = br.get(5);
    for (std::uint32_t i = 0; i < alpha_size; ++i) {
      for (;;) {
        if (curr < 1 || curr > kMaxCodeLen) return "bad code length";
        if (!br.get(1)) break;
        if (br.get(1))
          --curr;
        else
          ++curr;
      }
      ws.lens[t][i] = std::uint8_t(curr);
    }
    if (!build_table(ws.tables[t], ws.lens[t], alpha_size)) return "bad huffman code";
  }
  if (br.truncated()) return "truncated stream";

  // --- Huffman / RUNA-RUNB / MTF
  std::uint8_t* mtf = ws.mtf;
  for (std::uint32_t i = 0; i < n_in_use; ++i) mtf[i] = seq_to_unseq[i];
  std::uint32_t* counts = ws.counts;
  std::memset(counts, 0, 256 * sizeof(std::uint32_t));

  const std::uint8_t* p = br.p;
  const std::uint8_t* const end = br.end;
  std::uint64_t buf = br.buf;
  std::uint32_t bits = br.bits;
  std::size_t virt = br.virt;

  const std::uint32_t eob = n_in_use + 1;
  // `out` may run up to kGroupSize past block_max inside a group (block has kPad slack); it is
  // checked after every group and before every run fill.
  std::uint32_t out = 0, run_len = 0, run_bit = 1, sel_idx = 0;
  const char* err = nullptr;

  enum : int { kNext = 0, kEob = 1, kErr = 2 };
  // Decodes and applies one symbol; needs >= kMaxCodeLen valid bits in buf.
  auto step = [&](const HuffTable& ht) BZ2_ALWAYS_INLINE -> int {
    std::uint32_t e = ht.fast[buf >> (64 - kFastBits)];
    if (e < (1u << kLenShift)) [[unlikely]] {
      const int r = decode_slow(ht, buf);
      if (r < 0) {
        err = "bad huffman code";
        return kErr;
      }
      e = std::uint32_t(r);
    }
    const std::uint32_t len = e >> kLenShift;
    const std::uint32_t sym = e & ((1u << kLenShift) - 1);
    buf <<= len;
    bits -= len;
    if (sym <= 1) {  // RUNA / RUNB
      run_len += run_bit << sym;
      run_bit <<= 1;
      if (run_bit > (1u << 20)) [[unlikely]] {
        err = "zero run too long";
        return kErr;
      }
      return kNext;
    }
    if (run_len) {
      if (out + run_len > block_max) [[unlikely]] {
        err = "block too large";
        return kErr;
      }
      const std::uint8_t b = mtf[0];
      std::memset(block + out, b, run_len);
      counts[b] += run_len;
      out += run_len;
      run_len = 0;
      run_bit = 1;
    }
    if (sym == eob) [[unlikely]]
      return kEob;
    const std::uint32_t idx = sym - 1;
    const std::uint8_t b = mtf[idx];
    mtf_to_front(mtf, idx, b);
    block[out++] = b;
    counts[b]++;
    return kNext;
  };

  for (;;) {
    if (sel_idx >= n_sel_used) [[unlikely]] {
      err = "selector overflow";
      break;
    }
    const HuffTable& ht = ws.tables[ws.selectors[sel_idx++]];
    int r = kNext;
    // a group consumes at most kGroupSize * kMaxCodeLen bits = 125 bytes
    if (end - p >= 136) [[likely]] {
      for (std::uint32_t g = 0; g < kGroupSize; g += 2) {
        buf |= load_be64(p) >> bits;
        p += (63 - bits) >> 3;
        bits |= 56;
        if ((r = step(ht)) != kNext) break;
        if ((r = step(ht)) != kNext) break;
      }
    } else {
      for (std::uint32_t g = 0; g < kGroupSize; ++g) {
        refill_bits(p, end, buf, bits, virt);
        if ((r = step(ht)) != kNext) break;
      }
    }
    if (out > block_max) [[unlikely]] {
      err = "block too large";
      break;
    }
    if (r == kEob) break;
    if (r == kErr) break;
  }
  br.p = p;
  br.buf = buf;
  br.bits = bits;
  br.virt = virt;
  if (br.truncated()) return "truncated stream";
  if (err) return err;
  n_out = out;
  return nullptr;
}

// RLE1 decode of in[0..n) (readable up to n + 32) into dst starting at o. false on overflow.
[[gnu::noinline]] bool rle1_decode(const std::uint8_t* in, std::uint32_t n, std::uint8_t* dst,
                                  std::size_t dst_size, std::size_t& o) {
  std::uint32_t i = 0;
  while (i < n) {
    const std::uint32_t j = find_run4(in, i, n);
    if (j >= n) {
      const std::size_t len = n - i;
      if (len > dst_size - o) return false;
      std::memcpy(dst + o, in + i, len);
      o += len;
      return true;
    }
    const std::size_t len = std::size_t(j) + 4 - i;
    if (len > dst_size - o) return false;
    std::memcpy(dst + o, in + i, len);
    o += len;
    if (j + 4 >= n) return true;  // run of 4 at the very end without a count byte
    const std::size_t cnt = in[j + 4];
    if (cnt > dst_size - o) return false;
    std::memset(dst + o, in[j], cnt);
    o += cnt;
    i = j + 5;
  }
  return true;
}

// Inverse BWT, step 1: from the last column blk[0..n) and its histogram build, in one pass,
//   fwd[i] = (row holding text[s_i + 1]) << 8 | F[i]   (F = first column, text[s_i])
//   bwd[j] = LF(j) << 8 | L[j]                          (L[j] = text[s_j - 1])
[[gnu::noinline]] void bwt_build(const std::uint8_t* blk, std::uint32_t n, const std::uint32_t* counts,
                                std::uint32_t* fwd, std::uint32_t* bwd) {
  {
    std::uint32_t C[256];
    std::uint32_t sum = 0;
    for (std::uint32_t c = 0; c < 256; ++c) {
      C[c] = sum;
      sum += counts[c];
    }
    for (std::uint32_t j = 0; j < n; ++j) {
      const std::uint32_t c = blk[j];
      const std::uint32_t i = C[c]++;
      fwd[i] = (j << 8) | c;
      bwd[j] = (i << 8) | c;
    }
  }
}

// Inverse BWT, step 2: the walk is bound by the latency of dependent cache misses, so follow two
// independent chains: forwards from orig_ptr (row of text[0]) and backwards from it.
[[gnu::noinline]] void bwt_walk(std::uint8_t* blk, std::uint32_t n, std::uint32_t orig_ptr,
                               const std::uint32_t* fwd, const std::uint32_t* bwd) {
  // --- walk two chains: forwards from orig_ptr (text[0], text[1], ...) and backwards
  // (text[n-1], text[n-2], ...), written into blk (no longer needed).
  {
    std::uint32_t f = orig_ptr, b = orig_ptr;
    const std::uint32_t half = n / 2;
    std::uint8_t* lo = blk;
    std::uint8_t* hi_p = blk + n - 1;
    for (std::uint32_t k = 0; k < half; ++k) {
      const std::uint32_t ef = fwd[f];
      const std::uint32_t eb = bwd[b];
      lo[k] = std::uint8_t(ef);
      *(hi_p - k) = std::uint8_t(eb);
      f = ef >> 8;
      b = eb >> 8;
    }
    if (n & 1) blk[half] = std::uint8_t(fwd[f]);
  }
}

}  // namespace

Bz2Status Bz2Decoder::decompress(std::span<const std::uint8_t> src, std::span<std::uint8_t> dst,
                                 std::string& error) {
  auto fail = [&](const char* msg) {
    error = msg;
    return Bz2Status::corrupt;
  };
  if (src.size() < 4) return fail(src.empty() ? "empty input" : "truncated stream");
  if (src[0] != 'B' || src[1] != 'Z' || src[2] != 'h' || src[3] < '1' || src[3] > '9')
    return fail("bad stream header");
  const std::uint32_t block_max = std::uint32_t(src[3] - '0') * 100000u;
  reserve(block_max);

  BitReader br{src.data() + 4, src.data() + src.size()};
  std::uint8_t* const blk = block_.data();
  std::uint32_t* const fwd = fwd_.data();
  std::uint32_t* const bwd = bwd_.data();
  std::uint8_t* const out = dst.data();
  const std::size_t out_size = dst.size();
  std::size_t out_pos = 0;
  std::uint32_t combined = 0;

  for (;;) {
    const std::uint64_t hi = br.get(24);
    const std::uint64_t magic = (hi << 24) | br.get(24);
    if (br.truncated()) return fail("truncated stream");
    if (magic == kEndMagic) {
      const std::uint32_t stored = br.get(32);
      if (br.truncated()) return fail("truncated stream");
      if (stored != combined) return fail("combined crc mismatch");
      if (out_pos != out_size) return fail("output shorter than destination size");
      return Bz2Status::ok;
    }
    if (magic != kBlockMagic) return fail("bad block magic");
    const std::uint32_t stored_crc = br.get(32);
    if (br.get(1)) {
      error = "randomised block";
      return Bz2Status::unsupported;
    }
    const std::uint32_t orig_ptr = br.get(24);

    std::uint32_t n = 0;
    if (const char* err = decode_block(*ws_, br, blk, block_max, n)) return fail(err);
    if (orig_ptr >= n) return fail("bad origin pointer");

    bwt_build(blk, n, ws_->counts, fwd, bwd);
    bwt_walk(blk, n, orig_ptr, fwd, bwd);
    // --- RLE1 into dst, then CRC of what was produced
    const std::size_t block_start = out_pos;
    if (!rle1_decode(blk, n, out, out_size, out_pos)) return fail("output exceeds destination size");
    const std::uint32_t crc = ~crc_update(0xFFFFFFFFu, out + block_start, out_pos - block_start);
    if (crc != stored_crc) return fail("block crc mismatch");
    combined = ((combined << 1) | (combined >> 31)) ^ crc;
  }
}

}  // namespace hylivo::io
