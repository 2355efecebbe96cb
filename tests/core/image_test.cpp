#include "stwp/core/image.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>

#include "memory_cap.hpp"
#include "stwp/core/types.hpp"

namespace stwp {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

// A minimal PNG encoder (stored deflate blocks, no filtering) so the tests can produce every
// colour type and bit depth the reader must handle, independently of the library's writer.
std::uint32_t Crc32(const Bytes& data, std::size_t begin) {
  std::uint32_t crc = 0xffffffffu;
  for (std::size_t i = begin; i < data.size(); ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return crc ^ 0xffffffffu;
}
void Put32(Bytes* out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out->push_back(static_cast<std::uint8_t>(v >> s));
}
void Chunk(Bytes* png, const char* type, const Bytes& data) {
  Put32(png, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = png->size();
  png->insert(png->end(), type, type + 4);
  png->insert(png->end(), data.begin(), data.end());
  Put32(png, Crc32(*png, start));
}
// rows: packed scanlines (without the filter byte), top row first.
Bytes EncodePng(int width, int height, int bit_depth, int color_type,
                const std::vector<Bytes>& rows, const Bytes& palette = {}, const Bytes& trns = {}) {
  Bytes png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  Bytes ihdr;
  Put32(&ihdr, width);
  Put32(&ihdr, height);
  ihdr.insert(ihdr.end(), {static_cast<std::uint8_t>(bit_depth),
                           static_cast<std::uint8_t>(color_type), 0, 0, 0});
  Chunk(&png, "IHDR", ihdr);
  if (!palette.empty()) Chunk(&png, "PLTE", palette);
  if (!trns.empty()) Chunk(&png, "tRNS", trns);
  Bytes raw;
  for (const Bytes& r : rows) {
    raw.push_back(0);
    raw.insert(raw.end(), r.begin(), r.end());
  }
  Bytes z = {0x78, 0x01};
  for (std::size_t pos = 0; pos < raw.size() || pos == 0; pos += 65535) {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - pos);
    z.push_back(pos + n >= raw.size() ? 1 : 0);
    z.insert(z.end(), {static_cast<std::uint8_t>(n), static_cast<std::uint8_t>(n >> 8),
                       static_cast<std::uint8_t>(~n), static_cast<std::uint8_t>(~n >> 8)});
    z.insert(z.end(), raw.begin() + pos, raw.begin() + pos + n);
    if (raw.empty()) break;
  }
  std::uint32_t a = 1, b = 0;
  for (std::uint8_t c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  Put32(&z, (b << 16) | a);
  Chunk(&png, "IDAT", z);
  Chunk(&png, "IEND", {});
  return png;
}

int Lum(int r, int g, int b) {
  return static_cast<int>(std::lround(0.299 * r + 0.587 * g + 0.114 * b));
}

class ImageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("stwp_image_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const Bytes& bytes) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
    return path;
  }
  std::string Write(const std::string& name, const std::string& text) const {
    return Write(name, Bytes(text.begin(), text.end()));
  }
  void ExpectError(const std::string& path, const std::string& needle) const {
    try {
      ReadImage(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  }
  fs::path dir_;
};

TEST_F(ImageTest, PngGray8AndGray16) {
  GrayImage im = ReadImage(Write("g8.png", EncodePng(3, 2, 8, 0, {{0, 100, 255}, {7, 8, 9}})));
  EXPECT_EQ(im.width, 3);
  EXPECT_EQ(im.height, 2);
  EXPECT_EQ(im.pixels, (Bytes{0, 100, 255, 7, 8, 9}));
  EXPECT_TRUE(im.alpha.empty());
  // 16-bit samples v * 257 map back to v exactly.
  im = ReadImage(Write("g16.png", EncodePng(2, 1, 16, 0, {{0, 0, 0xc8, 0xc8}})));
  EXPECT_EQ(im.pixels, (Bytes{0, 200}));
}

TEST_F(ImageTest, PngLowBitGrayIsScaled) {
  // 1-bit: 1 0 1 1 -> 255 0 255 255; 4-bit: 0, 15, 5 -> 0, 255, 85.
  GrayImage im = ReadImage(Write("g1.png", EncodePng(4, 1, 1, 0, {{0xb0}})));
  EXPECT_EQ(im.pixels, (Bytes{255, 0, 255, 255}));
  im = ReadImage(Write("g4.png", EncodePng(3, 1, 4, 0, {{0x0f, 0x50}})));
  EXPECT_EQ(im.pixels, (Bytes{0, 255, 85}));
}

TEST_F(ImageTest, PngGrayAlpha) {
  const GrayImage im = ReadImage(Write("ga.png", EncodePng(2, 1, 8, 4, {{10, 255, 200, 0}})));
  EXPECT_EQ(im.pixels, (Bytes{10, 200}));
  EXPECT_EQ(im.alpha, (Bytes{255, 0}));
}

TEST_F(ImageTest, PngRgbRgbaAndPaletteToLuminance) {
  GrayImage im = ReadImage(Write("rgb.png", EncodePng(2, 1, 8, 2, {{255, 0, 0, 10, 200, 30}})));
  EXPECT_EQ(im.pixels, (Bytes{static_cast<std::uint8_t>(Lum(255, 0, 0)),
                              static_cast<std::uint8_t>(Lum(10, 200, 30))}));
  im = ReadImage(Write("rgba.png", EncodePng(1, 2, 8, 6, {{0, 0, 255, 128}, {9, 9, 9, 255}})));
  EXPECT_EQ(im.pixels, (Bytes{static_cast<std::uint8_t>(Lum(0, 0, 255)), 9}));
  EXPECT_EQ(im.alpha, (Bytes{128, 255}));
  im =
      ReadImage(Write("rgb16.png", EncodePng(1, 1, 16, 2, {{0x40, 0x40, 0x80, 0x80, 0xff, 0xff}})));
  EXPECT_EQ(im.pixels, (Bytes{static_cast<std::uint8_t>(Lum(0x40, 0x80, 0xff))}));
  // Palette with a transparent entry.
  im = ReadImage(Write("pal.png", EncodePng(3, 1, 8, 3, {{0, 1, 2}},
                                            {0, 0, 0, 255, 255, 255, 0, 255, 0}, {255, 0})));
  EXPECT_EQ(im.pixels, (Bytes{0, 255, static_cast<std::uint8_t>(Lum(0, 255, 0))}));
  EXPECT_EQ(im.alpha, (Bytes{255, 0, 255}));
}

TEST_F(ImageTest, PgmVariants) {
  GrayImage im =
      ReadImage(Write("a.pgm", std::string("P2 # c\n3 1 # size\n# m\n1000\n0 500 1000\n")));
  EXPECT_EQ(im.pixels, (Bytes{0, 128, 255}));
  std::string p5 = "P5\n2 1\n#x\n65535\n";
  p5 += std::string("\x00\x00\xff\xff", 4);
  im = ReadImage(Write("b.pgm", p5));
  EXPECT_EQ(im.pixels, (Bytes{0, 255}));
  im = ReadImage(Write("c.pgm", std::string("P5 2 1 15 \x0f\x05", 12)));
  EXPECT_EQ(im.pixels, (Bytes{255, 85}));
}

TEST_F(ImageTest, BadFiles) {
  ExpectError((dir_ / "missing.png").string(), "cannot open");
  ExpectError(Write("empty.png", std::string()), "empty");
  ExpectError(Write("text.png", std::string("just some text")), "not a PGM");
  const Bytes good = EncodePng(4, 4, 8, 0, std::vector<Bytes>(4, Bytes(4, 7)));
  ASSERT_EQ(ReadImage(Write("good.png", good)).pixels.size(), 16u);
  for (std::size_t cut : {std::size_t{12}, std::size_t{40}, good.size() - 20}) {
    ExpectError(
        Write("cut" + std::to_string(cut) + ".png", Bytes(good.begin(), good.begin() + cut)),
        "PNG");
  }
  Bytes bad_crc = good;
  bad_crc[30] ^= 0xff;  // inside IHDR
  ExpectError(Write("crc.png", bad_crc), "PNG");
  ExpectError(Write("t.pgm", std::string("P5\n3 3\n255\nab")), "truncated");
  ExpectError(Write("u.pgm", std::string("P2\n3 1\n255\n1 x 2\n")), "x");
  ExpectError(Write("v.pgm", std::string("P2\n3 1\n0\n")), "maxval");
  ExpectError(Write("w.pgm", std::string("P2\n99999999 99999999\n255\n")), "too large");
}

// Headers promising far more pixels than the file holds are rejected before the raster is
// allocated (found by fuzzing: 20-byte files made the reader allocate 4 GiB).
TEST_F(ImageTest, HugeHeadersAreRejectedBeforeAllocating) {
  using testing_support::RunWithMemoryCap;
  constexpr std::size_t kCap = 32u << 20;  // below every allocation the headers promise
  const std::string p5 = Write("p5.pgm", std::string("P5 8192 8192 255\n"));
  const std::string p2 = Write("p2.pgm", std::string("P2 8192 8192 255\n0 0 0\n"));
  const std::string side = Write("side.pgm", std::string("P5 65536 65536 255\n"));
  const std::string png = Write("big.png", EncodePng(65536, 2048, 8, 6, {}));
  for (const std::string& path : {p5, p2, side, png}) {
    EXPECT_EQ(RunWithMemoryCap(kCap, [&] { ReadImage(path); }), testing_support::kInputError)
        << path;
  }
  ExpectError(p5, "truncated: expected 67108864 bytes");
  ExpectError(p2, "truncated: the header promises 8192x8192 pixels");
  ExpectError(side, "too large (max 65536 per side and 67108864 pixels)");
  ExpectError(png, "unsupported image size 65536x2048");
  // A large header with its pixels present is within the limits.
  std::string ok = "P5 4096 2 255\n";
  ok += std::string(4096 * 2, '\x7f');
  EXPECT_EQ(ReadImage(Write("ok.pgm", ok)).pixels.size(), 8192u);
}

TEST_F(ImageTest, WriteAndReadBack) {
  GrayImage g;
  g.width = 3;
  g.height = 2;
  g.pixels = {0, 1, 2, 250, 251, 252};
  const std::string pgm = (dir_ / "w.pgm").string();
  WritePgm(g, pgm);
  EXPECT_EQ(ReadImage(pgm).pixels, g.pixels);
  const std::string png = (dir_ / "w.png").string();
  WritePng(g, png);
  EXPECT_EQ(ReadImage(png).pixels, g.pixels);
  RgbImage rgb(2, 2, 10, 20, 30);
  rgb.Set(1, 0, 200, 100, 0);
  rgb.Set(5, 5, 1, 1, 1);  // out of bounds is ignored
  const std::string rgb_png = (dir_ / "rgb.png").string();
  WritePng(rgb, rgb_png);
  const GrayImage back = ReadImage(rgb_png);
  EXPECT_EQ(back.pixels[0], Lum(10, 20, 30));
  EXPECT_EQ(back.pixels[1], Lum(200, 100, 0));
  EXPECT_THROW(WritePgm(GrayImage(), pgm), InputError);
  EXPECT_THROW(WritePng(g, (dir_ / "no_such_dir" / "x.png").string()), InputError);
}

}  // namespace
}  // namespace stwp
