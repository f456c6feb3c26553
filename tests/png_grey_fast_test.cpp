// The libdeflate fast path of decodeGreyPng (io/detail/png_grey_fast.h) against independent
// references: PNGs assembled here byte by byte (our own forward filters, zlib's compress2, zlib's
// CRC) from known pixels, so the decoded samples are checked against the pixels themselves and
// against libpng's decoding of the same bytes. Files the fast path must leave to libpng are checked
// to do so (the fast path says no, and decodeGreyPng gives libpng's result or error).
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "sonarmap/io/detail/png_grey_fast.h"
#include "sonarmap/io/png_image.h"

namespace sonarmap::io {
namespace {

using Bytes = std::vector<std::uint8_t>;

void put32(Bytes& b, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) b.push_back(static_cast<std::uint8_t>(v >> s));
}

void chunk(Bytes& png, const char* type, const Bytes& body, bool good_crc = true) {
  put32(png, static_cast<std::uint32_t>(body.size()));
  Bytes typed(type, type + 4);
  typed.insert(typed.end(), body.begin(), body.end());
  png.insert(png.end(), typed.begin(), typed.end());
  const auto crc = static_cast<std::uint32_t>(crc32(0, typed.data(), static_cast<uInt>(typed.size())));
  put32(png, good_crc ? crc : crc ^ 1u);
}

int paethPredictor(int a, int b, int c) {  // PNG spec §9.4, written out as the spec states it
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return pa <= pb && pa <= pc ? a : (pb <= pc ? b : c);
}

struct Spec {
  int width = 37, height = 23, bits = 8;
  int interlace = 0, colour_type = 0;
  std::vector<std::size_t> idat_splits;  // lengths of the IDAT chunks but the last (empty: one)
  bool ancillary = true;                 // tEXt before and after the image data
  bool good_crc = true;
  int filter_override = -1;              // a filter byte to put on row 1 (e.g. 5, invalid)
  int window_bits = 15;                  // zlib window declared in the stream's header
  bool trailing_garbage = false;         // bytes after the zlib stream inside the IDAT data
  bool second_idat_run = false;          // another IDAT after an ancillary chunk
};

// Samples: row r, column c, deterministic noise with long runs, so every filter has work to do.
std::vector<std::uint32_t> samples(const Spec& s) {
  std::mt19937 rng(static_cast<std::uint32_t>(s.width * 131 + s.height * 7 + s.bits));
  const std::uint32_t max = s.bits == 16 ? 65535u : 255u;
  std::vector<std::uint32_t> v(static_cast<std::size_t>(s.width) * static_cast<std::size_t>(s.height));
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = (i % 5 == 0) ? rng() % (max + 1) : (i * 37) % (max + 1);
  return v;
}

Bytes makePng(const Spec& s, const std::vector<std::uint32_t>& px) {
  const int bpp = s.bits / 8;
  const std::size_t row_bytes = static_cast<std::size_t>(s.width) * static_cast<std::size_t>(bpp);
  Bytes raw, prior(row_bytes, 0);
  for (int y = 0; y < s.height; ++y) {
    Bytes row;
    for (int x = 0; x < s.width; ++x) {
      const std::uint32_t v = px[static_cast<std::size_t>(y) * static_cast<std::size_t>(s.width) + static_cast<std::size_t>(x)];
      if (bpp == 2) row.push_back(static_cast<std::uint8_t>(v >> 8));
      row.push_back(static_cast<std::uint8_t>(v));
    }
    const int filter = y % 5;  // None, Sub, Up, Average, Paeth in turn (the first row too)
    raw.push_back(static_cast<std::uint8_t>(y == 1 && s.filter_override >= 0 ? s.filter_override : filter));
    for (std::size_t i = 0; i < row_bytes; ++i) {
      const int a = i >= static_cast<std::size_t>(bpp) ? row[i - static_cast<std::size_t>(bpp)] : 0;
      const int b = y > 0 ? prior[i] : 0;
      const int c = (y > 0 && i >= static_cast<std::size_t>(bpp)) ? prior[i - static_cast<std::size_t>(bpp)] : 0;
      const int predictor = filter == 0 ? 0 : filter == 1 ? a : filter == 2 ? b : filter == 3 ? (a + b) / 2 : paethPredictor(a, b, c);
      raw.push_back(static_cast<std::uint8_t>(row[i] - predictor));
    }
    prior = row;
  }
  z_stream z{};
  EXPECT_EQ(deflateInit2(&z, 9, Z_DEFLATED, s.window_bits, 8, Z_DEFAULT_STRATEGY), Z_OK);
  Bytes zdata(deflateBound(&z, raw.size()) + 16);
  z.next_in = raw.data();
  z.avail_in = static_cast<uInt>(raw.size());
  z.next_out = zdata.data();
  z.avail_out = static_cast<uInt>(zdata.size());
  EXPECT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
  zdata.resize(z.total_out);
  deflateEnd(&z);
  if (s.trailing_garbage) zdata.insert(zdata.end(), {1, 2, 3});

  Bytes png = {137, 80, 78, 71, 13, 10, 26, 10};
  Bytes ihdr;
  put32(ihdr, static_cast<std::uint32_t>(s.width));
  put32(ihdr, static_cast<std::uint32_t>(s.height));
  ihdr.insert(ihdr.end(), {static_cast<std::uint8_t>(s.bits), static_cast<std::uint8_t>(s.colour_type), 0, 0,
                           static_cast<std::uint8_t>(s.interlace)});
  chunk(png, "IHDR", ihdr);
  if (s.ancillary) chunk(png, "tEXt", Bytes{'a', 0, 'b'});
  std::size_t at = 0;
  for (std::size_t n : s.idat_splits) {
    chunk(png, "IDAT", Bytes(zdata.begin() + static_cast<std::ptrdiff_t>(at), zdata.begin() + static_cast<std::ptrdiff_t>(at + n)));
    at += n;
  }
  const Bytes last(zdata.begin() + static_cast<std::ptrdiff_t>(at), zdata.end());
  if (s.second_idat_run) {
    chunk(png, "IDAT", Bytes(last.begin(), last.begin() + static_cast<std::ptrdiff_t>(last.size() / 2)));
    chunk(png, "tEXt", Bytes{'c', 0, 'd'});
    chunk(png, "IDAT", Bytes(last.begin() + static_cast<std::ptrdiff_t>(last.size() / 2), last.end()));
  } else {
    chunk(png, "IDAT", last, s.good_crc);
  }
  if (s.ancillary) chunk(png, "tEXt", Bytes{'e', 0, 'f'});
  chunk(png, "IEND", {});
  return png;
}

void expectPixels(const GreyPng& png, const Spec& s, const std::vector<std::uint32_t>& px) {
  ASSERT_EQ(png.bit_depth, s.bits);
  ASSERT_EQ(png.image.rows(), s.height);
  ASSERT_EQ(png.image.cols(), s.width);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x)
      ASSERT_EQ(png.image.at(y, x), static_cast<float>(px[static_cast<std::size_t>(y) * static_cast<std::size_t>(s.width) + static_cast<std::size_t>(x)]))
          << s.bits << " bit, row " << y << ", column " << x;
}

