// The .oni reader: records walked with a stream, payloads decoded into reused buffers.
#include "wayfind/sensors/oni_file.h"

#include <jpeglib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>
#include <thread>
#include <tuple>

namespace wayfind::sensors {
namespace {
namespace fs = std::filesystem;

constexpr uint32_t kRecordMagic = 0x0052494E;  // "NIR\0"
constexpr size_t kFileHeaderSize = 24;
constexpr uint32_t kMaxFieldsSize = 1u << 20;    // a record's fields: names and properties
constexpr uint32_t kMaxPayloadSize = 64u << 20;  // one frame: 4096x4096 uint16 fits

enum RecordType : uint32_t {
  kNodeAdded1004 = 0x02,
  kIntProperty = 0x03,
  kRealProperty = 0x04,
  kStringProperty = 0x05,
  kGeneralProperty = 0x06,
  kNewData = 0x0A,
  kEnd = 0x0B,
  kNodeAdded1005 = 0x0C,
  kNodeAdded = 0x0D,
};

uint32_t U32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
uint64_t U64(const uint8_t* p) { return uint64_t(U32(p)) | uint64_t(U32(p + 4)) << 32; }
uint16_t U16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | p[1] << 8); }

// A record read from the file: its header and its fields (header included); the payload is
// left in the file at `payload_at`.
struct Record {
  uint64_t at = 0;  // file offset of the record
  uint32_t type = 0, node = 0, fields_size = 0, payload_size = 0;
  uint64_t payload_at = 0;
  std::vector<uint8_t> fields;
};

// Reads fields one after another, checking every length against what the record holds.
class FieldReader {
 public:
  FieldReader(const Record& r, size_t header_size, const std::string& where)
      : r_(r), pos_(header_size), where_(where) {}
  const uint8_t* Take(size_t n) {
    if (pos_ + n > r_.fields.size())
      throw std::runtime_error(where_ + ": a record's fields end early (type " +
                               std::to_string(r_.type) + ")");
    const uint8_t* p = r_.fields.data() + pos_;
    pos_ += n;
    return p;
  }
  uint32_t U32() { return sensors::U32(Take(4)); }
  uint64_t U64() { return sensors::U64(Take(8)); }
  std::string String() {
    const uint32_t n = U32();
    if (n == 0 || n > 4096) throw std::runtime_error(where_ + ": a bad string length");
    const uint8_t* p = Take(n);
    return std::string(reinterpret_cast<const char*>(p),
                       strnlen(reinterpret_cast<const char*>(p), n));
  }
  size_t left() const { return r_.fields.size() - pos_; }

 private:
  const Record& r_;
  size_t pos_;
  std::string where_;
};

// The record stream of one file.
class RecordStream {
 public:
  explicit RecordStream(const std::string& path) : path_(path) {
    if (!fs::exists(path)) throw std::runtime_error("no such recording: " + path);
    in_.open(path, std::ios::binary);
    if (!in_) throw std::runtime_error("cannot open " + path);
    uint8_t h[kFileHeaderSize];
    if (!in_.read(reinterpret_cast<char*>(h), kFileHeaderSize) || std::memcmp(h, "NI10", 4) != 0)
      throw std::runtime_error(path + ": not an .oni recording (no \"NI10\" header)");
    info_.version_major = h[4];
    info_.version_minor = h[5];
    info_.version_maintenance = U16(h + 6);
    // Files before 1.0.1.0 have a 32-bit undo position in every record header.
    info_.legacy_header = std::make_tuple(h[4], h[5], U16(h + 6)) < std::make_tuple(1, 0, 1);
    header_size_ = info_.legacy_header ? 24 : 28;
    pos_ = kFileHeaderSize;
  }

  size_t header_size() const { return header_size_; }
  OniInfo& info() { return info_; }
  const std::string& path() const { return path_; }
  uint64_t pos() const { return pos_; }
  void Seek(uint64_t at) { pos_ = at; }

