#include "sonarmap/io/png_image.h"

#include <png.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "sonarmap/io/atomic_file.h"
#include "sonarmap/io/detail/png_grey_fast.h"

namespace sonarmap::io {
namespace {

// --- libpng without setjmp across C++ objects -------------------------------------------------
// libpng reports errors by longjmp. C++ makes a longjmp undefined when it would skip a non-trivial
// destructor, so every function below that calls libpng has only trivially destructible locals and
// turns the longjmp into a return value; the C++ callers then throw. Memory the decoder writes into
// is allocated by the caller before the call.

constexpr std::size_t kPngErrorSize = 256;  // bytes of a state's libpng error message

struct MemorySource {  // what the read callback consumes
  const std::uint8_t* data;
  std::size_t size;
  std::size_t pos;
};

struct Decoder {  // plain data: safe to longjmp over
  png_structp png;
  png_infop info;
  MemorySource source;
  char error[kPngErrorSize];
};

struct Header {
  png_uint_32 width, height;
  int file_bit_depth, color_type, interlace;
  int bit_depth;  // of the decoded samples: 8 or 16
  int channels;   // of the decoded samples: 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA
  std::size_t row_bytes;
};

// The error pointer given to libpng is the state's `error` buffer itself (kPngErrorSize bytes), so
// one handler serves the decoder and the encoder whatever their layouts.
extern "C" void onPngError(png_structp png, png_const_charp message) {
  auto* error = static_cast<char*>(png_get_error_ptr(png));
  std::snprintf(error, kPngErrorSize, "%s", message ? message : "unknown libpng error");
  png_longjmp(png, 1);
}
extern "C" void onPngWarning(png_structp, png_const_charp) {}  // benign (e.g. an unknown chunk)

template <class State>
bool outOfMemory(State* d) {
  std::snprintf(d->error, sizeof d->error, "%s", "out of memory");
  return false;
}

extern "C" void readFromMemory(png_structp png, png_bytep out, png_size_t n) {
  auto* d = static_cast<Decoder*>(png_get_io_ptr(png));
  if (n > d->source.size - d->source.pos) png_error(png, "file is truncated");
  std::memcpy(out, d->source.data + d->source.pos, n);
  d->source.pos += n;
}

// Reads the header and sets up the transformations. Returns false with d->error set on failure.
bool startDecoding(Decoder* d, Header* h) {
  d->png = png_create_read_struct(PNG_LIBPNG_VER_STRING, d->error, onPngError, onPngWarning);
  if (!d->png) return outOfMemory(d);
  d->info = png_create_info_struct(d->png);
  if (!d->info) return outOfMemory(d);
  if (setjmp(png_jmpbuf(d->png))) return false;
  png_set_read_fn(d->png, d, readFromMemory);
  // Dimensions beyond these are refused while reading IHDR, before any image memory is allocated.
  png_set_user_limits(d->png, kMaxPngSide, kMaxPngSide);
#ifdef SONARMAP_FUZZING
  // Fuzz builds accept bad CRCs so that mutated inputs reach the decoder (fuzz/README.md).
  png_set_crc_action(d->png, PNG_CRC_QUIET_USE, PNG_CRC_QUIET_USE);
#endif
  png_read_info(d->png, d->info);
  h->width = png_get_image_width(d->png, d->info);
  h->height = png_get_image_height(d->png, d->info);
  h->file_bit_depth = png_get_bit_depth(d->png, d->info);
  h->color_type = png_get_color_type(d->png, d->info);
  h->interlace = png_get_interlace_type(d->png, d->info);
  // 1/2/4-bit samples: one byte each, values unchanged (no rescaling to 0..255).
  if (h->file_bit_depth < 8) png_set_packing(d->png);
  if (h->color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(d->png);
  if (png_get_valid(d->png, d->info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(d->png);
  if (h->file_bit_depth == 16 && std::endian::native == std::endian::little) png_set_swap(d->png);
  png_set_interlace_handling(d->png);  // png_read_image then de-interlaces (Adam7)
  png_read_update_info(d->png, d->info);
  h->bit_depth = png_get_bit_depth(d->png, d->info);
  h->channels = png_get_channels(d->png, d->info);
  h->row_bytes = png_get_rowbytes(d->png, d->info);
  return true;
}

bool finishDecoding(Decoder* d, png_bytepp rows) {
  if (setjmp(png_jmpbuf(d->png))) return false;
  png_read_image(d->png, rows);
  png_read_end(d->png, nullptr);
  return true;
}

// The decoded rows, as libpng leaves them (one sample per channel, 8-bit or host-order 16-bit).
struct Decoded {
  Header header{};
  std::unique_ptr<std::uint8_t[]> pixels;  // header.height × header.row_bytes; not zero-filled
  const std::uint8_t* row(std::size_t y) const { return pixels.get() + y * header.row_bytes; }
  std::uint16_t at(std::size_t row_index, std::size_t col, int channel) const {
    const std::size_t i = col * static_cast<std::size_t>(header.channels) + static_cast<std::size_t>(channel);
    if (header.bit_depth == 8) return row(row_index)[i];
    std::uint16_t v;
    std::memcpy(&v, row(row_index) + 2 * i, 2);
    return v;
  }
};

Decoded decode(const std::uint8_t* data, std::size_t size, const std::string& name) {
  Decoder d{};
  d.source = {data, size, 0};
  Decoded out;
  const bool started = startDecoding(&d, &out.header);
  // C++ from here on: libpng's longjmp target is reset by finishDecoding before it calls libpng.
  struct Cleanup {
    Decoder* d;
    ~Cleanup() { png_destroy_read_struct(&d->png, &d->info, nullptr); }
  } cleanup{&d};
  const Header& h = out.header;
  if (!started) throw std::runtime_error(name + ": not a readable PNG: " + d.error);
  if (static_cast<std::uint64_t>(h.width) * h.height > kMaxPngPixels)
    throw std::runtime_error(name + ": PNG is " + std::to_string(h.width) + " × " + std::to_string(h.height) +
                             " pixels, more than the " + std::to_string(kMaxPngPixels) + " sonarmap reads");
  if (h.bit_depth != 8 && h.bit_depth != 16)
    throw std::runtime_error(name + ": unsupported PNG bit depth " + std::to_string(h.bit_depth));
  // libpng writes every byte of every row: no zero-filling first.
  out.pixels.reset(new std::uint8_t[h.row_bytes * h.height]);
  std::vector<png_bytep> rows(h.height);
  for (png_uint_32 y = 0; y < h.height; ++y) rows[y] = out.pixels.get() + static_cast<std::size_t>(y) * h.row_bytes;
  if (!finishDecoding(&d, rows.data())) throw std::runtime_error(name + ": corrupt PNG: " + d.error);
  return out;
}

// Reads by streaming, not by the file's size, so that named pipes and other special files work
// (the size of a pipe is unknown until it is read) and the size limit holds for them too.
std::vector<std::uint8_t> readFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open (" + (std::filesystem::exists(path) ? "not readable" : "no such file") + ")");
  std::vector<std::uint8_t> bytes;
  constexpr std::size_t kChunk = std::size_t{1} << 16;
  // A regular file's size is known: one allocation (a pipe grows the buffer chunk by chunk).
  std::error_code ec;
  const std::uintmax_t known = std::filesystem::is_regular_file(path, ec) ? std::filesystem::file_size(path, ec) : 0;
  if (!ec && known > 0 && known <= kMaxPngFileBytes) bytes.reserve(static_cast<std::size_t>(known) + kChunk);
  while (in) {
    if (bytes.size() > kMaxPngFileBytes)
      throw std::runtime_error(path + ": file is more than the " + std::to_string(kMaxPngFileBytes) + " bytes sonarmap reads as a PNG");
    const std::size_t old_size = bytes.size();
    bytes.resize(old_size + kChunk);
    in.read(reinterpret_cast<char*>(bytes.data() + old_size), static_cast<std::streamsize>(kChunk));
    bytes.resize(old_size + static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw std::runtime_error(path + ": read failed");
  return bytes;
}

}  // namespace

GreyPng decodeGreyPng(const std::uint8_t* data, std::size_t size, const std::string& name) {
  // Grey 8/16-bit non-interlaced files (what sonar datasets hold) through libdeflate; anything else,
  // and any file the fast path does not fully verify, through libpng with its rules and messages.
  GreyPng fast;
  if (detail::decodeGreyPngFast(data, size, fast)) return fast;
  return detail::decodeGreyPngWithLibpng(data, size, name);
}

GreyPng detail::decodeGreyPngWithLibpng(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const Decoded d = decode(data, size, name);
  const Header& h = d.header;
  const bool colour = h.channels >= 3;
  GreyPng out;
  out.bit_depth = h.bit_depth;
  out.image = PolarImage(static_cast<int>(h.height), static_cast<int>(h.width));
  if (h.channels == 1) {  // grey, as sonar images are: the samples straight into the floats
    for (std::size_t y = 0; y < h.height; ++y) {
      float* dst = out.image.rowData(static_cast<int>(y));
      const std::uint8_t* src = d.row(y);
      if (h.bit_depth == 8) {
        for (std::size_t x = 0; x < h.width; ++x) dst[x] = src[x];
      } else {
        for (std::size_t x = 0; x < h.width; ++x) {
          std::uint16_t v;
          std::memcpy(&v, src + 2 * x, 2);
          dst[x] = v;
        }
      }
    }
    return out;
  }
  for (std::size_t y = 0; y < h.height; ++y)
    for (std::size_t x = 0; x < h.width; ++x) {
      const std::uint16_t v = d.at(y, x, 0);
      // The colour rule: grey stored as RGB or as a grey palette is read as grey; a pixel whose
      // channels differ means a rendered or false-colour image, whose intensities are not the sonar's.
      if (colour && (d.at(y, x, 1) != v || d.at(y, x, 2) != v))
        throw std::runtime_error(name + ": colour image (pixel at row " + std::to_string(y) + ", column " + std::to_string(x) +
                                 " is R,G,B = " + std::to_string(v) + "," + std::to_string(d.at(y, x, 1)) + "," +
                                 std::to_string(d.at(y, x, 2)) +
                                 "): sonar images must be grey (grey stored as RGB or a grey palette is accepted)");
      out.image.at(static_cast<int>(y), static_cast<int>(x)) = v;
    }
  return out;
}

GreyPng readGreyPng(const std::string& path) {
  const std::vector<std::uint8_t> bytes = readFileBytes(path);
  return decodeGreyPng(bytes.data(), bytes.size(), path);
}

PolarImage readPngAlpha(const std::string& path) {
  const std::vector<std::uint8_t> bytes = readFileBytes(path);
  const Decoded d = decode(bytes.data(), bytes.size(), path);
  const Header& h = d.header;
  const bool alpha = h.channels == 2 || h.channels == 4;
  const double scale = h.bit_depth == 16 ? 255.0 / 65535.0 : 1.0;
  PolarImage out(static_cast<int>(h.height), static_cast<int>(h.width), 255.0f);  // no alpha: opaque
  if (alpha)
    for (std::size_t y = 0; y < h.height; ++y)
      for (std::size_t x = 0; x < h.width; ++x)
        out.at(static_cast<int>(y), static_cast<int>(x)) =
            static_cast<float>(std::round(d.at(y, x, h.channels - 1) * scale));
  return out;
}

namespace {

struct Encoder {  // plain data: safe to longjmp over
  png_structp png;
  png_infop info;
  std::vector<std::uint8_t>* bytes;  // the encoded file
  char error[kPngErrorSize];
};

extern "C" void writeToMemory(png_structp png, png_bytep data, png_size_t n) {
  auto* d = static_cast<Encoder*>(png_get_io_ptr(png));
  bool grown = true;
  try {
    d->bytes->insert(d->bytes->end(), data, data + n);
  } catch (...) {  // nothing may unwind through libpng's C frames
    grown = false;
  }
  if (!grown) png_error(png, "out of memory");
}
extern "C" void flushNothing(png_structp) {}

// Encodes rows (already in the file's sample layout) into d->bytes. Returns false with d->error set.
bool encode(Encoder* d, png_uint_32 width, png_uint_32 height, int bit_depth, int color_type, png_bytepp rows) {
  d->png = png_create_write_struct(PNG_LIBPNG_VER_STRING, d->error, onPngError, onPngWarning);
  if (!d->png) return outOfMemory(d);
  d->info = png_create_info_struct(d->png);
  if (!d->info) return outOfMemory(d);
  if (setjmp(png_jmpbuf(d->png))) return false;
  png_set_write_fn(d->png, d, writeToMemory, flushNothing);
  png_set_IHDR(d->png, d->info, width, height, bit_depth, color_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(d->png, d->info);
  if (bit_depth == 16 && std::endian::native == std::endian::little) png_set_swap(d->png);
  png_write_image(d->png, rows);
  png_write_end(d->png, nullptr);
  return true;
}

// `what` names the image in errors (a file, or the caller for in-memory images).
std::vector<std::uint8_t> encodePng(const std::string& what, int rows, int cols, int bit_depth, int color_type,
                                    int channels, const std::vector<std::uint8_t>& pixels) {
  std::vector<std::uint8_t> bytes;
  Encoder d{};
  d.bytes = &bytes;
  const std::size_t row_bytes = static_cast<std::size_t>(cols) * static_cast<std::size_t>(channels) * (bit_depth == 16 ? 2 : 1);
  std::vector<png_bytep> row_pointers(static_cast<std::size_t>(rows));
  for (std::size_t y = 0; y < row_pointers.size(); ++y)
    row_pointers[y] = const_cast<png_bytep>(pixels.data()) + y * row_bytes;  // libpng's API is not const
  const bool ok = encode(&d, static_cast<png_uint_32>(cols), static_cast<png_uint_32>(rows), bit_depth, color_type,
                         row_pointers.data());
  png_destroy_write_struct(&d.png, &d.info);
  if (!ok) throw std::runtime_error(what + ": PNG encoding failed: " + d.error);
  return bytes;
}

void writePng(const std::string& path, int rows, int cols, int bit_depth, int color_type, int channels,
              const std::vector<std::uint8_t>& pixels) {
  const std::vector<std::uint8_t> bytes = encodePng(path, rows, cols, bit_depth, color_type, channels, pixels);
  writeFileAtomically(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  });
}

void requireRgbSize(const std::string& what, int rows, int cols, const std::vector<std::uint8_t>& rgb) {
  if (rows <= 0 || cols <= 0 || rgb.size() != static_cast<size_t>(rows) * static_cast<size_t>(cols) * 3)
    throw std::invalid_argument(what + ": " + std::to_string(rows) + " × " + std::to_string(cols) +
                                " RGB image does not match its " + std::to_string(rgb.size()) + " bytes");
}

}  // namespace


void requireSensorBitDepth(const GreyPng& png, const std::string& path, const SonarDescription& sonar) {
  const std::string declared = "sensor '" + sonar.id + "' is declared " + std::to_string(sonar.intensity_bits) +
                               "-bit (intensity_bits " + std::to_string(sonar.intensity_bits) + ")";
  if (png.bit_depth > 8 && sonar.intensity_bits <= 8)
    throw std::runtime_error(path + ": " + std::to_string(png.bit_depth) + "-bit image, but " + declared +
                             " in the sensor description");
  // A b-bit PNG holds values up to 2^b − 1: within a sensor of at least b bits, nothing to scan.
  if (png.bit_depth <= sonar.intensity_bits) return;
  const double full_scale = std::ldexp(1.0, sonar.intensity_bits) - 1.0;
  for (float v : png.image.data())
    if (v > full_scale)
      throw std::runtime_error(path + ": intensity " + std::to_string(static_cast<long>(v)) + " exceeds the " +
                               std::to_string(static_cast<long>(full_scale)) + " of a " + std::to_string(sonar.intensity_bits) +
                               "-bit sensor: " + declared + " in the sensor description");
}

void writeGreyPng(const std::string& path, const PolarImage& image, int bit_depth) {
  if (bit_depth != 8 && bit_depth != 16) throw std::invalid_argument(path + ": bit depth must be 8 or 16");
  const double max_value = bit_depth == 16 ? 65535.0 : 255.0;
  const std::size_t n = image.data().size();
  std::vector<std::uint8_t> pixels(n * (bit_depth == 16 ? 2 : 1));
  for (std::size_t i = 0; i < n; ++i) {
    const double v = std::clamp(std::round(static_cast<double>(image.data()[i])), 0.0, max_value);
    if (bit_depth == 8) {
      pixels[i] = static_cast<std::uint8_t>(v);
    } else {
      const auto s = static_cast<std::uint16_t>(v);
      std::memcpy(pixels.data() + 2 * i, &s, 2);  // host order; encode() swaps to the file's big-endian
    }
  }
  writePng(path, image.rows(), image.cols(), bit_depth, PNG_COLOR_TYPE_GRAY, 1, pixels);
}

void writeRgbPng(const std::string& path, int rows, int cols, const std::vector<std::uint8_t>& rgb) {
  requireRgbSize(path, rows, cols, rgb);
  writePng(path, rows, cols, 8, PNG_COLOR_TYPE_RGB, 3, rgb);
}

std::vector<std::uint8_t> encodeRgbPng(int rows, int cols, const std::vector<std::uint8_t>& rgb) {
  requireRgbSize("encodeRgbPng", rows, cols, rgb);
  return encodePng("encodeRgbPng", rows, cols, 8, PNG_COLOR_TYPE_RGB, 3, rgb);
}

}  // namespace sonarmap::io