TEST(PngGreyFast, DecodesEveryFilterAndChunkLayoutAsThePixelsAndLibpng) {
  for (int bits : {8, 16})
    for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {2, 7}, {37, 23}, {512, 44}})
      for (const std::vector<std::size_t>& splits : {std::vector<std::size_t>{}, std::vector<std::size_t>{1, 0, 5}}) {
        Spec s;
        s.width = w;
        s.height = h;
        s.bits = bits;
        s.idat_splits = splits;
        const auto px = samples(s);
        const Bytes file = makePng(s, px);
        GreyPng fast;
        ASSERT_TRUE(detail::decodeGreyPngFast(file.data(), file.size(), fast)) << w << "×" << h << ", " << bits << " bit";
        expectPixels(fast, s, px);
        const GreyPng reference = detail::decodeGreyPngWithLibpng(file.data(), file.size(), "test.png");
        EXPECT_EQ(fast.image, reference.image);
        EXPECT_EQ(fast.bit_depth, reference.bit_depth);
        expectPixels(decodeGreyPng(file.data(), file.size(), "test.png"), s, px);
      }
}

TEST(PngGreyFast, SmallDeclaredWindowIsAcceptedOnlyWhenTheImageFitsInIt) {
  Spec s;
  s.width = 20;
  s.height = 10;  // 210 filtered bytes: fit in a 256-byte window
  s.window_bits = 8;
  auto px = samples(s);
  Bytes file = makePng(s, px);
  GreyPng out;
  EXPECT_TRUE(detail::decodeGreyPngFast(file.data(), file.size(), out));
  expectPixels(out, s, px);
  s.width = 300;  // larger than the window: libpng's zlib decides
  px = samples(s);
  file = makePng(s, px);
  EXPECT_FALSE(detail::decodeGreyPngFast(file.data(), file.size(), out));
  expectPixels(decodeGreyPng(file.data(), file.size(), "test.png"), s, px);
}

