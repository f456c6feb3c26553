// The fast path of decodeGreyPng: grey 8/16-bit non-interlaced PNGs through libdeflate (contract in
// io/detail/png_grey_fast.h). On the lakebed's 512 × 440 8-bit frames zlib's inflate was about half
// of the 2.4 ms a frame spent decoding (docs/performance.md §9, §11).
#include "sonarmap/io/detail/png_grey_fast.h"

#include <libdeflate.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

namespace sonarmap::io::detail {
namespace {

#ifdef SONARMAP_FUZZING
constexpr bool kCheckCrc = false;  // fuzz builds make libpng ignore CRCs too (fuzz/README.md)
#else
constexpr bool kCheckCrc = true;
#endif

// libpng refuses a non-IDAT chunk longer than its chunk allocation limit (PNG_USER_CHUNK_MALLOC_MAX,
// 8 000 000 bytes in Debian's build) and an IDAT chunk longer than that or its own image-size bound;
// any chunk longer than this goes to libpng to decide.
constexpr std::uint32_t kMaxChunkLength = 8000000;

std::uint32_t bigEndian32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
}

bool isLetter(std::uint8_t c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }
bool isCritical(const std::uint8_t* type) { return (type[0] & 0x20) == 0; }  // upper-case first letter
bool isType(const std::uint8_t* type, const char* name) { return std::memcmp(type, name, 4) == 0; }

struct Chunk {
  std::uint32_t length = 0;
  const std::uint8_t* type = nullptr;
  const std::uint8_t* body = nullptr;
};

// Walks the chunks after the signature; next() is false at a chunk it does not accept (too short,
// too long, a name that is not four letters, a CRC mismatch).
class ChunkReader {
 public:
  ChunkReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool next(Chunk& c) {
    if (size_ - pos_ < 12) return false;
    const std::uint32_t length = bigEndian32(data_ + pos_);
    if (length > kMaxChunkLength || size_ - pos_ - 12 < length) return false;
    const std::uint8_t* type = data_ + pos_ + 4;
    for (int i = 0; i < 4; ++i)
      if (!isLetter(type[i])) return false;
    if (kCheckCrc) {
      const auto crc = static_cast<std::uint32_t>(libdeflate_crc32(0, type, std::size_t{length} + 4));
      if (crc != bigEndian32(type + 4 + length)) return false;
    }
    c = {length, type, type + 4};
    pos_ += std::size_t{length} + 12;
    return true;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 8;  // after the signature
};

struct FreeDecompressor {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

// Inflates a zlib stream into exactly `out_size` bytes; false unless the stream is valid (header,
// Adler-32), produces exactly that many bytes and uses every input byte.
bool inflateExactly(const std::uint8_t* in, std::size_t in_size, std::uint8_t* out, std::size_t out_size) {
  if (in_size < 2) return false;
  // zlib (libpng's inflater) honours the header's window size: a stream that declares a window
  // smaller than 32 KiB and reaches further back is an error there, while libdeflate ignores the
  // window. Such a stream is accepted here only when the whole output fits in its window.
  const std::size_t window = std::size_t{1} << ((in[0] >> 4) + 8);
  if ((in[0] >> 4) > 7) return false;
  if (window < 32768 && out_size > window) return false;
  thread_local std::unique_ptr<libdeflate_decompressor, FreeDecompressor> decompressor(libdeflate_alloc_decompressor());
  if (!decompressor) return false;
  std::size_t used = 0, produced = 0;
  const libdeflate_result r = libdeflate_zlib_decompress_ex(decompressor.get(), in, in_size, out, out_size, &used, &produced);
  return r == LIBDEFLATE_SUCCESS && used == in_size && produced == out_size;
}

std::uint8_t paeth(std::uint8_t a, std::uint8_t b, std::uint8_t c) {
  const int p = int{a} + int{b} - int{c};
  const int pa = std::abs(p - int{a}), pb = std::abs(p - int{b}), pc = std::abs(p - int{c});
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

// Reverses the filter of one row in place (PNG spec §9): `row` is the filtered row after its filter
// byte, `prior` the reconstructed row above (nullptr for the first row), bpp bytes per pixel.
template <int Bpp>
bool unfilterRow(int filter, std::uint8_t* row, const std::uint8_t* prior, std::size_t n) {
  switch (filter) {
    case 0: return true;
    case 1:  // Sub
      for (std::size_t i = Bpp; i < n; ++i) row[i] = static_cast<std::uint8_t>(row[i] + row[i - Bpp]);
      return true;
    case 2:  // Up
      if (prior)
        for (std::size_t i = 0; i < n; ++i) row[i] = static_cast<std::uint8_t>(row[i] + prior[i]);
      return true;
    case 3:  // Average
      if (!prior) {
        for (std::size_t i = Bpp; i < n; ++i) row[i] = static_cast<std::uint8_t>(row[i] + (row[i - Bpp] >> 1));
        return true;
      }
      for (std::size_t i = 0; i < Bpp && i < n; ++i) row[i] = static_cast<std::uint8_t>(row[i] + (prior[i] >> 1));
      for (std::size_t i = Bpp; i < n; ++i)
        row[i] = static_cast<std::uint8_t>(row[i] + ((unsigned{row[i - Bpp]} + unsigned{prior[i]}) >> 1));
      return true;
    case 4:  // Paeth; without a row above it is Sub
      if (!prior) return unfilterRow<Bpp>(1, row, prior, n);
      for (std::size_t i = 0; i < Bpp && i < n; ++i) row[i] = static_cast<std::uint8_t>(row[i] + prior[i]);
      for (std::size_t i = Bpp; i < n; ++i)
        row[i] = static_cast<std::uint8_t>(row[i] + paeth(row[i - Bpp], prior[i], prior[i - Bpp]));
      return true;
    default: return false;  // libpng: "bad adaptive filter value"
  }
}

}  // namespace

bool decodeGreyPngFast(const std::uint8_t* data, std::size_t size, GreyPng& out) {
  static constexpr std::uint8_t kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  if (size < 8 || std::memcmp(data, kSignature, 8) != 0) return false;
  ChunkReader chunks(data, size);
  Chunk c;
  if (!chunks.next(c) || !isType(c.type, "IHDR") || c.length != 13) return false;
  const std::uint32_t width = bigEndian32(c.body), height = bigEndian32(c.body + 4);
  const int bit_depth = c.body[8], colour_type = c.body[9], compression = c.body[10], filter = c.body[11],
            interlace = c.body[12];
  if (width == 0 || height == 0 || width > kMaxPngSide || height > kMaxPngSide) return false;
  if (std::uint64_t{width} * height > kMaxPngPixels) return false;  // libpng's path names the limit
  if ((bit_depth != 8 && bit_depth != 16) || colour_type != 0 || compression != 0 || filter != 0 || interlace != 0)
    return false;

  // The chunks up to IEND: one run of IDAT chunks, ancillary chunks anywhere (libpng skips or
  // records them without changing the samples), no other critical chunk.
  struct Span {
    const std::uint8_t* data;
    std::size_t size;
  };
  std::vector<Span> idat;  // the bodies of the IDAT run, in order
  int idat_runs = 0;
  bool in_idat = false, ended = false;
  while (!ended) {
    if (!chunks.next(c)) return false;  // includes a file without IEND
    if (isType(c.type, "IDAT")) {
      if (!in_idat && ++idat_runs > 1) return false;
      in_idat = true;
      if (c.length > 0) idat.push_back({c.body, c.length});
      continue;
    }
    in_idat = false;
    if (isType(c.type, "IEND")) {
      if (c.length != 0) return false;
      ended = true;
    } else if (isCritical(c.type)) {
      return false;  // PLTE, a second IHDR, an unknown critical chunk: libpng's to judge
    }
  }
  if (idat.empty()) return false;
  // The zlib stream: the one IDAT body as it lies in the file, or the bodies joined.
  std::vector<std::uint8_t> joined;
  const std::uint8_t* stream = idat[0].data;
  std::size_t stream_size = idat[0].size;
  if (idat.size() > 1) {
    std::size_t total = 0;
    for (const Span& s : idat) total += s.size;
    joined.reserve(total);
    for (const Span& s : idat) joined.insert(joined.end(), s.data, s.data + s.size);
    stream = joined.data();
    stream_size = joined.size();
  }

  const std::size_t bytes_per_sample = static_cast<std::size_t>(bit_depth / 8);
  const std::size_t row_bytes = std::size_t{width} * bytes_per_sample;
  const std::size_t filtered_size = std::size_t{height} * (row_bytes + 1);
  std::unique_ptr<std::uint8_t[]> filtered(new std::uint8_t[filtered_size]);  // every byte is written
  if (!inflateExactly(stream, stream_size, filtered.get(), filtered_size)) return false;

  out.bit_depth = bit_depth;
  out.image = PolarImage(static_cast<int>(height), static_cast<int>(width));
  const std::uint8_t* prior = nullptr;
  for (std::size_t y = 0; y < height; ++y) {
    std::uint8_t* line = filtered.get() + y * (row_bytes + 1);
    std::uint8_t* row = line + 1;
    const bool ok = bit_depth == 8 ? unfilterRow<1>(line[0], row, prior, row_bytes) : unfilterRow<2>(line[0], row, prior, row_bytes);
    if (!ok) return false;
    float* dst = out.image.rowData(static_cast<int>(y));
    if (bit_depth == 8) {
      for (std::size_t x = 0; x < width; ++x) dst[x] = row[x];
    } else {
      for (std::size_t x = 0; x < width; ++x) dst[x] = static_cast<float>((unsigned{row[2 * x]} << 8) | row[2 * x + 1]);
    }
    prior = row;
  }
  return true;
}

}  // namespace sonarmap::io::detail
