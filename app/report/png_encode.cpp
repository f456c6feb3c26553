#include "png_encode.h"

#include <png.h>

#include <stdexcept>

namespace sonarmap::report {
namespace {

void appendBytes(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + length);
}

// libpng reports errors through longjmp unless the handler does not return; throwing from it would
// unwind through C frames, so errors are recorded and the write is checked afterwards instead.
struct ErrorState {
  bool failed = false;
};
void onError(png_structp png, png_const_charp) {
  static_cast<ErrorState*>(png_get_error_ptr(png))->failed = true;
  png_longjmp(png, 1);
}
void onWarning(png_structp, png_const_charp) {}

}  // namespace

std::vector<std::uint8_t> encodeRgbPng(int rows, int cols, const std::vector<std::uint8_t>& rgb) {
  if (rows <= 0 || cols <= 0 || rgb.size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) * 3)
    throw std::invalid_argument("encodeRgbPng: " + std::to_string(rows) + " × " + std::to_string(cols) +
                                " image does not match its " + std::to_string(rgb.size()) + " bytes");
  std::vector<std::uint8_t> out;
  ErrorState state;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, onError, onWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("encodeRgbPng: out of memory");
  }
  // Only plain C data lives between setjmp and the last libpng call (rows are pointers into rgb).
  std::vector<png_bytep> row_pointers(static_cast<std::size_t>(rows));
  for (int r = 0; r < rows; ++r)
    row_pointers[static_cast<std::size_t>(r)] =
        const_cast<png_bytep>(rgb.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(cols) * 3);
  if (setjmp(png_jmpbuf(png)) == 0) {
    png_set_write_fn(png, &out, appendBytes, nullptr);
    png_set_IHDR(png, info, static_cast<png_uint_32>(cols), static_cast<png_uint_32>(rows), 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    png_write_image(png, row_pointers.data());
    png_write_end(png, nullptr);
  }
  png_destroy_write_struct(&png, &info);
  if (state.failed) throw std::runtime_error("encodeRgbPng: libpng failed to encode the image");
  return out;
}

std::string base64(const void* data, std::size_t size) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const std::uint32_t v = (std::uint32_t{p[i]} << 16) | (std::uint32_t{p[i + 1]} << 8) | p[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < size) {
    std::uint32_t v = std::uint32_t{p[i]} << 16;
    if (i + 1 < size) v |= std::uint32_t{p[i + 1]} << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < size ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string base64(const std::vector<std::uint8_t>& bytes) { return base64(bytes.data(), bytes.size()); }

}  // namespace sonarmap::report
