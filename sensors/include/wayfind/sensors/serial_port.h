// Opening a serial line: a tty is set raw, 8N1, no flow control, at the given baud rate with
// termios; anything else (a file, a FIFO, a pseudo-terminal's slave) is used as it is. Shared
// by the JY-901 reader and the belt writer.
#pragma once

#include <string>

namespace wayfind::sensors {

struct SerialPort {
  int fd = -1;
  bool is_tty = false;
};

enum class SerialMode { kRead, kWrite };

/// Opens `path` for reading or writing (writing creates a regular file if none is there and
/// never blocks: a full line buffer makes write() fail with EAGAIN). `what` names the device in
/// errors. Throws std::runtime_error naming the path and the reason (missing device, no
/// permission, a baud rate termios does not know: 2400 ... 921600).
SerialPort OpenSerialPort(const std::string& path, int baud, SerialMode mode,
                          const std::string& what);

}  // namespace wayfind::sensors
