#include "wayfind/sensors/serial_port.h"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace wayfind::sensors {
namespace {

speed_t BaudConstant(int baud) {
  switch (baud) {
    case 2400:
      return B2400;
    case 4800:
      return B4800;
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 921600:
      return B921600;
    default:
      return 0;
  }
}

}  // namespace

SerialPort OpenSerialPort(const std::string& path, int baud, SerialMode mode,
                          const std::string& what) {
  const speed_t speed = BaudConstant(baud);
  if (speed == 0) {
    throw std::runtime_error(what + ": baud rate " + std::to_string(baud) +
                             " is not one of 2400 ... 921600");
  }
  const int flags = mode == SerialMode::kRead
                        ? O_RDONLY | O_NOCTTY | O_CLOEXEC
                        : O_WRONLY | O_NOCTTY | O_CLOEXEC | O_CREAT | O_APPEND | O_NONBLOCK;
  SerialPort port;
  port.fd = ::open(path.c_str(), flags, 0644);
  if (port.fd < 0) {
    throw std::runtime_error("cannot open " + what + " " + path + ": " + std::strerror(errno) +
                             (errno == EACCES ? " (add the user to the dialout group)" : ""));
  }
  port.is_tty = ::isatty(port.fd) == 1;
  if (port.is_tty) {
    termios tio{};
    if (::tcgetattr(port.fd, &tio) != 0) {
      const std::string why = std::strerror(errno);
      ::close(port.fd);
      throw std::runtime_error(what + " " + path + ": tcgetattr: " + why);
    }
    ::cfmakeraw(&tio);
    tio.c_cflag |= CLOCAL | CREAD;
    tio.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    ::cfsetispeed(&tio, speed);
    ::cfsetospeed(&tio, speed);
    if (::tcsetattr(port.fd, TCSANOW, &tio) != 0) {
      const std::string why = std::strerror(errno);
      ::close(port.fd);
      throw std::runtime_error(what + " " + path + ": tcsetattr: " + why);
    }
  }
  return port;
}

}  // namespace wayfind::sensors
