// A small PNG reader for 8-bit greyscale, non-interlaced images (what EuRoC's cam0 frames are), with its own
// inflate (RFC 1950/1951), so the real-frame kernel test needs neither OpenCV nor zlib and runs under qemu.
// Test support only: it checks structure enough to fail loudly, not every corner of the format.
#include "tests/kernels/orb/png_gray.h"

#include <array>
#include <cstdlib>
#include <fstream>
#include <iterator>

namespace attslam::kernels::orb::testing {
namespace {

std::uint32_t Be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

class BitReader {
 public:
  BitReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool failed() const { return failed_; }
  int Bit() {
    if (pos_ >= size_) {
      failed_ = true;
      return 0;
    }
    const int b = (data_[pos_] >> bit_) & 1;
    if (++bit_ == 8) {
      bit_ = 0;
      ++pos_;
    }
    return b;
  }
  int Bits(int n) {
    int v = 0;
    for (int i = 0; i < n; ++i) v |= Bit() << i;
    return v;
  }
  void AlignToByte() {
    if (bit_ != 0) {
      bit_ = 0;
      ++pos_;
    }
  }
  std::size_t pos() const { return pos_; }
  void Skip(std::size_t n) { pos_ += n; }
  const std::uint8_t* data() const { return data_; }
  std::size_t size() const { return size_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_, pos_ = 0;
  int bit_ = 0;
  bool failed_ = false;
};

// Canonical Huffman code: counts per length and symbols in code order.
struct Huffman {
  std::array<int, 16> count{};
  std::vector<int> symbol;
  void Build(const int* lengths, int n) {
    count.fill(0);
    for (int i = 0; i < n; ++i) ++count[static_cast<std::size_t>(lengths[i])];
    count[0] = 0;
    std::array<int, 16> offset{};
    for (int l = 1; l < 16; ++l)
      offset[static_cast<std::size_t>(l)] =
          offset[static_cast<std::size_t>(l) - 1] + count[static_cast<std::size_t>(l) - 1];
    symbol.assign(static_cast<std::size_t>(n), 0);
    for (int i = 0; i < n; ++i) {
      if (lengths[i] != 0) symbol[static_cast<std::size_t>(offset[static_cast<std::size_t>(lengths[i])]++)] = i;
    }
  }
  int Decode(BitReader& in) const {
    int code = 0, first = 0, index = 0;
    for (int l = 1; l < 16; ++l) {
      code |= in.Bit();
      const int c = count[static_cast<std::size_t>(l)];
      if (code - first < c) return symbol[static_cast<std::size_t>(index + code - first)];
      index += c;
      first = (first + c) << 1;
      code <<= 1;
      if (in.failed()) return -1;
    }
    return -1;
  }
};

constexpr int kLengthBase[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                 31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr int kLengthExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                  2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
constexpr int kDistBase[30] = {1,   2,   3,   4,   5,   7,    9,    13,   17,   25,   33,   49,   65,    97,    129,
                               193, 257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
constexpr int kDistExtra[30] = {0, 0, 0, 0, 1, 1, 2, 2,  3,  3,  4,  4,  5,  5,  6,
                                6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};

bool InflateBlock(BitReader& in, const Huffman& lit, const Huffman& dist, std::vector<std::uint8_t>* out) {
  for (;;) {
    const int sym = lit.Decode(in);
    if (sym < 0) return false;
    if (sym < 256) {
      out->push_back(static_cast<std::uint8_t>(sym));
    } else if (sym == 256) {
      return true;
    } else {
      const int li = sym - 257;
      if (li >= 29) return false;
      const int length = kLengthBase[li] + in.Bits(kLengthExtra[li]);
      const int di = dist.Decode(in);
      if (di < 0 || di >= 30) return false;
      const std::size_t d = static_cast<std::size_t>(kDistBase[di] + in.Bits(kDistExtra[di]));
      if (d > out->size()) return false;
      for (int i = 0; i < length; ++i) out->push_back((*out)[out->size() - d]);
    }
  }
}

bool Inflate(const std::vector<std::uint8_t>& z, std::vector<std::uint8_t>* out) {
  if (z.size() < 2 || (z[0] & 0x0f) != 8 || ((z[0] << 8) | z[1]) % 31 != 0 || (z[1] & 0x20) != 0) return false;
  BitReader in(z.data() + 2, z.size() - 2);
  for (;;) {
    const int final_block = in.Bit();
    const int type = in.Bits(2);
    if (type == 0) {
      in.AlignToByte();
      if (in.pos() + 4 > in.size()) return false;
      const std::uint8_t* p = in.data() + in.pos();
      const int len = p[0] | (p[1] << 8), nlen = p[2] | (p[3] << 8);
      if ((len ^ 0xffff) != nlen || in.pos() + 4 + static_cast<std::size_t>(len) > in.size()) return false;
      out->insert(out->end(), p + 4, p + 4 + len);
      in.Skip(4 + static_cast<std::size_t>(len));
    } else if (type == 1 || type == 2) {
      Huffman lit, dist;
      int lengths[320] = {};
      if (type == 1) {
        for (int i = 0; i < 288; ++i) lengths[i] = i < 144 ? 8 : i < 256 ? 9 : i < 280 ? 7 : 8;
        lit.Build(lengths, 288);
        for (int i = 0; i < 30; ++i) lengths[i] = 5;
        dist.Build(lengths, 30);
      } else {
        const int hlit = in.Bits(5) + 257, hdist = in.Bits(5) + 1, hclen = in.Bits(4) + 4;
        static constexpr int kOrder[19] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
        int cl[19] = {};
        for (int i = 0; i < hclen; ++i) cl[kOrder[i]] = in.Bits(3);
        Huffman code_lengths;
        code_lengths.Build(cl, 19);
        for (int i = 0; i < hlit + hdist;) {
          const int sym = code_lengths.Decode(in);
          if (sym < 0) return false;
          if (sym < 16) {
            lengths[i++] = sym;
            continue;
          }
          int repeat = 0, value = 0;
          if (sym == 16) {
            if (i == 0) return false;
            value = lengths[i - 1];
            repeat = 3 + in.Bits(2);
          } else if (sym == 17) {
            repeat = 3 + in.Bits(3);
          } else {
            repeat = 11 + in.Bits(7);
          }
          if (i + repeat > hlit + hdist) return false;
          while (repeat-- > 0) lengths[i++] = value;
        }
        lit.Build(lengths, hlit);
        dist.Build(lengths + hlit, hdist);
      }
      if (!InflateBlock(in, lit, dist, out)) return false;
    } else {
      return false;
    }
    if (in.failed()) return false;
    if (final_block) return true;
  }
}

}  // namespace

bool ReadGrayPng(const std::string& path, TestImage* image, std::string* error) {
  std::ifstream f(path, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  static constexpr std::uint8_t kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  if (bytes.size() < 8 || !std::equal(kSignature, kSignature + 8, bytes.begin())) {
    *error = path + ": not a PNG file";
    return false;
  }
  std::vector<std::uint8_t> z;
  int width = 0, height = 0;
  for (std::size_t p = 8; p + 12 <= bytes.size();) {
    const std::uint32_t len = Be32(&bytes[p]);
    if (p + 12 + len > bytes.size()) break;
    const std::string type(bytes.begin() + static_cast<std::ptrdiff_t>(p) + 4,
                           bytes.begin() + static_cast<std::ptrdiff_t>(p) + 8);
    const std::uint8_t* d = &bytes[p + 8];
    if (type == "IHDR") {
      width = static_cast<int>(Be32(d));
      height = static_cast<int>(Be32(d + 4));
      if (d[8] != 8 || d[9] != 0 || d[12] != 0) {
        *error = path + ": only 8-bit greyscale non-interlaced PNG is supported by this test reader";
        return false;
      }
    } else if (type == "IDAT") {
      z.insert(z.end(), d, d + len);
    } else if (type == "IEND") {
      break;
    }
    p += 12 + len;
  }
  std::vector<std::uint8_t> raw;
  raw.reserve(static_cast<std::size_t>((width + 1) * height));
  if (width <= 0 || height <= 0 || !Inflate(z, &raw) || raw.size() < static_cast<std::size_t>((width + 1) * height)) {
    *error = path + ": corrupt or truncated PNG data";
    return false;
  }
  image->width = width;
  image->height = height;
  image->stride = width;
  image->pixels.assign(static_cast<std::size_t>(width * height), 0);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* in = &raw[static_cast<std::size_t>(y * (width + 1))];
    std::uint8_t* row = &image->pixels[static_cast<std::size_t>(y * width)];
    const std::uint8_t* up = y > 0 ? row - width : nullptr;
    const int filter = in[0];
    for (int x = 0; x < width; ++x) {
      const int a = x > 0 ? row[x - 1] : 0, b = up ? up[x] : 0, c = (up && x > 0) ? up[x - 1] : 0;
      int pred = 0;
      switch (filter) {
        case 0:
          pred = 0;
          break;
        case 1:
          pred = a;
          break;
        case 2:
          pred = b;
          break;
        case 3:
          pred = (a + b) / 2;
          break;
        case 4: {
          const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);
          pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
          break;
        }
        default:
          *error = path + ": bad PNG row filter";
          return false;
      }
      row[x] = static_cast<std::uint8_t>(in[1 + x] + pred);
    }
  }
  return true;
}

}  // namespace attslam::kernels::orb::testing
