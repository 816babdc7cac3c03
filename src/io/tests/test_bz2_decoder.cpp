// Bz2Decoder against libbz2: round trips over every block size and the run-length edge cases, corrupt and
// truncated streams, oversized blocks (a small encoder here writes streams libbz2 cannot), decoder reuse.
#include <bzlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../bz2_decoder.hpp"

namespace {

using hylivo::io::Bz2Decoder;
using hylivo::io::Bz2Status;
using Bytes = std::vector<std::uint8_t>;


// A failed check with a printf-style message (the checks run in loops over thousands of inputs).
#define CHECK(cond, ...)                                                   \
  do {                                                                     \
    if (!(cond)) {                                                         \
      char message[256];                                                   \
      std::snprintf(message, sizeof message, __VA_ARGS__);                 \
      ADD_FAILURE() << #cond << ": " << message;                           \
    }                                                                      \
  } while (0)

Bytes compress(const Bytes& in, int block_size, int work_factor) {
  unsigned int cap = unsigned(in.size() + in.size() / 50 + 1024);
  Bytes out(cap);
  char dummy = 0;
  char* srcp = in.empty() ? &dummy : const_cast<char*>(reinterpret_cast<const char*>(in.data()));
  int rc = BZ2_bzBuffToBuffCompress(reinterpret_cast<char*>(out.data()), &cap, srcp,
                                    unsigned(in.size()), block_size, 0, work_factor);
  if (rc != BZ_OK) {
    ADD_FAILURE() << "libbz2 compress failed rc=" << rc;
    return {};
  }
  out.resize(cap);
  return out;
}

Bz2Decoder shared_decoder;  // one for every check: exercises buffer reuse across block sizes

Bz2Status decode(const Bytes& src, std::size_t dst_size, Bytes& dst, std::string& err) {
  dst.assign(dst_size, 0xCD);
  return shared_decoder.decompress(src, dst, err);
}

void round_trip(const Bytes& data, const char* label) {
  const int kBlock[] = {1, 5, 9};
  const int kWork[] = {0, 30};
  for (int bs : kBlock)
    for (int wf : kWork) {
      const Bytes c = compress(data, bs, wf);
      Bytes out;
      std::string err;
      const Bz2Status st = decode(c, data.size(), out, err);
      CHECK(st == Bz2Status::ok, "%s bs=%d wf=%d size=%zu err=%s", label, bs, wf, data.size(), err.c_str());
      CHECK(out == data, "%s bs=%d wf=%d size=%zu output differs", label, bs, wf, data.size());
    }
}

// ---------------------------------------------------------------- data generators
Bytes random_bytes(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Bytes b(n);
  for (auto& x : b) x = std::uint8_t(rng());
  return b;
}

Bytes text_like(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::string> vocab;
  const char* letters = "etaoinshrdlcumwfgypbvkjxqz";
  for (int i = 0; i < 2000; ++i) {
    int len = 1 + int(rng() % 9);
    std::string w;
    for (int k = 0; k < len; ++k) w += letters[std::min<int>(25, int(std::abs(std::normal_distribution<double>(0, 7)(rng))))];
    vocab.push_back(w);
  }
  Bytes b;
  b.reserve(n + 32);
  std::uniform_real_distribution<double> u(0, 1);
  while (b.size() < n) {
    // Zipf-ish word choice
    const double r = u(rng);
    const std::size_t idx = std::size_t(std::pow(r, 3.0) * double(vocab.size()));
    const std::string& w = vocab[std::min(idx, vocab.size() - 1)];
    for (char ch : w) b.push_back(std::uint8_t(ch));
    const unsigned p = unsigned(rng() % 100);
    if (p < 5)
      b.push_back('.'), b.push_back(' ');
    else if (p < 8)
      b.push_back(','), b.push_back(' ');
    else if (p < 10)
      b.push_back('\n');
    else
      b.push_back(' ');
  }
  b.resize(n);
  return b;
}

Bytes image_like(int w, int h, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Bytes b(std::size_t(w) * h * 3);
  std::size_t k = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        int v = (x * (c + 1) / 3 + y / 2 + c * 40) & 255;
        v += int(rng() % 7) - 3;
        b[k++] = std::uint8_t(std::clamp(v, 0, 255));
      }
  return b;
}