  // The next record, or false at the end (an end record, the end of the file, or a record
  // cut short by the end of the file, as a recorder that was killed leaves).
  bool Next(Record& r) {
    uint8_t h[28];
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(pos_));
    if (!in_.read(reinterpret_cast<char*>(h), static_cast<std::streamsize>(header_size_)))
      return false;
    r.at = pos_;
    if (U32(h) != kRecordMagic)
      throw std::runtime_error(path_ + ": no record at byte " + std::to_string(pos_));
    r.type = U32(h + 4);
    r.node = U32(h + 8);
    r.fields_size = U32(h + 12);
    r.payload_size = U32(h + 16);
    if (r.fields_size < header_size_ || r.fields_size > kMaxFieldsSize ||
        r.payload_size > kMaxPayloadSize)
      throw std::runtime_error(path_ + ": a broken record at byte " + std::to_string(pos_) +
                               " (fields " + std::to_string(r.fields_size) + " bytes, payload " +
                               std::to_string(r.payload_size) + ")");
    r.fields.resize(r.fields_size);
    std::memcpy(r.fields.data(), h, header_size_);
    if (!in_.read(reinterpret_cast<char*>(r.fields.data() + header_size_),
                  static_cast<std::streamsize>(r.fields_size - header_size_)))
      return false;
    r.payload_at = pos_ + r.fields_size;
    pos_ = r.payload_at + r.payload_size;
    if (r.type == kEnd) return false;
    return true;
  }

  // Reads a record's payload into `out` (resized); false when the file ends first.
  bool Payload(const Record& r, std::vector<uint8_t>& out) {
    out.resize(r.payload_size);
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(r.payload_at));
    return static_cast<bool>(in_.read(reinterpret_cast<char*>(out.data()), r.payload_size));
  }

  // Reads every record from here to the end: the stream table and each stream's frames.
  void Scan() {
    Record r;
    while (Next(r)) {
      Describe(r);
      if (r.type == kNewData) {
        if (OniStream* s = Stream(r.node)) ++s->frames;
      }
    }
  }

  OniStream* Stream(uint32_t node) {
    for (auto& s : info_.streams)
      if (s.node_id == node) return &s;
    return nullptr;
  }

  // Node-added and property records update the stream table; others are left to the caller.
  void Describe(const Record& r) {
    const std::string where = path_ + " byte " + std::to_string(r.at);
    FieldReader f(r, header_size_, where);
    if (r.type == kNodeAdded1004 || r.type == kNodeAdded1005 || r.type == kNodeAdded) {
      OniStream s;
      s.node_id = r.node;
      s.name = f.String();
      s.node_type = static_cast<int>(f.U32());
      const uint8_t* c = f.Take(4);
      s.codec.assign(reinterpret_cast<const char*>(c), 4);
      s.codec.erase(std::find(s.codec.begin(), s.codec.end(), '\0'), s.codec.end());
      if (OniStream* old = Stream(r.node)) {
        *old = s;
      } else {
        info_.streams.push_back(s);
      }
      return;
    }
    if (r.type != kIntProperty && r.type != kRealProperty && r.type != kGeneralProperty &&
        r.type != kStringProperty)
      return;
    OniStream* s = Stream(r.node);
    if (!s) return;
    const std::string name = f.String();
    const uint32_t size = f.U32();
    const uint8_t* v = f.Take(size);
    if (name == "xnMapOutputMode" && size >= 12) {
      s->width = static_cast<int>(U32(v));
      s->height = static_cast<int>(U32(v + 4));
      s->fps = static_cast<int>(U32(v + 8));
    } else if (name == "oniPixelFormat" && size == 8) {
      s->pixel_format = static_cast<int>(U64(v));
      oni_format_.insert(r.node);
    } else if (name == "xnPixelFormat" && size == 8 && !oni_format_.count(r.node)) {
      // OpenNI 1: 1 RGB24, 2 YUV422, 3 grey 8, 4 grey 16 (depth), 5 MJPEG.
      const int f1 = static_cast<int>(U64(v));
      s->pixel_format = s->is_depth() ? 100 : f1 == 1 ? 200 : f1 == 3 ? 202 : -f1;
    } else if (name == "xnFOV" && size == 16) {
      double h, w;
      std::memcpy(&h, v, 8);
      std::memcpy(&w, v + 8, 8);
      s->hfov_rad = h;
      s->vfov_rad = w;
    }
  }

 private:
  std::string path_;
  std::ifstream in_;
  OniInfo info_;
  std::set<uint32_t> oni_format_;  // streams with an OpenNI2 pixel format (it wins)
  size_t header_size_ = 28;
  uint64_t pos_ = 0;
};

// libjpeg's errors end in longjmp back to the decoder, never in exit().
struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

void JpegErrorExit(j_common_ptr cinfo) {
  auto* e = reinterpret_cast<JpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, e->message);
  std::longjmp(e->jump, 1);
}

