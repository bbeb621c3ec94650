// png-bench: the PNG encodings a dataset could use, timed (thread CPU time) and sized on the
// PNGs of given folders (the first 40 of each), re-encoded in memory. How the encodings in
// sensors/src/image_io.cc were chosen.
// Usage: png-bench FOLDER...   e.g. png-bench out/walk_tour/depth out/walk_tour/rgb
#include <dirent.h>
#include <png.h>
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

struct Image {
  int w = 0, h = 0, channels = 0, bit_depth = 0;
  std::vector<unsigned char> rows;
};

bool Read(const std::string& path, Image& im) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    std::fclose(f);
    return false;
  }
  png_init_io(png, f);
  png_read_info(png, info);
  im.w = static_cast<int>(png_get_image_width(png, info));
  im.h = static_cast<int>(png_get_image_height(png, info));
  im.bit_depth = png_get_bit_depth(png, info);
  im.channels = png_get_channels(png, info);
  const size_t stride = png_get_rowbytes(png, info);
  im.rows.resize(stride * im.h);
  for (int y = 0; y < im.h; ++y) png_read_row(png, &im.rows[y * stride], nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(f);
  return true;
}

void Append(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}
void Flush(png_structp) {}

struct Encoding {
  const char* name;
  int filter;  // -1: libpng's choice per row
  int level;
  int strategy;  // -1: zlib's default
};

size_t Encode(const Image& im, const Encoding& e) {
  std::vector<unsigned char> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_set_write_fn(png, &out, Append, Flush);
  png_set_IHDR(png, info, im.w, im.h, im.bit_depth,
               im.channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, e.level);
  if (e.filter >= 0) png_set_filter(png, PNG_FILTER_TYPE_BASE, e.filter);
  if (e.strategy >= 0) png_set_compression_strategy(png, e.strategy);
  png_write_info(png, info);
  const size_t stride = im.rows.size() / im.h;
  for (int y = 0; y < im.h; ++y) png_write_row(png, const_cast<png_bytep>(&im.rows[y * stride]));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out.size();
}

double ThreadMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: png-bench FOLDER...\n");
    return 2;
  }
  const Encoding encodings[] = {
      {"libpng per-row choice, level 1 (before)", -1, 1, -1},
      {"none, level 1", PNG_FILTER_NONE, 1, -1},
      {"none, level 2", PNG_FILTER_NONE, 2, -1},
      {"sub, level 1", PNG_FILTER_SUB, 1, -1},
      {"up, level 1", PNG_FILTER_UP, 1, -1},
      {"up, level 2 (depth, colour)", PNG_FILTER_UP, 2, -1},
      {"up, level 3", PNG_FILTER_UP, 3, -1},
      {"paeth, level 1", PNG_FILTER_PAETH, 1, -1},
      {"none, level 1, RLE (labels)", PNG_FILTER_NONE, 1, 3},
      {"up, level 1, RLE", PNG_FILTER_UP, 1, 3},
      {"none, level 1, Huffman only", PNG_FILTER_NONE, 1, 2},
      {"up, level 1, Huffman only", PNG_FILTER_UP, 1, 2},
      {"sub, level 1, Huffman only", PNG_FILTER_SUB, 1, 2},
  };
  for (int a = 1; a < argc; ++a) {
    std::vector<std::string> names;
    if (DIR* d = opendir(argv[a])) {
      while (dirent* e = readdir(d)) {
        const std::string n = e->d_name;
        if (n.size() > 4 && n.compare(n.size() - 4, 4, ".png") == 0) names.push_back(n);
      }
      closedir(d);
    }
    std::sort(names.begin(), names.end());
    if (names.size() > 40) names.resize(40);
    std::vector<Image> images;
    for (const auto& n : names) {
      Image im;
      if (Read(std::string(argv[a]) + "/" + n, im)) images.push_back(std::move(im));
    }
    if (images.empty()) {
      std::fprintf(stderr, "%s: no readable PNG\n", argv[a]);
      return 1;
    }
    std::printf("%s (%zu images)\n", argv[a], images.size());
    for (const Encoding& e : encodings) {
      size_t bytes = 0;
      const double t = ThreadMs();
      for (const Image& im : images) bytes += Encode(im, e);
      const double ms = (ThreadMs() - t) / images.size();
      std::printf("  %-42s %7.2f ms  %8zu bytes an image\n", e.name, ms, bytes / images.size());
    }
  }
  return 0;
}
