#include "stwp/core/image.hpp"

#include <png.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>

#include "stwp/core/types.hpp"

namespace stwp {

RgbImage::RgbImage(int w, int h, std::uint8_t r, std::uint8_t g, std::uint8_t b)
    : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3) {
  for (std::size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = r;
    rgb[i + 1] = g;
    rgb[i + 2] = b;
  }
}

void RgbImage::Set(int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  const std::size_t i = 3 * (static_cast<std::size_t>(y) * width + x);
  rgb[i] = r;
  rgb[i + 1] = g;
  rgb[i + 2] = b;
}

namespace {

// Largest image side and pixel count we accept; guards against absurd headers allocating
// gigabytes before the (missing) pixel data is found out. 2^26 pixels is a 410 m x 410 m map
// at 5 cm per cell.
constexpr long kMaxSide = 1 << 16;
constexpr long long kMaxPixels = 1LL << 26;

std::uint8_t Luminance(int r, int g, int b) {
  return static_cast<std::uint8_t>(std::lround(0.299 * r + 0.587 * g + 0.114 * b));
}

// ---------------------------------------------------------------------------------------
// PGM
// ---------------------------------------------------------------------------------------

class PgmParser {
 public:
  PgmParser(const std::string& path, const std::string& bytes) : path_(path), bytes_(bytes) {}

  GrayImage Parse() {
    const bool binary = bytes_[1] == '5';
    pos_ = 2;
    const long width = ReadInt("width");
    const long height = ReadInt("height");
    const long maxval = ReadInt("maxval");
    if (width <= 0 || height <= 0) {
      throw InputError(path_, "image size", std::to_string(width) + "x" + std::to_string(height),
                       "empty image (width and height must be > 0)");
    }
    if (width > kMaxSide || height > kMaxSide || width * height > kMaxPixels) {
      throw InputError(path_, "image size", std::to_string(width) + "x" + std::to_string(height),
                       "too large (max " + std::to_string(kMaxSide) + " per side and " +
                           std::to_string(kMaxPixels) + " pixels)");
    }
    if (maxval <= 0 || maxval > 65535) {
      throw InputError(path_, "maxval", std::to_string(maxval), "must be in [1, 65535]");
    }
    const std::size_t n = static_cast<std::size_t>(width) * height;
    // The raster is checked against what the file holds before it is allocated, so a header
    // promising more pixels than the file has costs no memory.
    const std::size_t bpp = maxval > 255 ? 2 : 1;
    if (binary) {
      // Exactly one whitespace byte separates the header from the raster.
      if (pos_ >= bytes_.size() || !std::isspace(static_cast<unsigned char>(bytes_[pos_]))) {
        throw InputError(path_, "header", "", "truncated PGM header");
      }
      ++pos_;
      if (bytes_.size() - pos_ < n * bpp) {
        throw InputError(path_, "raster", std::to_string(bytes_.size() - pos_) + " bytes",
                         "truncated: expected " + std::to_string(n * bpp) + " bytes");
      }
    } else if (bytes_.size() - pos_ < n) {  // every P2 pixel needs at least one digit
      throw InputError(path_, "raster", std::to_string(bytes_.size() - pos_) + " bytes",
                       "truncated: the header promises " + std::to_string(width) + "x" +
                           std::to_string(height) + " pixels");
    }
    GrayImage image;
    image.width = static_cast<int>(width);
    image.height = static_cast<int>(height);
    image.pixels.resize(n);
    auto scale = [&](long v, std::size_t i) {
      if (v > maxval) {
        throw InputError(path_, "pixel " + std::to_string(i), std::to_string(v),
                         "exceeds maxval " + std::to_string(maxval));
      }
      return static_cast<std::uint8_t>((v * 255 + maxval / 2) / maxval);
    };
    if (binary) {
      const auto* data = reinterpret_cast<const unsigned char*>(bytes_.data() + pos_);
      for (std::size_t i = 0; i < n; ++i) {
        const long v = bpp == 2 ? (data[2 * i] << 8) | data[2 * i + 1] : data[i];
        image.pixels[i] = scale(v, i);
      }
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        image.pixels[i] = scale(ReadInt("pixel " + std::to_string(i)), i);
      }
    }
    return image;
  }