// Decodes a JPEG into RGB (grey is expanded); false with `error` set on a broken image.
bool DecodeJpeg(const std::vector<uint8_t>& in, std::vector<uint8_t>& rgb, int& w, int& h,
                std::string& error) {
  jpeg_decompress_struct cinfo;
  JpegError err;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = JpegErrorExit;
  err.message[0] = '\0';
  if (setjmp(err.jump)) {
    jpeg_destroy_decompress(&cinfo);
    error = err.message;
    return false;
  }
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, in.data(), static_cast<unsigned long>(in.size()));
  jpeg_read_header(&cinfo, TRUE);
  cinfo.out_color_space = JCS_RGB;
  jpeg_start_decompress(&cinfo);
  w = static_cast<int>(cinfo.output_width);
  h = static_cast<int>(cinfo.output_height);
  rgb.resize(static_cast<size_t>(w) * h * 3);
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = rgb.data() + static_cast<size_t>(cinfo.output_scanline) * w * 3;
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return true;
}

class OniFileSource final : public RgbdSource {
 public:
  explicit OniFileSource(const OniFileOptions& o) : opt_(o), rs_(o.path) {
    // Scan once for the stream table and the frame counts, then play from the first record.
    rs_.Scan();
    const OniStream* d = rs_.info().depth();
    if (!d) throw std::runtime_error(o.path + ": the recording has no depth stream");
    depth_node_ = d->node_id;
    if (d->codec != "16zT" && d->codec != "16zP" && d->codec != "NONE")
      throw std::runtime_error(o.path + ": depth codec '" + d->codec +
                               "' is not supported (16zT, 16zP and NONE are)");
    if (const OniStream* c = rs_.info().color(); c && o.color) {
      const bool raw = c->codec == "NONE" && (c->pixel_format == 200 || c->pixel_format == 202);
      if (raw || c->codec == "JPEG") {
        color_node_ = c->node_id;
      } else {
        color_note_ = ", colour not read (codec " + c->codec + ", pixel format " +
                      std::to_string(c->pixel_format) + ")";
      }
    }
    double hfov = d->hfov_rad, vfov = d->vfov_rad;
    if (!(hfov > 0.3 && hfov < 2.5 && vfov > 0.3 && vfov < 2.5)) {
      const auto k1 = Intrinsics::KinectV1();
      hfov = 2 * std::atan(k1.width / (2 * k1.fx));
      vfov = 2 * std::atan(k1.height / (2 * k1.fy));
      fov_assumed_ = true;
    }
    hfov_deg_ = hfov * 180 / M_PI;
    vfov_deg_ = vfov * 180 / M_PI;
    if (d->width <= 0 || d->height <= 0 || d->width > 4096 || d->height > 4096)
      throw std::runtime_error(o.path + ": the depth stream has no valid mode (" +
                               std::to_string(d->width) + "x" + std::to_string(d->height) + ")");
    k_ = Intrinsics::FromFov(d->width, d->height, hfov_deg_, vfov_deg_);
    frames_ = d->frames;
    // Play from the first record; the stream table is kept (modes may change along the file
    // and are read again where they do).
    rs_.Seek(kFileHeaderSize);
  }

  bool Next(RgbdFrame& frame) override {
    Record r;
    while (true) {
      if (!rs_.Next(r)) return false;
      rs_.Describe(r);
      if (r.type != kNewData) continue;
      if (r.node == color_node_) {
        ReadColor(r);
        continue;
      }
      if (r.node != depth_node_) continue;
      uint64_t ts = 0;
      if (!ReadDepth(r, frame, ts)) return false;
      PairColor(ts, frame);
      Pace(ts);
      return true;
    }
  }

  Intrinsics intrinsics() const override { return k_; }

  std::string description() const override {
    std::string d = "recording " + opt_.path + " (.oni, our reader), " + std::to_string(k_.width) +
                    "x" + std::to_string(k_.height) + " depth, " + std::to_string(frames_) +
                    " frames";
    if (color_node_ != kNone) d += " + colour";
    d += color_note_;
    if (fov_assumed_) d += ", field of view not recorded: Kinect v1 assumed";
    return d;
  }

 private:
  static constexpr uint32_t kNone = 0xffffffffu;

  std::string Where(const Record& r, uint32_t frame_no) const {
    return opt_.path + " frame " + std::to_string(frame_no) + " (byte " + std::to_string(r.at) +
           ")";
  }

  // Time stamp (microseconds) and frame number of a new-data record.
  void Stamp(const Record& r, uint64_t& ts, uint32_t& frame_no) const {
    FieldReader f(r, rs_.header_size(), opt_.path);
    ts = f.U64();
    frame_no = f.U32();
  }

