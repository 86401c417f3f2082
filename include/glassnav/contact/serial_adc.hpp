#pragma once
/// @file
/// SerialAdcContactSensor: the ADC of the contact-sensing modules on a serial line (USB-serial adapter,
/// CDC-ACM board, or a pseudo-terminal), POSIX termios only. Raw mode, 8N1, non-blocking reads with
/// poll(); the line protocol is in line_protocol.hpp. A device that disappears is reopened with back-off.

#include "glassnav/contact/contact_sensor.hpp"
#include "glassnav/contact/line_protocol.hpp"

#include <chrono>
#include <string>
#include <vector>

namespace glassnav {

/// Parameters of SerialAdcContactSensor.
struct SerialAdcConfig {
  std::string port;             ///< device path, e.g. /dev/ttyUSB0, /dev/ttyACM0, a pty or a symlink to one
  int baud = 115200;            ///< line speed [bit/s]; a standard termios rate
  LineProtocolConfig protocol;  ///< modules, ADC bits, reference voltage, line limit
  double reconnect_initial_backoff = 0.05;  ///< first wait before reopening a lost device [s]
  double reconnect_max_backoff = 1.0;       ///< the wait doubles per failed try up to this [s]

  /// Throws glassnav::Error naming the field and value of the first invalid field.
  void validate() const;
};

/// Reads samples from a serial ADC. Each sample is stamped with the monotonic time at which its line was
/// read, in seconds since `epoch`, rounded to whole microseconds (so a CSV recording reproduces it).
class SerialAdcContactSensor final : public ContactSensor {
 public:
  /// Opens `config.port`; throws glassnav::Error naming the path and the OS error if it cannot be opened
  /// or is not a terminal, or if the baud rate is not supported.
  explicit SerialAdcContactSensor(
      SerialAdcConfig config, std::chrono::steady_clock::time_point epoch = std::chrono::steady_clock::now());
  ~SerialAdcContactSensor() override;
  SerialAdcContactSensor(const SerialAdcContactSensor&) = delete;
  SerialAdcContactSensor& operator=(const SerialAdcContactSensor&) = delete;

  int modules() const override { return config_.protocol.modules; }
  ReadStatus read(std::vector<ContactSample>& out, double timeout_s) override;
  double now() const override;
  SensorStats stats() const override;

  /// True while the device is open.
  bool connected() const { return fd_ >= 0; }
  const SerialAdcConfig& config() const { return config_; }

 private:
  /// Opens and configures the port; returns an fd or -1 with `error` set.
  int openPort(std::string& error) const;
  void lose();

  SerialAdcConfig config_;
  std::chrono::steady_clock::time_point epoch_;
  LineParser parser_;
  int fd_ = -1;
  double backoff_ = 0.0;     // current reconnect wait [s]
  double next_retry_ = 0.0;  // time of the next reopen try [s]
  double last_t_ = 0.0;      // latest sample stamp, keeps stamps non-decreasing [s]
  std::uint64_t bytes_ = 0, samples_ = 0, disconnects_ = 0, reconnects_ = 0;
  std::vector<char> buffer_;
};

/// The termios speed constant of `baud` [bit/s]; throws glassnav::Error naming the value if unsupported.
unsigned baudConstant(int baud);

}  // namespace glassnav