// ---------------------------------------------------------------- minimal own encoder
// Builds a valid-format stream for the text (ab)^k, whose BWT is b^k a^k (orig_ptr 0).
struct BitWriter {
  Bytes out;
  std::uint64_t acc = 0;
  int n = 0;
  void put(std::uint32_t nbits, std::uint64_t v) {
    for (int i = int(nbits) - 1; i >= 0; --i) {
      acc = (acc << 1) | ((v >> i) & 1);
      if (++n == 8) {
        out.push_back(std::uint8_t(acc));
        acc = 0;
        n = 0;
      }
    }
  }
  void flush() {
    while (n) put(1, 0);
  }
};

std::uint32_t ref_crc(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= std::uint32_t(p[i]) << 24;
    for (int k = 0; k < 8; ++k) c = (c & 0x80000000u) ? (c << 1) ^ 0x04C11DB7u : (c << 1);
  }
  return ~c;
}

void put_run(std::vector<int>& syms, std::uint32_t r) {
  while (r > 0) {
    if (r & 1) {
      syms.push_back(0);
      r = (r - 1) / 2;
    } else {
      syms.push_back(1);
      r = (r - 2) / 2;
    }
  }
}

Bytes ab_stream(char level, std::uint32_t k, Bytes& text) {
  text.clear();
  for (std::uint32_t i = 0; i < k; ++i) text.push_back('a'), text.push_back('b');
  std::vector<int> syms;
  syms.push_back(2);
  put_run(syms, k - 1);
  syms.push_back(2);
  put_run(syms, k - 1);
  syms.push_back(3);
  const std::uint32_t crc = ref_crc(text.data(), text.size());
  BitWriter w;
  w.put(8, 'B'), w.put(8, 'Z'), w.put(8, 'h'), w.put(8, std::uint8_t(level));
  w.put(24, 0x314159), w.put(24, 0x265359);
  w.put(32, crc);
  w.put(1, 0);
  w.put(24, 0);                   // orig_ptr
  w.put(16, 0x8000u >> 6);        // range 0x60..0x6F
  w.put(16, (0x8000u >> 1) | (0x8000u >> 2));  // 'a', 'b'
  w.put(3, 2);                    // n_groups
  const std::uint32_t n_sel = std::uint32_t((syms.size() + 49) / 50);
  w.put(15, n_sel);
  for (std::uint32_t s = 0; s < n_sel; ++s) w.put(1, 0);
  for (int g = 0; g < 2; ++g) {
    w.put(5, 2);
    for (int i = 0; i < 4; ++i) w.put(1, 0);
  }
  for (int s : syms) w.put(2, std::uint32_t(s));
  w.put(24, 0x177245), w.put(24, 0x385090);
  w.put(32, crc);  // combined = rotl(0,1) ^ crc
  w.flush();
  return w.out;
}

int libbz2_decode(const Bytes& c, std::size_t size, Bytes& out) {
  out.assign(size + 16, 0);
  unsigned int cap = unsigned(out.size());
  int rc = BZ2_bzBuffToBuffDecompress(reinterpret_cast<char*>(out.data()), &cap,
                                      const_cast<char*>(reinterpret_cast<const char*>(c.data())),
                                      unsigned(c.size()), 0, 0);
  out.resize(cap);
  return rc;
}

// ---------------------------------------------------------------- corruption helpers
void truncation_test(const Bytes& c, const Bytes& data, const char* label) {
  const std::size_t S = c.size();
  const std::size_t n_pos = std::min<std::size_t>(200, S);
  for (std::size_t k = 0; k < n_pos; ++k) {
    std::size_t pos = (S <= 200) ? k : (k * (S - 1)) / (n_pos - 1);
    if (k >= 190 && S > 200) pos = S - 1 - (k - 190);  // the last bytes
    if (pos >= S) continue;
    Bytes t(c.begin(), c.begin() + std::ptrdiff_t(pos));
    Bytes out;
    std::string err;
    const Bz2Status st = decode(t, data.size(), out, err);
    CHECK(st == Bz2Status::corrupt, "%s truncated at %zu/%zu gave status %d", label, pos, S, int(st));
  }
}