 private:
  void SkipSpaceAndComments() {
    while (pos_ < bytes_.size()) {
      const char c = bytes_[pos_];
      if (c == '#') {
        while (pos_ < bytes_.size() && bytes_[pos_] != '\n' && bytes_[pos_] != '\r') ++pos_;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        ++pos_;
      } else {
        return;
      }
    }
  }
  long ReadInt(const std::string& field) {
    SkipSpaceAndComments();
    if (pos_ >= bytes_.size()) {
      throw InputError(path_, field, "", "truncated PGM file (expected a number)");
    }
    long v = 0;
    std::size_t digits = 0;
    while (pos_ < bytes_.size() && std::isdigit(static_cast<unsigned char>(bytes_[pos_]))) {
      if (v < (1L << 40)) v = v * 10 + (bytes_[pos_] - '0');
      ++pos_;
      ++digits;
    }
    if (digits == 0) {
      throw InputError(path_, field, std::string(1, bytes_[pos_]),
                       "malformed PGM (expected a non-negative integer)");
    }
    return v;
  }

  const std::string& path_;
  const std::string& bytes_;
  std::size_t pos_ = 0;
};

// ---------------------------------------------------------------------------------------
// PNG (libpng; errors longjmp back into ReadPngRows, which holds no C++ objects itself)
// ---------------------------------------------------------------------------------------

struct PngRead {
  png_uint_32 width = 0, height = 0;
  int channels = 0;
  std::vector<unsigned char> data;  // rows, top first, 8 bits per channel
  char error[256] = {0};
};

void PngError(png_structp png, png_const_charp message) {
  auto* out = static_cast<PngRead*>(png_get_error_ptr(png));
  std::snprintf(out->error, sizeof(out->error), "%s", message);
  png_longjmp(png, 1);
}
void PngWarning(png_structp, png_const_charp) {}

struct PngStage {
  png_structp png = nullptr;
  png_infop info = nullptr;
};

bool ReadPngRows(std::FILE* file, PngRead* out, PngStage* stage, std::vector<png_bytep>* rows) {
  stage->png = png_create_read_struct(PNG_LIBPNG_VER_STRING, out, PngError, PngWarning);
  if (!stage->png) return false;
  stage->info = png_create_info_struct(stage->png);
  if (!stage->info) return false;
  if (setjmp(png_jmpbuf(stage->png))) return false;
  png_init_io(stage->png, file);
  png_read_info(stage->png, stage->info);
  const png_uint_32 w = png_get_image_width(stage->png, stage->info);
  const png_uint_32 h = png_get_image_height(stage->png, stage->info);
  if (w == 0 || h == 0 || w > kMaxSide || h > kMaxSide ||
      static_cast<long long>(w) * h > kMaxPixels) {
    std::snprintf(out->error, sizeof(out->error),
                  "unsupported image size %ux%u (max %ld per side and %lld pixels)", w, h,
                  kMaxSide, kMaxPixels);
    return false;
  }
  // Normalise to 8-bit gray / gray+alpha / RGB / RGBA.
  png_set_expand(stage->png);  // palette -> RGB, gray < 8 bit -> 8 bit, tRNS -> alpha
  png_set_strip_16(stage->png);
  png_set_interlace_handling(stage->png);
  png_read_update_info(stage->png, stage->info);
  out->width = w;
  out->height = h;
  out->channels = png_get_channels(stage->png, stage->info);
  const std::size_t rowbytes = png_get_rowbytes(stage->png, stage->info);
  if (out->channels < 1 || out->channels > 4 || rowbytes != w * out->channels) {
    std::snprintf(out->error, sizeof(out->error), "unsupported PNG pixel layout");
    return false;
  }
  out->data.resize(rowbytes * h);
  rows->resize(h);
  for (png_uint_32 y = 0; y < h; ++y) (*rows)[y] = out->data.data() + y * rowbytes;
  png_read_image(stage->png, rows->data());
  png_read_end(stage->png, nullptr);
  return true;
}

