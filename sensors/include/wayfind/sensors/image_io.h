// PNG reading and writing (libpng), deterministic bytes for identical inputs.
// Writers go through AtomicFile (safe_io.h): a fresh temporary name, fsync (unless the
// caller syncs later), rename.
// All functions throw std::runtime_error with the path on failure.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "wayfind/sensors/frames.h"
#include "wayfind/sensors/safe_io.h"

namespace wayfind::sensors {

void WriteDepthPng(const std::string& path, const DepthImage& depth, Sync sync = Sync::kNow);
void WriteColorPng(const std::string& path, const ColorImage& color, Sync sync = Sync::kNow);
/// 16-bit single-channel image (instance ids), row-major.
void WriteGray16Png(const std::string& path, int width, int height,
                    const std::vector<uint16_t>& pixels);
/// 8-bit single-channel image (labels), row-major.
void WriteGray8Png(const std::string& path, int width, int height,
                   const std::vector<uint8_t>& pixels, Sync sync = Sync::kNow);

/// Reads a 16-bit single-channel PNG as is (no unit conversion).
DepthImage ReadDepthPng(const std::string& path);
/// The same from the bytes of a PNG file; `name` is used in messages.
DepthImage DepthPngFromMemory(const std::string& bytes, const std::string& name);
/// Reads an 8-bit RGB or RGBA or gray PNG into RGB.
ColorImage ReadColorPng(const std::string& path);

/// Writes `data` to path via a temporary file and rename.
void WriteFileAtomic(const std::string& path, const std::string& data);

}  // namespace wayfind::sensors
