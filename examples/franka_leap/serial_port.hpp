// A POSIX serial port for the U2D2 (FTDI) adapter: termios raw mode, 8N1, no flow control, any of
// the Dynamixel baud rates (57600 up to 4 Mbaud), and reads that wait at most a timeout (poll), so
// a silent or unplugged bus never hangs the caller.
#pragma once

#include <codex/error.hpp>

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

namespace codex::dynamixel {

class SerialError : public Error {
 public:
  using Error::Error;
};

inline speed_t baud_constant(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 1000000:
      return B1000000;
    case 2000000:
      return B2000000;
    case 3000000:
      return B3000000;
    case 4000000:
      return B4000000;
    default:
      throw SerialError("baud rate " + std::to_string(baud) +
                        " is not one the Dynamixel servos support here (9600, 57600, 115200, "
                        "1000000, 2000000, 3000000, 4000000)");
  }
}

class SerialPort {
 public:
  SerialPort(const std::string& device, int baud) : device_(device) {
    const speed_t speed = baud_constant(baud);
    fd_ = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) fail("cannot open");
    termios tio{};
    if (tcgetattr(fd_, &tio) != 0) fail("is not a serial port (tcgetattr)");
    cfmakeraw(&tio);
    tio.c_cflag |= CLOCAL | CREAD;
    tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    if (cfsetispeed(&tio, speed) != 0 || cfsetospeed(&tio, speed) != 0)
      fail("cannot set the baud rate");
    if (tcsetattr(fd_, TCSANOW, &tio) != 0) fail("cannot configure (tcsetattr)");
    tcflush(fd_, TCIOFLUSH);
  }
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  ~SerialPort() {
    if (fd_ >= 0) ::close(fd_);
  }

  const std::string& device() const { return device_; }

  void write_all(std::span<const std::uint8_t> bytes) {
    std::size_t sent = 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
    while (sent < bytes.size()) {
      const ssize_t n = ::write(fd_, bytes.data() + sent, bytes.size() - sent);
      if (n > 0) {
        sent += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno != EAGAIN && errno != EINTR) fail("write failed");
      if (std::chrono::steady_clock::now() > deadline)
        throw SerialError(device_ + ": write timed out");
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, 10);
    }
  }

  // Appends whatever arrives within `timeout` (returning as soon as something arrived) to `out`;
  // returns the number of bytes read (0 on timeout).
  std::size_t read_some(std::vector<std::uint8_t>& out, std::chrono::microseconds timeout) {
    pollfd p{fd_, POLLIN, 0};
    const int ms = static_cast<int>((timeout.count() + 999) / 1000);
    const int r = ::poll(&p, 1, ms);
    if (r < 0) {
      if (errno == EINTR) return 0;
      fail("poll failed");
    }
    if (r == 0) return 0;
    if (p.revents & (POLLERR | POLLNVAL))
      throw SerialError(device_ + ": the port reported an error (unplugged?)");
    std::uint8_t buffer[512];
    const ssize_t n = ::read(fd_, buffer, sizeof(buffer));
    if (n < 0) {
      if (errno == EAGAIN || errno == EINTR) return 0;
      fail("read failed");
    }
    if (n == 0 && (p.revents & POLLHUP))
      throw SerialError(device_ + ": the line hung up (unplugged?)");
    out.insert(out.end(), buffer, buffer + n);
    return static_cast<std::size_t>(n);
  }

  void discard_input() { tcflush(fd_, TCIFLUSH); }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw SerialError(device_ + ": " + what + " (" + std::strerror(errno) + ")");
  }
  std::string device_;
  int fd_ = -1;
};

}  // namespace codex::dynamixel