TEST(PngGreyFast, LeavesEverythingElseToLibpngWithItsResultOrError) {
  struct Case {
    const char* what;
    Spec spec;
    int libpng_accepts;  // 1 yes, 0 no, -1 either (what matters: the same outcome as libpng alone)
  };
  std::vector<Case> cases;
  Spec s;
  s.interlace = 1;
  cases.push_back({"interlaced", s, -1});
  s = Spec{};
  s.good_crc = false;
  cases.push_back({"IDAT CRC mismatch", s, 0});
  s = Spec{};
  s.filter_override = 5;
  cases.push_back({"filter type 5", s, 0});
  s = Spec{};
  s.trailing_garbage = true;
  cases.push_back({"bytes after the zlib stream", s, -1});
  s = Spec{};
  s.second_idat_run = true;
  cases.push_back({"two IDAT runs", s, -1});
  s = Spec{};
  s.colour_type = 4;  // grey + alpha in the header, one byte per pixel in the data
  cases.push_back({"grey + alpha header", s, -1});
  for (const Case& c : cases) {
    const auto px = samples(c.spec);
    const Bytes file = makePng(c.spec, px);
    GreyPng out;
    EXPECT_FALSE(detail::decodeGreyPngFast(file.data(), file.size(), out)) << c.what;
    std::string fallback_error, libpng_error;
    GreyPng fallback, reference;
    try {
      fallback = decodeGreyPng(file.data(), file.size(), "case.png");
    } catch (const std::runtime_error& e) {
      fallback_error = e.what();
    }
    try {
      reference = detail::decodeGreyPngWithLibpng(file.data(), file.size(), "case.png");
    } catch (const std::runtime_error& e) {
      libpng_error = e.what();
    }
    EXPECT_EQ(fallback_error, libpng_error) << c.what;
    if (c.libpng_accepts >= 0) {
      EXPECT_EQ(libpng_error.empty(), c.libpng_accepts == 1) << c.what << ": " << libpng_error;
    }
    if (libpng_error.empty()) {
      EXPECT_EQ(fallback.image, reference.image) << c.what;
    } else {
      EXPECT_NE(libpng_error.find("case.png"), std::string::npos) << libpng_error;
    }
  }
  // Truncated anywhere: never accepted by the fast path (no IEND, or a chunk cut short).
  const Bytes file = makePng(Spec{}, samples(Spec{}));
  for (std::size_t n = 0; n < file.size(); n += 7) {
    GreyPng out;
    EXPECT_FALSE(detail::decodeGreyPngFast(file.data(), n, out)) << n;
  }
}

}  // namespace
}  // namespace sonarmap::io