void bit_flip_test(const Bytes& c, const Bytes& data, int flips, std::uint64_t seed, const char* label) {
  std::mt19937_64 rng(seed);
  for (int f = 0; f < flips; ++f) {
    Bytes t = c;
    // every other flip lands in the first 100 bytes (block header, selectors, code lengths)
    const std::size_t range = (f & 1) ? std::min<std::size_t>(t.size(), 100) : t.size();
    const std::size_t bit = rng() % (range * 8);
    t[bit / 8] ^= std::uint8_t(0x80u >> (bit % 8));
    Bytes out;
    std::string err;
    const Bz2Status st = decode(t, data.size(), out, err);
    if (st == Bz2Status::ok) {
      CHECK(out == data, "%s bit flip %zu gave ok with different output", label, bit);
    } else if (st == Bz2Status::corrupt) {
      CHECK(!err.empty(), "%s corrupt without error text", label);
    }
  }
}

}  // namespace

TEST(Bz2Decoder, RoundTripsLibbz2StreamsOfEveryBlockSize) {

  round_trip({}, "empty");
  round_trip({0x42}, "1 byte");
  round_trip({0x00}, "1 zero byte");
  {
    Bytes all(256);
    for (int i = 0; i < 256; ++i) all[i] = std::uint8_t(i);
    round_trip(all, "all 256 values");
    Bytes all4;
    for (int r = 0; r < 4; ++r)
      for (int i = 0; i < 256; ++i) all4.push_back(std::uint8_t(255 - i));
    round_trip(all4, "all 256 values x4");
  }
  // runs of one byte: all lengths 1..1000 at block sizes 1 and 9 (wf 0); full matrix on edge cases
  for (int len = 1; len <= 1000; ++len) {
    Bytes d(std::size_t(len), std::uint8_t('x'));
    for (int bs : {1, 9}) {
      const Bytes c = compress(d, bs, 0);
      Bytes out;
      std::string err;
      CHECK(decode(c, d.size(), out, err) == Bz2Status::ok && out == d, "run len %d bs %d: %s", len, bs, err.c_str());
    }
  }
  for (int len : {1, 2, 3, 4, 5, 6, 254, 255, 256, 257, 258, 259, 260, 261, 511, 512, 1000, 1000000}) {
    Bytes d(std::size_t(len), std::uint8_t(0xAB));
    round_trip(d, "single-byte run");
    // run embedded between other bytes
    Bytes e;
    e.push_back(1);
    e.insert(e.end(), std::size_t(len), 7);
    e.push_back(2);
    e.insert(e.end(), std::size_t(len), 7);
    round_trip(e, "embedded run");
  }
  {
    // many runs of different lengths (RLE1 edge cases mixed)
    std::mt19937_64 rng(7);
    Bytes d;
    while (d.size() < 300000) {
      const int lens[] = {1, 2, 3, 4, 5, 6, 7, 250, 251, 252, 253, 254, 255, 256, 259, 260, 300, 520};
      const int l = lens[rng() % 18];
      d.insert(d.end(), std::size_t(l), std::uint8_t(rng() % 3));
    }
    round_trip(d, "mixed runs");
  }
  round_trip(random_bytes(1000, 1), "random 1k");
  round_trip(random_bytes(1000000, 2), "random 1M");
  round_trip(text_like(1500000, 3), "text 1.5M");
  round_trip(text_like(50000, 4), "text 50k");
  {
    std::mt19937_64 rng(5);
    Bytes two(700000);
    for (auto& x : two) x = (rng() % 5 == 0) ? 'b' : 'a';
    round_trip(two, "two symbols");
    Bytes two_alt(200001);
    for (std::size_t i = 0; i < two_alt.size(); ++i) two_alt[i] = (i & 1) ? 0xFF : 0x00;
    round_trip(two_alt, "alternating");
    Bytes one(123457, 0);
    round_trip(one, "one symbol zeros");
  }
  round_trip(image_like(640, 480, 6), "image 640x480");
  {
    // several blocks at block size 1 (3 MB)
    Bytes big = text_like(1000000, 8);
    Bytes r = random_bytes(1000000, 9);
    Bytes im = image_like(640, 520, 10);
    big.insert(big.end(), r.begin(), r.end());
    big.insert(big.end(), im.begin(), im.end());
    const Bytes c = compress(big, 1, 30);
    Bytes out;
    std::string err;
    CHECK(decode(c, big.size(), out, err) == Bz2Status::ok && out == big, "3MB bs1: %s", err.c_str());
  }
  {
    // small random inputs of many sizes and alphabets
    std::mt19937_64 rng(11);
    for (int it = 0; it < 300; ++it) {
      const std::size_t n = rng() % 3000;
      const unsigned alpha = 1 + unsigned(rng() % 256);
      Bytes d(n);
      for (auto& x : d) x = std::uint8_t((rng() % alpha) * (256 / alpha));
      const Bytes c = compress(d, 1 + int(rng() % 9), int(rng() % 2) * 30);
      Bytes out;
      std::string err;
      CHECK(decode(c, d.size(), out, err) == Bz2Status::ok && out == d, "small random %d: %s", it, err.c_str());
    }
  }
}

