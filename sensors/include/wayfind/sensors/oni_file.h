// .oni recordings (the container OpenNI 1 and 2 record to) read by a parser of our own, with
// no OpenNI2 at run time: Debian's OniFile driver 2.2.0.33 lists a recording's frames but
// delivers none.
//
// The container: a 24-byte file header ("NI10", version, max time stamp, max node id), then
// records, each "NIR\0", type, node id, fields size, payload size, undo position (uint32 in
// files before version 1.0.1.0, uint64 after), all little-endian. Node-added records name a
// stream and its codec; property records give its mode, pixel format and field of view; a
// new-data record holds one frame (time stamp in microseconds, frame number) in its payload.
//
// Depth codecs: "NONE" (uint16 pixels), "16zP" (OpenNI's 16z delta code) and "16zT" (16z over
// a table of the values the frame uses; what OpenNI2's recorder writes for depth). Depth pixel
// formats: 1 mm and 100 um (read as millimetres). Colour: "NONE" RGB888 or grey, and "JPEG".
// Frames as sensors::RgbdFrame: depth in the optical frame C (z, millimetres), colour on the
// depth grid (nearest pixel), time stamps in nanoseconds since the recording's first frame.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "wayfind/sensors/sources.h"

namespace wayfind::sensors {

/// One stream of a recording, as its node-added and property records describe it.
struct OniStream {
  uint32_t node_id = 0;
  std::string name;   // "Depth", "Image", "IR", ...
  int node_type = 0;  // OpenNI's production node type: 2 depth, 3 image, 4 IR
  std::string codec;  // "16zT", "16zP", "NONE", "JPEG", "Im8z", ...
  int width = 0, height = 0, fps = 0;
  /// OpenNI2's pixel format when recorded (100 depth 1 mm, 101 depth 100 um, 200 RGB888,
  /// 202 grey 8), otherwise from OpenNI 1's (1 RGB24, 3 grey 8, 4 grey 16).
  int pixel_format = 0;
  int frames = 0;                     // new-data records found for this stream
  double hfov_rad = 0, vfov_rad = 0;  // 0 when the recording has no "xnFOV"
  bool is_depth() const { return node_type == 2; }
  bool is_color() const { return node_type == 3; }
};

/// What a recording holds. `legacy_header` is true for files before version 1.0.1.0.
struct OniInfo {
  int version_major = 0, version_minor = 0, version_maintenance = 0;
  bool legacy_header = false;
  std::vector<OniStream> streams;
  const OniStream* depth() const;
  const OniStream* color() const;
};

/// Scans a recording's records (payloads are skipped, not read). Throws std::runtime_error
/// naming the file and the byte offset when it is not an .oni recording or a record is broken.
OniInfo ReadOniInfo(const std::string& path);

struct OniFileOptions {
  std::string path;
  bool color = true;   // decode the colour stream when there is one
  bool paced = false;  // deliver frames at the recorded pace (as a camera would)
};

/// Plays a recording's depth stream (and colour, paired by time stamp) as an RgbdSource.
/// Throws std::runtime_error: no such file, not an .oni, no depth stream, an unsupported
/// depth codec or pixel format, or (from Next) a broken frame, with its frame number.
/// Intrinsics: from the recorded field of view, else Kinect v1's (the description says so).
std::unique_ptr<RgbdSource> OpenOniFile(const OniFileOptions& options);

/// Decodes one 16z frame (`table` for 16zT) into `out` (capacity `out_n` pixels); returns the
/// pixels written. Throws std::runtime_error on input that is truncated, overruns `out_n` or
/// indexes past its table. `scratch` holds the table between calls.
size_t DecodeDepth16z(const uint8_t* in, size_t n, bool table, uint16_t* out, size_t out_n,
                      std::vector<uint16_t>& scratch);

}  // namespace wayfind::sensors
