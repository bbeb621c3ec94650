#include "wayfind/sensors/image_io.h"

#include "wayfind/sensors/safe_io.h"

#include <png.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

namespace wayfind::sensors {
namespace {

struct FileCloser {
  void operator()(FILE* f) const {
    if (f) std::fclose(f);
  }
};
using FilePtr = std::unique_ptr<FILE, FileCloser>;

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(Printable(path) + ": " + what);
}

// How a PNG is compressed, chosen by measurement on Kinect v1, Kinect v2 and RealSense
// sequences (bench/png_bench.cc): depth and colour with the "up" filter at zlib level 2
// (1.3-2.4x faster than libpng's per-row filter choice; files 10% smaller to 1% larger);
// label images, runs of few values, unfiltered with run-length coding (4x faster, 40%
// smaller).
struct Encoding {
  int filter = PNG_FILTER_UP;
  int level = 2;
  int strategy = 0;  // Z_DEFAULT_STRATEGY
};
constexpr Encoding kImageEncoding{};
constexpr Encoding kLabelEncoding{PNG_FILTER_NONE, 1, 3 /* Z_RLE */};

// Writes rows of `bit_depth` bits, `channels` channels. Big-endian for 16-bit as PNG requires.
void WritePng(const std::string& path, int w, int h, int channels, int bit_depth,
              const uint8_t* data, const Encoding& enc, Sync sync) {
  AtomicFile f(path);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    Fail(path, "libpng init failed");
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    Fail(path, "libpng write error");
  }
  png_init_io(png, f.file());
  const int color_type = channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB;
  png_set_IHDR(png, info, w, h, bit_depth, color_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, enc.level);
  png_set_compression_strategy(png, enc.strategy);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, enc.filter);
  png_write_info(png, info);
  if (bit_depth == 16) png_set_swap(png);  // our buffers are little-endian uint16
  const size_t stride = static_cast<size_t>(w) * channels * (bit_depth / 8);
  for (int y = 0; y < h; ++y) {
    png_write_row(png, const_cast<png_bytep>(data + y * stride));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  f.Commit(sync);
}

struct Decoded {
  int w = 0, h = 0, channels = 0, bit_depth = 0;
  std::vector<uint8_t> data;
};

// Largest image read: 8192 x 8192 pixels (Intrinsics::Validate's bound), checked on the
// header before anything is decoded.
constexpr uint32_t kMaxSide = 8192;

Decoded ReadPngFile(FILE* file, uintmax_t file_size, const std::string& path, bool want16);

Decoded ReadPng(const std::string& path, bool want16) {
  // A FIFO or a device would block or never end: regular files only.
  const uintmax_t size = RequireRegularFile(path, uintmax_t{256} << 20);
  FilePtr f(std::fopen(path.c_str(), "rb"));
  if (!f) Fail(path, "cannot open");
  return ReadPngFile(f.get(), size, path, want16);
}

Decoded ReadPngMemory(const std::string& bytes, const std::string& name, bool want16) {
  if (bytes.empty()) Fail(name, "not a PNG file");
  FilePtr f(fmemopen(const_cast<char*>(bytes.data()), bytes.size(), "rb"));
  if (!f) Fail(name, "cannot open");
  return ReadPngFile(f.get(), bytes.size(), name, want16);
}