  bool ReadDepth(const Record& r, RgbdFrame& frame, uint64_t& ts) {
    uint32_t frame_no = 0;
    Stamp(r, ts, frame_no);
    const OniStream* s = rs_.Stream(depth_node_);
    if (!s || s->width <= 0 || s->height <= 0 || s->width > 4096 || s->height > 4096)
      throw std::runtime_error(Where(r, frame_no) + ": depth frame before its mode");
    if (!rs_.Payload(r, payload_)) return false;  // cut short by the end of the file
    const size_t n = static_cast<size_t>(s->width) * s->height;
    if (frame.depth.width != s->width || frame.depth.height != s->height)
      frame.depth.Resize(s->width, s->height);
    uint16_t* out = frame.depth.mm.data();
    size_t got = 0;
    try {
      if (s->codec == "NONE") {
        got = std::min(n, payload_.size() / 2);
        for (size_t i = 0; i < got; ++i) out[i] = U16(payload_.data() + 2 * i);
      } else {
        got = DecodeDepth16z(payload_.data(), payload_.size(), s->codec == "16zT", out, n, table_);
      }
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(Where(r, frame_no) + ": " + e.what());
    }
    if (got != n)
      throw std::runtime_error(Where(r, frame_no) + ": " + std::to_string(got) + " of " +
                               std::to_string(n) + " depth pixels");
    const int format = s->pixel_format;
    if (format == 101) {
      for (size_t i = 0; i < n; ++i) out[i] = static_cast<uint16_t>((out[i] + 5) / 10);
    } else if (format != 100 && format != 0) {
      throw std::runtime_error(Where(r, frame_no) + ": depth pixel format " +
                               std::to_string(format) + " is not supported (1 mm, 100 um are)");
    }
    if (!have_first_) {
      first_ts_ = ts;
      have_first_ = true;
      next_wall_ = std::chrono::steady_clock::now();
    }
    // Microseconds since the first frame; a damaged stamp (before the first, or past a year
    // after it) is held at the previous frame's.
    const uint64_t since = ts >= first_ts_ ? ts - first_ts_ : 0;
    if (since <= kMaxSinceUs) last_since_ = since;
    frame.stamp_ns = static_cast<TimestampNs>(last_since_) * 1000;
    frame.sequence = read_++;
    frame.intrinsics = k_;
    if (k_.width != s->width || k_.height != s->height)
      frame.intrinsics = Intrinsics::FromFov(s->width, s->height, hfov_deg_, vfov_deg_);
    return true;
  }

  void ReadColor(const Record& r) {
    uint64_t ts = 0;
    uint32_t frame_no = 0;
    Stamp(r, ts, frame_no);
    const OniStream* s = rs_.Stream(color_node_);
    if (!s || !rs_.Payload(r, payload_)) return;
    if (s->codec == "JPEG") {
      std::string error;
      if (!DecodeJpeg(payload_, color_, cw_, ch_, error)) {
        throw std::runtime_error(Where(r, frame_no) + ": broken JPEG colour (" + error + ")");
      }
    } else {
      cw_ = s->width;
      ch_ = s->height;
      const size_t n = static_cast<size_t>(cw_) * ch_;
      const int bpp = s->pixel_format == 200 ? 3 : 1;
      if (cw_ <= 0 || ch_ <= 0 || payload_.size() < n * bpp)
        throw std::runtime_error(Where(r, frame_no) + ": colour frame of " +
                                 std::to_string(payload_.size()) + " bytes for " +
                                 std::to_string(cw_) + "x" + std::to_string(ch_));
      color_.resize(n * 3);
      for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) color_[3 * i + c] = payload_[bpp * i + (bpp == 3 ? c : 0)];
    }
    color_ts_ = ts;
    have_color_ = true;
  }

  // The colour frame nearest the depth frame in time: the latest one read, or the next one
  // when it comes after the depth in the file (records of one instant are in either order).
  void PairColor(uint64_t ts, RgbdFrame& frame) {
    frame.color.width = frame.color.height = 0;
    frame.color.rgb.clear();
    if (color_node_ == kNone) return;
    if (!have_color_ || color_ts_ < ts) {
      const uint64_t back = rs_.pos();
      Record r;
      bool found = false;
      while (!found) {
        const uint64_t at = rs_.pos();
        if (!rs_.Next(r)) break;
        if (r.type == kNewData && r.node == depth_node_) {
          rs_.Seek(at);
          break;
        }
        rs_.Describe(r);
        if (r.type == kNewData && r.node == color_node_) {
          ReadColor(r);
          found = true;
        }
      }
      if (!found) rs_.Seek(back);
    }
    const OniStream* s = rs_.Stream(color_node_);
    const double period_us = s && s->fps > 0 ? 1e6 / s->fps : 33333.0;
    if (!have_color_ || std::fabs(double(color_ts_) - double(ts)) > period_us) return;
    ResampleRgbNearest(color_.data(), cw_, ch_, 3 * static_cast<size_t>(cw_), frame.depth.width,
                       frame.depth.height, frame.color);
  }

  // Waits the recorded gap since the previous frame, at most 1 s (a damaged stamp or a pause
  // in the recording never stalls playback).
  void Pace(uint64_t) {
    if (!opt_.paced) return;
    const uint64_t gap = last_since_ >= paced_since_ ? last_since_ - paced_since_ : 0;
    paced_since_ = last_since_;
    next_wall_ += std::chrono::microseconds(std::min<uint64_t>(gap, 1000000));
    std::this_thread::sleep_until(next_wall_);
  }

  OniFileOptions opt_;
  RecordStream rs_;
  uint32_t depth_node_ = kNone, color_node_ = kNone;
  std::string color_note_;
  bool fov_assumed_ = false;
  double hfov_deg_ = 0, vfov_deg_ = 0;
  Intrinsics k_;
  int frames_ = 0;
  std::vector<uint8_t> payload_, color_;
  std::vector<uint16_t> table_;
  int cw_ = 0, ch_ = 0;
  uint64_t color_ts_ = 0;
  bool have_color_ = false;
  uint64_t first_ts_ = 0, read_ = 0;
  bool have_first_ = false;
  uint64_t last_since_ = 0, paced_since_ = 0;  // microseconds since the first frame
  static constexpr uint64_t kMaxSinceUs = 365ull * 24 * 3600 * 1000000;
  std::chrono::steady_clock::time_point next_wall_;
};

}  // namespace

