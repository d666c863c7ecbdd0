// A serial port through libserialport (a pseudo-terminal through termios: libserialport cannot
// open one, see serial_port.cpp): opened 8N1 without flow control at a given baud rate,
// read with a timeout (poll on the port's descriptor, so an unplugged adapter or a closed
// pseudo-terminal is seen at once as "lost", not as endless silence).
#ifndef DEIXIS_KIT_SERIAL_PORT_HPP
#define DEIXIS_KIT_SERIAL_PORT_HPP

#include <cstdint>
#include <memory>
#include <span>
#include <string>

struct sp_port;

namespace dx::kit {

class SerialPort {
 public:
  // Opens `path` (a device node or a symlink to one, e.g. /dev/serial/by-id/...). On failure
  // returns null and says why, naming the port.
  static std::unique_ptr<SerialPort> open(const std::string& path, int baud, std::string& error);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  enum class ReadResult { Data, Timeout, Lost };
  // Waits up to timeout_ms (negative: until bytes come, the port is lost or interrupt() is
  // called) for bytes, then reads all that is there (up to out.size()) into `out` in one read.
  // Lost: the port is gone (unplugged, hung up); `error` says why. Timeout also after interrupt().
  ReadResult read(std::span<uint8_t> out, int timeout_ms, size_t& count, std::string& error);
  // Ends a wait in read() now, or the next one if none is in progress (from any thread: a
  // reader that blocks with no timeout is stopped this way, so it needs no periodic wake-ups).
  void interrupt();
  // Writes all of `bytes` within timeout_ms.
  bool write(std::span<const uint8_t> bytes, int timeout_ms, std::string& error);
  // Drops bytes received but not yet read (stale stream data before a command's answer).
  void discard_input();
  const std::string& path() const { return path_; }

 private:
  SerialPort(sp_port* port, int fd, std::string path);
  static std::unique_ptr<SerialPort> open_with_libserialport(const std::string& path, const std::string& resolved,
                                                             int baud, std::string& error);
  bool write_fd(std::span<const uint8_t> bytes, int timeout_ms, std::string& error);
  sp_port* port_;  // null for a pseudo-terminal
  int fd_;
  int wake_fd_;  // an eventfd that interrupt() signals; -1 if none could be made (then read() polls the port only)
  std::string path_;
};

// True when `path` names something that exists (cheap presence check, no open).
bool serial_port_exists(const std::string& path);

}  // namespace dx::kit

#endif  // DEIXIS_KIT_SERIAL_PORT_HPP