Decoded ReadPngFile(FILE* file, uintmax_t file_size, const std::string& path, bool want16) {
  uint8_t sig[8];
  if (std::fread(sig, 1, 8, file) != 8 || png_sig_cmp(sig, 0, 8) != 0) {
    Fail(path, "not a PNG file");
  }
  // libpng's messages are kept for ours instead of going to stderr.
  std::string png_error;
  png_structp png = png_create_read_struct(
      PNG_LIBPNG_VER_STRING, &png_error,
      [](png_structp p, png_const_charp msg) {
        *static_cast<std::string*>(png_get_error_ptr(p)) = msg ? msg : "";
        png_longjmp(p, 1);
      },
      [](png_structp, png_const_charp) {});
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_read_struct(&png, &info, nullptr);
    Fail(path, "libpng init failed");
  }
  Decoded d;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    Fail(path, "corrupt PNG" + (png_error.empty() ? std::string() : ": " + png_error));
  }
  png_init_io(png, file);
  png_set_sig_bytes(png, 8);
  png_read_info(png, info);
  const uint32_t pw = png_get_image_width(png, info), ph = png_get_image_height(png, info);
  if (pw == 0 || ph == 0 || pw > kMaxSide || ph > kMaxSide) {
    png_destroy_read_struct(&png, &info, nullptr);
    Fail(path,
         "image size " + std::to_string(pw) + "x" + std::to_string(ph) + " out of range (1..8192)");
  }
  // Deflate expands at most 1032:1, so a header declaring more pixels than the file's bytes
  // can hold is refused before anything is allocated.
  const uint64_t raw =
      (uint64_t{pw} * png_get_channels(png, info) * png_get_bit_depth(png, info) / 8 + 1) * ph;
  if (raw > 1032 * uint64_t{file_size} + 4096) {
    png_destroy_read_struct(&png, &info, nullptr);
    Fail(path, "declares " + std::to_string(pw) + "x" + std::to_string(ph) + " pixels but holds " +
                   std::to_string(file_size) + " bytes, more than deflate can expand");
  }
  d.w = static_cast<int>(pw);
  d.h = static_cast<int>(ph);
  const int ct = png_get_color_type(png, info);
  const int bd = png_get_bit_depth(png, info);
  if (want16) {
    if (ct != PNG_COLOR_TYPE_GRAY || bd != 16) {
      png_destroy_read_struct(&png, &info, nullptr);
      Fail(path, "expected a 16-bit single-channel PNG");
    }
    png_set_swap(png);
  } else {
    if (bd == 16) png_set_strip_16(png);
    if (ct == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (ct == PNG_COLOR_TYPE_GRAY || ct == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
    if (ct & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
    if (ct == PNG_COLOR_TYPE_GRAY && bd < 8) png_set_expand_gray_1_2_4_to_8(png);
  }
  // Interlaced (Adam7) files are read whole: each row is filled in over the seven passes.
  const int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  d.channels = png_get_channels(png, info);
  d.bit_depth = png_get_bit_depth(png, info);
  const size_t stride = png_get_rowbytes(png, info);
  d.data.resize(stride * d.h);
  for (int pass = 0; pass < passes; ++pass) {
    for (int y = 0; y < d.h; ++y) png_read_row(png, d.data.data() + y * stride, nullptr);
  }
  png_destroy_read_struct(&png, &info, nullptr);
  return d;
}

}  // namespace

void WriteDepthPng(const std::string& path, const DepthImage& depth, Sync sync) {
  WritePng(path, depth.width, depth.height, 1, 16,
           reinterpret_cast<const uint8_t*>(depth.mm.data()), kImageEncoding, sync);
}

void WriteColorPng(const std::string& path, const ColorImage& color, Sync sync) {
  WritePng(path, color.width, color.height, 3, 8, color.rgb.data(), kImageEncoding, sync);
}

void WriteGray8Png(const std::string& path, int width, int height,
                   const std::vector<uint8_t>& pixels, Sync sync) {
  if (pixels.size() != static_cast<size_t>(width) * height) Fail(path, "size mismatch");
  WritePng(path, width, height, 1, 8, pixels.data(), kLabelEncoding, sync);
}

void WriteGray16Png(const std::string& path, int width, int height,
                    const std::vector<uint16_t>& pixels) {
  if (pixels.size() != static_cast<size_t>(width) * height) Fail(path, "size mismatch");
  WritePng(path, width, height, 1, 16, reinterpret_cast<const uint8_t*>(pixels.data()),
           kLabelEncoding, Sync::kNow);
}

DepthImage ReadDepthPng(const std::string& path) {
  Decoded d = ReadPng(path, true);
  DepthImage out;
  out.Resize(d.w, d.h);
  std::memcpy(out.mm.data(), d.data.data(), out.mm.size() * 2);
  return out;
}

DepthImage DepthPngFromMemory(const std::string& bytes, const std::string& name) {
  Decoded d = ReadPngMemory(bytes, name, true);
  DepthImage out;
  out.Resize(d.w, d.h);
  std::memcpy(out.mm.data(), d.data.data(), out.mm.size() * 2);
  return out;
}

ColorImage ReadColorPng(const std::string& path) {
  Decoded d = ReadPng(path, false);
  if (d.channels != 3) Fail(path, "unsupported channel layout");
  ColorImage out;
  out.width = d.w;
  out.height = d.h;
  out.rgb = std::move(d.data);
  return out;
}

void WriteFileAtomic(const std::string& path, const std::string& data) {
  AtomicFile f(path);
  f.Write(data.data(), data.size());
  f.Commit();
}

}  // namespace wayfind::sensors