const OniStream* OniInfo::depth() const {
  for (const auto& s : streams)
    if (s.is_depth()) return &s;
  return nullptr;
}

const OniStream* OniInfo::color() const {
  for (const auto& s : streams)
    if (s.is_color()) return &s;
  return nullptr;
}

OniInfo ReadOniInfo(const std::string& path) {
  RecordStream rs(path);
  rs.Scan();
  return rs.info();
}

std::unique_ptr<RgbdSource> OpenOniFile(const OniFileOptions& options) {
  return std::make_unique<OniFileSource>(options);
}

size_t DecodeDepth16z(const uint8_t* in, size_t n, bool table, uint16_t* out, size_t out_n,
                      std::vector<uint16_t>& scratch) {
  const uint8_t* p = in;
  const uint8_t* const end = in + n;
  auto need = [&](size_t k) {
    if (static_cast<size_t>(end - p) < k) throw std::runtime_error("16z data ends early");
  };
  size_t entries = 0;
  if (table) {
    need(2);
    entries = U16(p);
    p += 2;
    need(2 * entries);
    scratch.resize(entries);
    for (size_t i = 0; i < entries; ++i) scratch[i] = U16(p + 2 * i);
    p += 2 * entries;
  }
  size_t o = 0;
  auto emit = [&](uint16_t v) {
    if (o == out_n) throw std::runtime_error("16z data has more pixels than the frame");
    if (table) {
      if (v >= entries) throw std::runtime_error("16zT index past its table");
      v = scratch[v];
    }
    out[o++] = v;
  };
  // After a 0xF nibble (or 0xFF byte): a byte delta (high bit set, biased by 192) or a big-
  // endian full value.
  uint16_t last = 0;
  auto long_value = [&]() {
    need(1);
    const uint8_t c = *p;
    if (c & 0x80) {
      last = static_cast<uint16_t>(last - (c - 192));
      ++p;
    } else {
      need(2);
      last = static_cast<uint16_t>(c << 8 | p[1]);
      p += 2;
    }
    emit(last);
  };
  need(2);
  last = U16(p);
  p += 2;
  emit(last);
  while (p < end) {
    const uint8_t c = *p;
    if (c < 0xE0) {  // two 4-bit deltas biased by 6; 0xF = a long value follows, 0xD = none
      const int d1 = c >> 4, d2 = c & 0x0F;
      last = static_cast<uint16_t>(last - (d1 - 6));
      emit(last);
      ++p;
      if (d2 == 0x0F) {
        long_value();
      } else if (d2 != 0x0D) {
        last = static_cast<uint16_t>(last - (d2 - 6));
        emit(last);
      }
    } else if (c == 0xFF) {
      ++p;
      long_value();
    } else {  // 0xE1-0xEF: that many pairs of repeated values
      for (int k = c - 0xE0; k > 0; --k) {
        emit(last);
        emit(last);
      }
      ++p;
    }
  }
  return o;
}

}  // namespace wayfind::sensors