GrayImage ReadPng(const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                       &std::fclose);
  if (!file) throw InputError(path, "image", "", "cannot open file");
  PngRead read;
  PngStage stage;
  std::vector<png_bytep> rows;
  const bool ok = ReadPngRows(file.get(), &read, &stage, &rows);
  png_destroy_read_struct(stage.png ? &stage.png : nullptr, stage.info ? &stage.info : nullptr,
                          nullptr);
  if (!ok) {
    throw InputError(path, "image", "",
                     std::string("unreadable or truncated PNG: ") +
                         (read.error[0] ? read.error : "libpng initialisation failed"));
  }
  GrayImage image;
  image.width = static_cast<int>(read.width);
  image.height = static_cast<int>(read.height);
  const std::size_t n = static_cast<std::size_t>(read.width) * read.height;
  image.pixels.resize(n);
  const int c = read.channels;
  const bool has_alpha = c == 2 || c == 4;
  if (has_alpha) image.alpha.resize(n);
  const unsigned char* d = read.data.data();
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char* px = d + i * c;
    image.pixels[i] = c >= 3 ? Luminance(px[0], px[1], px[2]) : px[0];
    if (has_alpha) image.alpha[i] = px[c - 1];
  }
  return image;
}

// Writes 8-bit rows (gray or RGB) to a PNG file.
bool WritePngRows(std::FILE* file, int width, int height, int color_type,
                  const std::vector<png_bytep>& rows, PngRead* status, PngStage* stage) {
  stage->png = png_create_write_struct(PNG_LIBPNG_VER_STRING, status, PngError, PngWarning);
  if (!stage->png) return false;
  stage->info = png_create_info_struct(stage->png);
  if (!stage->info) return false;
  if (setjmp(png_jmpbuf(stage->png))) return false;
  png_init_io(stage->png, file);
  png_set_IHDR(stage->png, stage->info, width, height, 8, color_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(stage->png, stage->info);
  png_write_image(stage->png, const_cast<png_bytepp>(rows.data()));
  png_write_end(stage->png, nullptr);
  return true;
}

void WritePngBytes(const std::string& path, int width, int height, int channels,
                   const std::vector<std::uint8_t>& data) {
  if (width <= 0 || height <= 0 ||
      data.size() != static_cast<std::size_t>(width) * height * channels) {
    throw InputError(path, "image", std::to_string(width) + "x" + std::to_string(height),
                     "empty image or pixel buffer of the wrong size");
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "wb"),
                                                       &std::fclose);
  if (!file) throw InputError(path, "image", "", "cannot open file for writing");
  std::vector<png_bytep> rows(height);
  for (int y = 0; y < height; ++y) {
    rows[y] = const_cast<png_bytep>(data.data() + static_cast<std::size_t>(y) * width * channels);
  }
  PngRead status;
  PngStage stage;
  const bool ok =
      WritePngRows(file.get(), width, height,
                   channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY, rows, &status, &stage);
  png_destroy_write_struct(stage.png ? &stage.png : nullptr, stage.info ? &stage.info : nullptr);
  if (!ok || std::fflush(file.get()) != 0) {
    throw InputError(path, "image", "", std::string("cannot write PNG: ") + status.error);
  }
}

}  // namespace

GrayImage ReadImage(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "image", "", "cannot open file (missing or unreadable)");
  unsigned char magic[8] = {0};
  in.read(reinterpret_cast<char*>(magic), 8);
  const std::streamsize got = in.gcount();
  static const unsigned char kPngMagic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (got == 8 && std::memcmp(magic, kPngMagic, 8) == 0) {
    in.close();
    return ReadPng(path);
  }
  if (got >= 2 && magic[0] == 'P' && (magic[1] == '2' || magic[1] == '5')) {
    in.seekg(0);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return PgmParser(path, bytes).Parse();
  }
  if (got == 0) throw InputError(path, "image", "", "empty file, not an image");
  throw InputError(path, "image", "", "not a PGM (P2/P5) or PNG file");
}

void WritePgm(const GrayImage& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height) {
    throw InputError(path, "image",
                     std::to_string(image.width) + "x" + std::to_string(image.height),
                     "empty image or pixel buffer of the wrong size");
  }
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(path, "image", "", "cannot open file for writing");
  out << "P5\n" << image.width << ' ' << image.height << "\n255\n";
  out.write(reinterpret_cast<const char*>(image.pixels.data()),
            static_cast<std::streamsize>(image.pixels.size()));
  if (!out) throw InputError(path, "image", "", "write failed");
}

void WritePng(const RgbImage& image, const std::string& path) {
  WritePngBytes(path, image.width, image.height, 3, image.rgb);
}

void WritePng(const GrayImage& image, const std::string& path) {
  WritePngBytes(path, image.width, image.height, 1, image.pixels);
}

}  // namespace stwp