TEST(Bz2Decoder, CorruptTruncatedAndOversizedStreamsAreErrors) {
  {
    const Bytes small = text_like(20000, 12);
    const Bytes cs = compress(small, 9, 30);
    truncation_test(cs, small, "text 20k");
    const Bytes multi = text_like(250000, 13);
    const Bytes cm = compress(multi, 1, 30);
    truncation_test(cm, multi, "text 250k bs1");
    const Bytes img = image_like(320, 240, 14);
    const Bytes ci = compress(img, 9, 0);
    truncation_test(ci, img, "image");

    bit_flip_test(cs, small, 500, 100, "text 20k");
    bit_flip_test(cm, multi, 500, 101, "text 250k bs1");
    bit_flip_test(ci, img, 500, 102, "image");
    const Bytes rnd = random_bytes(30000, 15);
    const Bytes cr = compress(rnd, 5, 30);
    bit_flip_test(cr, rnd, 500, 103, "random 30k");

    // wrong destination sizes
    for (const Bytes* pr : {&small, &multi, &img}) {
      const Bytes c = compress(*pr, 9, 30);
      Bytes out;
      std::string err;
      CHECK(decode(c, pr->size() - 1, out, err) == Bz2Status::corrupt, "dst one too small");
      CHECK(!err.empty(), "error text");
      CHECK(decode(c, pr->size() + 1, out, err) == Bz2Status::corrupt, "dst one too large");
      CHECK(decode(c, 0, out, err) == Bz2Status::corrupt, "dst empty");
      CHECK(decode(c, pr->size(), out, err) == Bz2Status::ok && std::equal(pr->begin(), pr->end(), out.begin()),
            "exact size after reuse");
      // trailing garbage after end of stream is ignored
      Bytes tg = c;
      for (int i = 0; i < 100; ++i) tg.push_back(std::uint8_t(i * 37));
      CHECK(decode(tg, pr->size(), out, err) == Bz2Status::ok && std::equal(pr->begin(), pr->end(), out.begin()),
            "trailing garbage");
    }
    {
      Bytes out;
      std::string err;
      const Bytes ce = compress({}, 9, 0);
      CHECK(decode(ce, 0, out, err) == Bz2Status::ok, "empty stream ok");
      CHECK(decode(ce, 1, out, err) == Bz2Status::corrupt, "empty stream, dst 1");
      CHECK(decode({}, 0, out, err) == Bz2Status::corrupt, "empty input");
      CHECK(decode({'B', 'Z', 'h'}, 0, out, err) == Bz2Status::corrupt, "3 byte input");
      CHECK(decode({'B', 'Z', 'h', '0'}, 0, out, err) == Bz2Status::corrupt, "BZh0");
      CHECK(decode({'B', 'Z', 'h', '9'}, 0, out, err) == Bz2Status::corrupt && err == "truncated stream",
            "header only: %s", err.c_str());
      CHECK(decode({'B', 'Z', 'h', ':'}, 0, out, err) == Bz2Status::corrupt, "BZh:");
      CHECK(decode({'B', 'Z', '0', '9'}, 0, out, err) == Bz2Status::corrupt, "BZ09");
    }
    {
      // garbage: pure random, and random after a valid header / block magic
      std::mt19937_64 rng(16);
      int n = 0;
      for (int it = 0; it < 3000; ++it) {
        Bytes g = random_bytes(1 + rng() % 4000, rng());
        if (it % 3 >= 1) {
          if (g.size() < 4) g.resize(4);
          g[0] = 'B', g[1] = 'Z', g[2] = 'h';
          g[3] = std::uint8_t('1' + rng() % 9);
        }
        if (it % 3 == 2 && g.size() > 10) {
          const std::uint8_t magic[] = {0x31, 0x41, 0x59, 0x26, 0x53, 0x59};
          std::memcpy(g.data() + 4, magic, 6);
          g.resize(std::max<std::size_t>(g.size(), 11));
        }
        Bytes out;
        std::string err;
        const Bz2Status st = decode(g, rng() % 10000, out, err);
        if (st != Bz2Status::ok) ++n;
      }
      CHECK(n == 3000, "garbage accepted %d", 3000 - n);
    }
    {
      // multi-byte mutations of a valid stream
      std::mt19937_64 rng(17);
      for (int it = 0; it < 1000; ++it) {
        Bytes t = cs;
        const int nm = 1 + int(rng() % 8);
        for (int m = 0; m < nm; ++m) t[rng() % t.size()] = std::uint8_t(rng());
        Bytes out;
        std::string err;
        const Bz2Status st = decode(t, small.size(), out, err);
        if (st == Bz2Status::ok) CHECK(out == small, "mutation ok with different output");
      }
    }
    {
      // randomised bit -> unsupported
      Bytes t = cs;
      t[14] |= 0x80;
      Bytes out;
      std::string err;
      CHECK(decode(t, small.size(), out, err) == Bz2Status::unsupported, "randomised: %s", err.c_str());
      // header claims smaller block size than the block has
      const Bytes c9 = compress(text_like(300000, 18), 9, 30);
      Bytes t1 = c9;
      t1[3] = '1';
      CHECK(decode(t1, 300000, out, err) == Bz2Status::corrupt, "BZh1 header with 300k block");
    }
    {
      // own-encoder streams: (ab)^k, block of exactly the maximum and one beyond it
      Bytes text, out, ref;
      std::string err;
      struct Case {
        char level;
        std::uint32_t k;
        bool valid;
      } cases[] = {{'9', 450000, true}, {'9', 450001, false}, {'1', 50000, true}, {'1', 50001, false}, {'9', 1, true}, {'9', 7, true}};
      for (const Case& cs2 : cases) {
        const Bytes c = ab_stream(cs2.level, cs2.k, text);
        const Bz2Status st = decode(c, text.size(), out, err);
        const int lrc = libbz2_decode(c, text.size(), ref);
        if (cs2.valid) {
          CHECK(st == Bz2Status::ok && out == text, "own stream k=%u level %c: %s", cs2.k, cs2.level, err.c_str());
          CHECK(lrc == BZ_OK && ref == text, "libbz2 on own stream k=%u rc=%d", cs2.k, lrc);
        } else {
          CHECK(st == Bz2Status::corrupt, "oversized block k=%u level %c accepted", cs2.k, cs2.level);
          CHECK(lrc != BZ_OK, "libbz2 accepted oversized block");
        }
      }
    }
  }
}

TEST(Bz2Decoder, FreshAndMovedDecodersDecode) {
  {
    // a fresh decoder per call, and a moved decoder
    const Bytes d = text_like(100000, 19);
    const Bytes c = compress(d, 3, 30);
    Bz2Decoder a;
    Bytes out(d.size());
    std::string err;
    CHECK(a.decompress(c, out, err) == Bz2Status::ok && out == d, "fresh decoder");
    Bz2Decoder b = std::move(a);
    std::fill(out.begin(), out.end(), 0);
    CHECK(b.decompress(c, out, err) == Bz2Status::ok && out == d, "moved decoder");
  }
}
