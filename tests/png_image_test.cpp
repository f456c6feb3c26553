// The PNG reader's rules (io/png_image.h) on fixtures made without libpng (tests/data/png): exact
// grey values at 8 and 16 bit, interlacing, grey stored as colour, real colour refused, corrupt,
// truncated and oversized files refused with the file's name.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>
#include <stdexcept>
#include <string>

#include "sonarmap/io/png_image.h"
#include "test_data.h"

namespace sonarmap::io {
namespace {
using test::testData;

// Pixel (r, c) of every grey fixture (tests/data/png/make_pngs.py).
float expected(int r, int c, int bits) { return static_cast<float>(((7 * r + 3 * c) % 256) * (bits == 16 ? 257 : 1)); }

std::string errorOf(const std::string& path) {
  try {
    readGreyPng(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(PngImage, GreyValuesAreReadExactly) {
  for (int bits : {8, 16}) {
    const GreyPng png = readGreyPng(testData("png/grey" + std::to_string(bits) + ".png"));
    EXPECT_EQ(png.bit_depth, bits);
    ASSERT_EQ(png.image.rows(), 20);
    ASSERT_EQ(png.image.cols(), 13);
    for (int r = 0; r < 20; ++r)
      for (int c = 0; c < 13; ++c) ASSERT_EQ(png.image.at(r, c), expected(r, c, bits)) << bits << " bit, " << r << "," << c;
  }
}

TEST(PngImage, InterlacedEqualsNonInterlaced) {
  EXPECT_EQ(readGreyPng(testData("png/grey8_interlaced.png")).image, readGreyPng(testData("png/grey8.png")).image);
  const GreyPng sixteen = readGreyPng(testData("png/grey16_interlaced.png"));
  EXPECT_EQ(sixteen.bit_depth, 16);
  EXPECT_EQ(sixteen.image, readGreyPng(testData("png/grey16.png")).image);
}

TEST(PngImage, GreyStoredAsColourIsGrey) {
  const PolarImage grey = readGreyPng(testData("png/grey8.png")).image;
  EXPECT_EQ(readGreyPng(testData("png/rgb_grey.png")).image, grey);
  EXPECT_EQ(readGreyPng(testData("png/palette_grey.png")).image, grey);
}

TEST(PngImage, RealColourIsRefusedNamingFileAndPixel) {
  for (const char* name : {"png/rgb_colour.png", "png/palette_colour.png"}) {
    const std::string path = testData(name);
    const std::string msg = errorOf(path);
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("colour image"), std::string::npos) << msg;
    EXPECT_NE(msg.find("row 0, column 0"), std::string::npos) << msg;  // (0, 255, 0) / palette entry 0 is not grey
  }
}

TEST(PngImage, CorruptTruncatedAndForeignFilesAreErrorsNamingTheFile) {
  for (const char* name : {"png/corrupt_crc.png", "png/corrupt_data.png", "png/truncated.png", "png/not_png.png"}) {
    const std::string path = testData(name);
    const std::string msg = errorOf(path);
    EXPECT_NE(msg.find(path), std::string::npos) << name << ": " << msg;
  }
  EXPECT_NE(errorOf(testData("png/corrupt_crc.png")).find("CRC"), std::string::npos);
  EXPECT_NE(errorOf(testData("png/truncated.png")).find("truncated"), std::string::npos);
  EXPECT_NE(errorOf("/nonexistent/dir/image.png").find("/nonexistent/dir/image.png"), std::string::npos);
}

TEST(PngImage, OversizedHeaderIsRefusedBeforeAllocation) {
  // 60000 × 60000 = 3.6 G pixels (14 GB as float) in a 68-byte file: refused from the header.
  const std::string msg = errorOf(testData("png/huge_header.png"));
  EXPECT_NE(msg.find("60000 × 60000"), std::string::npos) << msg;
  EXPECT_NE(msg.find("more than"), std::string::npos) << msg;
}

TEST(PngImage, NamedPipeIsReadLikeAFile) {
  // A pipe has no size until it is read: the reader streams it (the streaming Mapper's tests and
  // users feeding frames through pipes rely on this).
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("sonarmap_png_fifo_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string fifo = (dir / "frame.png").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string source = testData("png/grey8.png");
  std::thread writer([&] {
    std::ifstream in(source, std::ios::binary);
    std::ofstream(fifo, std::ios::binary) << in.rdbuf();
  });
  const GreyPng piped = readGreyPng(fifo);
  writer.join();
  EXPECT_EQ(piped.image, readGreyPng(testData("png/grey8.png")).image);
  std::filesystem::remove_all(dir);
}

TEST(PngImage, WriteReadRoundTripAndAlpha) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("sonarmap_png_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (int bits : {8, 16}) {
    PolarImage im(7, 5);
    for (int r = 0; r < 7; ++r)
      for (int c = 0; c < 5; ++c) im.at(r, c) = expected(r, c, bits);
    const std::string path = (dir / ("rt" + std::to_string(bits) + ".png")).string();
    writeGreyPng(path, im, bits);
    const GreyPng back = readGreyPng(path);
    EXPECT_EQ(back.bit_depth, bits);
    EXPECT_EQ(back.image, im);
    // No alpha channel: fully opaque.
    const PolarImage alpha = readPngAlpha(path);
    EXPECT_EQ(alpha, PolarImage(7, 5, 255.0f));
  }
  std::filesystem::remove_all(dir);
}

// The RGB writer and the in-memory encoder (report.html's images) are one encoder: the file holds
// exactly the encoded bytes, grey RGB pixels read back as their values, a real colour is seen as one.
TEST(PngImage, RgbEncoderInMemoryEqualsTheWrittenFile) {
  const int rows = 6, cols = 4;
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(rows * cols * 3));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      for (int k = 0; k < 3; ++k) rgb[static_cast<std::size_t>((r * cols + c) * 3 + k)] = static_cast<std::uint8_t>(expected(r, c, 8));
  const std::vector<std::uint8_t> bytes = encodeRgbPng(rows, cols, rgb);
  const GreyPng grey = decodeGreyPng(bytes.data(), bytes.size(), "memory");
  ASSERT_EQ(grey.image.rows(), rows);
  ASSERT_EQ(grey.image.cols(), cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) EXPECT_EQ(grey.image.at(r, c), expected(r, c, 8)) << r << "," << c;

  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("sonarmap_rgb_" + std::to_string(::getpid()) + ".png");
  writeRgbPng(path.string(), rows, cols, rgb);
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(file, bytes);
  std::filesystem::remove(path);

  rgb[0] = 255;  // pixel (0, 0) is no longer grey
  const std::vector<std::uint8_t> colour = encodeRgbPng(rows, cols, rgb);
  try {
    decodeGreyPng(colour.data(), colour.size(), "memory");
    ADD_FAILURE() << "a colour pixel was read as grey";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("row 0, column 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(encodeRgbPng(rows, cols + 1, rgb), std::invalid_argument);
}

}  // namespace
}  // namespace sonarmap::io
