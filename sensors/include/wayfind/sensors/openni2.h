// OpenNI2 cameras (PrimeSense, Xtion, Kinect through libfreenect's driver) and .oni recordings
// as an RgbdSource. An optional backend: without libopenni2-dev at build time every entry point
// throws std::runtime_error saying so (OpenNi2Built() tells beforehand).
//
// Frames: depth as uint16 millimetres (z in the optical frame C, 0 = no reading), colour RGB888
// registered to depth where the device supports it. Time stamps: nanoseconds since the first
// frame of the session, from the device clock.
// Intrinsics come from the device's field of view; a device that reports none (the Dummy
// driver) gets the Kinect v1 field of view of reference.md.
//
// OpenNI2 is initialised once per process and shut down at exit: shutting down earlier unloads
// the drivers while their threads may still run (the Dummy driver then crashes the process).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "wayfind/sensors/sources.h"

namespace wayfind::sensors {

struct OpenNi2Options {
  /// "" or "openni" = the first device; a device URI; "Dummy" (the OpenNI2 test device);
  /// or a path to an .oni recording.
  std::string uri;
  bool color = true;                        // open the colour stream when the device has one
  bool registration = true;                 // depth-to-colour registration where supported
  int width = 640, height = 480, fps = 30;  // preferred depth mode (the closest is chosen)
  /// When not empty, an .oni recording of the streams is written there while reading.
  std::string record_oni;
};

/// True when this build has the OpenNI2 backend.
bool OpenNi2Built();

/// URIs of the connected devices (empty when none, or when built without OpenNI2).
std::vector<std::string> ListOpenNi2Devices();

/// Opens a device or recording (a recording plays through our reader, oni_file.h, at its
/// recorded pace: Debian's OniFile driver delivers no frame and can crash when closed).
/// Throws std::runtime_error with a message for the user:
/// built without OpenNI2, no device connected, cannot open the URI or file, no depth stream.
std::unique_ptr<RgbdSource> OpenOpenNi2(const OpenNi2Options& options);

/// Number of depth frames in an .oni recording, as its index says.
int OniFrameCount(const std::string& path);

}  // namespace wayfind::sensors
