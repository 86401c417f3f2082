#include "glassnav/contact/serial_adc.hpp"

#include "glassnav/error.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

namespace glassnav {

unsigned baudConstant(int baud) {
  switch (baud) {
    case 1200:
      return B1200;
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
#ifdef B460800
    case 460800:
      return B460800;
#endif
#ifdef B500000
    case 500000:
      return B500000;
#endif
#ifdef B921600
    case 921600:
      return B921600;
#endif
#ifdef B1000000
    case 1000000:
      return B1000000;
#endif
#ifdef B2000000
    case 2000000:
      return B2000000;
#endif
    default:
      break;
  }
  fail("baud rate ", baud,
       " bit/s is not a supported termios rate (e.g. 9600, 57600, 115200, 230400, 921600)");
}

void SerialAdcConfig::validate() const {
  require(!port.empty(), "SerialAdcConfig.port", "''", "must name a device");
  baudConstant(baud);
  protocol.validate();
  require(std::isfinite(reconnect_initial_backoff) && reconnect_initial_backoff > 0.0,
          "SerialAdcConfig.reconnect_initial_backoff", reconnect_initial_backoff, "must be > 0 s");
  require(std::isfinite(reconnect_max_backoff) && reconnect_max_backoff >= reconnect_initial_backoff,
          "SerialAdcConfig.reconnect_max_backoff", reconnect_max_backoff,
          "must be >= reconnect_initial_backoff s");
}

SerialAdcContactSensor::SerialAdcContactSensor(SerialAdcConfig config,
                                               std::chrono::steady_clock::time_point epoch)
    : config_(std::move(config)),
      epoch_(epoch),
      parser_((config_.validate(), config_.protocol)),
      buffer_(4096) {
  std::string error;
  fd_ = openPort(error);
  if (fd_ < 0) fail("SerialAdcContactSensor: cannot open '", config_.port, "': ", error);
  parser_.resync();
  backoff_ = config_.reconnect_initial_backoff;
}

SerialAdcContactSensor::~SerialAdcContactSensor() {
  if (fd_ >= 0) ::close(fd_);
}

double SerialAdcContactSensor::now() const {
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch_).count();
  return std::round(s * 1e6) / 1e6;
}

int SerialAdcContactSensor::openPort(std::string& error) const {
  const int fd = ::open(config_.port.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error = std::strerror(errno);
    return -1;
  }
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    error = std::string("not a terminal (") + std::strerror(errno) + ")";
    ::close(fd);
    return -1;
  }
  ::cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | CSTOPB | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  // VMIN=1 makes a read without data fail with EAGAIN (O_NONBLOCK), so that 0 unambiguously means hang-up.
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  const auto speed = static_cast<speed_t>(baudConstant(config_.baud));
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0 ||
      ::tcsetattr(fd, TCSANOW, &tio) != 0) {
    error = std::string("cannot configure the port (") + std::strerror(errno) + ")";
    ::close(fd);
    return -1;
  }
  ::tcflush(fd, TCIFLUSH);  // bytes queued before we listened are stale
  return fd;
}

void SerialAdcContactSensor::lose() {
  ::close(fd_);
  fd_ = -1;
  ++disconnects_;
  backoff_ = config_.reconnect_initial_backoff;
  next_retry_ = now() + backoff_;
}

SensorStats SerialAdcContactSensor::stats() const {
  SensorStats s;
  s.samples = samples_;
  s.lines = parser_.lines();
  s.bytes = bytes_;
  s.skipped = parser_.skipped();
  s.disconnects = disconnects_;
  s.reconnects = reconnects_;
  return s;
}

ReadStatus SerialAdcContactSensor::read(std::vector<ContactSample>& out, double timeout_s) {
  const double deadline = now() + std::max(0.0, timeout_s);
  const std::size_t first = out.size();
  for (;;) {
    const double t_now = now();
    if (fd_ < 0) {
      if (t_now >= next_retry_) {
        std::string error;
        fd_ = openPort(error);
        if (fd_ >= 0) {
          ++reconnects_;
          parser_.resync();
          backoff_ = config_.reconnect_initial_backoff;
          continue;
        }
        backoff_ = std::min(2.0 * backoff_, config_.reconnect_max_backoff);
        next_retry_ = t_now + backoff_;
      }
      const double wake = std::min(deadline, next_retry_);
      if (t_now >= deadline) return ReadStatus::Offline;
      // poll() with no descriptor: an interruptible sleep, so a signal ends the wait at once.
      if (::poll(nullptr, 0, static_cast<int>(std::ceil((wake - t_now) * 1e3))) < 0 && errno == EINTR)
        return ReadStatus::Offline;
      continue;
    }

    pollfd pfd{fd_, POLLIN, 0};
    const int wait_ms = static_cast<int>(std::ceil(std::max(0.0, deadline - t_now) * 1e3));
    const int ready = ::poll(&pfd, 1, wait_ms);
    if (ready < 0) {
      if (errno == EINTR) return ReadStatus::Ok;
      lose();
      return ReadStatus::LinkLost;
    }
    if (ready == 0) return ReadStatus::Ok;  // timeout
    bool lost = (pfd.revents & (POLLERR | POLLNVAL)) != 0;
    // Drain what is there; a hang-up still lets queued bytes be read, then read() fails with EIO or gives 0.
    while (!lost) {
      const ssize_t got = ::read(fd_, buffer_.data(), buffer_.size());
      if (got > 0) {
        bytes_ += static_cast<std::uint64_t>(got);
        const double t = std::max(now(), last_t_);
        samples_ += parser_.feed(buffer_.data(), static_cast<std::size_t>(got), t, out);
        last_t_ = t;
        // A terminal read returns all that is queued, so a short read means drained: no extra read() just
        // to see EAGAIN (system calls are most of the cost of the live path).
        if (static_cast<std::size_t>(got) < buffer_.size()) break;
        continue;
      }
      if (got < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
      if (got < 0 && errno == EINTR) continue;
      lost = true;  // 0 (hang-up with VMIN=1) or EIO/ENXIO: the device is gone
    }
    if (!lost && (pfd.revents & POLLHUP) != 0) lost = true;
    if (lost) {
      lose();
      return ReadStatus::LinkLost;
    }
    if (out.size() > first || now() >= deadline) return ReadStatus::Ok;
  }
}

}  // namespace glassnav
