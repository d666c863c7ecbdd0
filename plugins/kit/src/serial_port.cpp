#include <deixis/kit/serial_port.hpp>

#include <libserialport.h>
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <sys/eventfd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace dx::kit {
namespace {

std::string last_error(const std::string& what, const std::string& path) {
  char* message = sp_last_error_message();
  std::string text = what + " " + path + ": " + (message != nullptr ? message : "unknown error");
  sp_free_error_message(message);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text;
}

bool configure(sp_port* port, int baud) {
  return sp_set_baudrate(port, baud) == SP_OK && sp_set_bits(port, 8) == SP_OK &&
         sp_set_parity(port, SP_PARITY_NONE) == SP_OK && sp_set_stopbits(port, 1) == SP_OK &&
         sp_set_xon_xoff(port, SP_XONXOFF_DISABLED) == SP_OK && sp_set_cts(port, SP_CTS_IGNORE) == SP_OK &&
         sp_set_dsr(port, SP_DSR_IGNORE) == SP_OK;
}

bool is_pseudo_terminal(const std::filesystem::path& resolved) {
  return resolved.string().rfind("/dev/pts/", 0) == 0;
}

// A pseudo-terminal configured with termios directly: raw, 8N1, no flow control. The baud
// rate is set too, though a pty ignores it.
int open_pseudo_terminal(const std::string& path, int baud, std::string& error) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error = "cannot open serial port " + path + ": " + std::strerror(errno);
    return -1;
  }
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) {
    error = "cannot configure serial port " + path + ": " + std::strerror(errno);
    ::close(fd);
    return -1;
  }
  cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~(CRTSCTS | CSTOPB | PARENB);
  tio.c_iflag &= ~(IXON | IXOFF | IXANY);
  const speed_t speed = baud == 9600 ? B9600 : baud == 19200 ? B19200 : baud == 38400 ? B38400
                        : baud == 57600 ? B57600 : baud == 230400 ? B230400 : baud == 460800 ? B460800
                        : baud == 921600 ? B921600 : B115200;
  cfsetispeed(&tio, speed);
  cfsetospeed(&tio, speed);
  tcsetattr(fd, TCSANOW, &tio);
  tcflush(fd, TCIOFLUSH);
  return fd;
}

}  // namespace

// Real ports go through libserialport. libserialport (0.1.1) cannot open a pseudo-terminal:
// it finds a port by its /sys/class/tty entry, which ptys lack, and sp_open() needs the
// modem-line ioctls (TIOCMGET), which ptys do not implement; upstream keeps ptys out of scope
// (sigrok libserialport pull request 4). A pty (socat, a device emulator) is therefore set up
// with termios here; reading and writing are the same for both.
std::unique_ptr<SerialPort> SerialPort::open(const std::string& path, int baud, std::string& error) {
  std::error_code ec;
  const std::filesystem::path resolved = std::filesystem::canonical(path, ec);
  if (ec) {
    error = "cannot find serial port " + path + ": " + ec.message();
    return nullptr;
  }
  if (is_pseudo_terminal(resolved)) {
    const int fd = open_pseudo_terminal(path, baud, error);
    if (fd < 0) return nullptr;
    return std::unique_ptr<SerialPort>(new SerialPort(nullptr, fd, path));
  }
  return open_with_libserialport(path, resolved.string(), baud, error);
}

std::unique_ptr<SerialPort> SerialPort::open_with_libserialport(const std::string& path, const std::string& resolved,
                                                                int baud, std::string& error) {
  // udev symlinks (/dev/serial/by-id/...) are looked up by the node they point at.
  sp_port* port = nullptr;
  if (sp_get_port_by_name(resolved.c_str(), &port) != SP_OK) {
    error = last_error("cannot find serial port", path);
    return nullptr;
  }
  if (sp_open(port, SP_MODE_READ_WRITE) != SP_OK) {
    error = last_error("cannot open serial port", path);
    sp_free_port(port);
    return nullptr;
  }
  if (!configure(port, baud)) {
    error = last_error("cannot configure serial port", path) + " (" + std::to_string(baud) + " baud 8N1)";
    sp_close(port);
    sp_free_port(port);
    return nullptr;
  }
  int fd = -1;
  if (sp_get_port_handle(port, &fd) != SP_OK || fd < 0) {
    error = "serial port " + path + ": no file descriptor";
    sp_close(port);
    sp_free_port(port);
    return nullptr;
  }
  sp_flush(port, SP_BUF_BOTH);
  return std::unique_ptr<SerialPort>(new SerialPort(port, fd, path));
}

SerialPort::SerialPort(sp_port* port, int fd, std::string path)
    : port_(port), fd_(fd), wake_fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)), path_(std::move(path)) {}

SerialPort::~SerialPort() {
  if (wake_fd_ >= 0) ::close(wake_fd_);
  if (port_ != nullptr) {
    sp_close(port_);
    sp_free_port(port_);
  } else {
    ::close(fd_);
  }
}

SerialPort::ReadResult SerialPort::read(std::span<uint8_t> out, int timeout_ms, size_t& count, std::string& error) {
  count = 0;
  pollfd fds[2] = {{fd_, POLLIN, 0}, {wake_fd_, POLLIN, 0}};
  const int ready = ::poll(fds, wake_fd_ >= 0 ? 2 : 1, timeout_ms);
  if (ready < 0) {
    if (errno == EINTR) return ReadResult::Timeout;
    error = "serial port " + path_ + ": poll failed: " + std::strerror(errno);
    return ReadResult::Lost;
  }
  if (ready == 0) return ReadResult::Timeout;
  const pollfd& p = fds[0];
  if (p.revents == 0) {  // interrupted: consume the wake-up so the next wait blocks again
    uint64_t value = 0;
    (void)!::read(wake_fd_, &value, sizeof value);
    return ReadResult::Timeout;
  }
  if ((p.revents & POLLIN) == 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) {
    error = "serial port " + path_ + ": hung up (unplugged?)";
    return ReadResult::Lost;
  }
  const ssize_t n = ::read(fd_, out.data(), out.size());
  if (n > 0) {
    count = static_cast<size_t>(n);
    return ReadResult::Data;
  }
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return ReadResult::Timeout;
  error = "serial port " + path_ + ": " + (n == 0 ? std::string("end of file (unplugged?)") : std::strerror(errno));
  return ReadResult::Lost;
}

void SerialPort::interrupt() {
  if (wake_fd_ < 0) return;
  const uint64_t one = 1;
  (void)!::write(wake_fd_, &one, sizeof one);
}

bool SerialPort::write(std::span<const uint8_t> bytes, int timeout_ms, std::string& error) {
  if (port_ == nullptr) return write_fd(bytes, timeout_ms, error);
  const int written = sp_blocking_write(port_, bytes.data(), bytes.size(), static_cast<unsigned>(timeout_ms));
  if (written < 0) {
    error = last_error("cannot write to serial port", path_);
    return false;
  }
  if (static_cast<size_t>(written) != bytes.size()) {
    error = "serial port " + path_ + ": write timed out after " + std::to_string(written) + " of " +
            std::to_string(bytes.size()) + " bytes";
    return false;
  }
  return true;
}

bool SerialPort::write_fd(std::span<const uint8_t> bytes, int timeout_ms, std::string& error) {
  size_t done = 0;
  while (done < bytes.size()) {
    pollfd p{fd_, POLLOUT, 0};
    if (::poll(&p, 1, timeout_ms) <= 0 || (p.revents & POLLOUT) == 0) {
      error = "serial port " + path_ + ": write timed out after " + std::to_string(done) + " of " +
              std::to_string(bytes.size()) + " bytes";
      return false;
    }
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno != EAGAIN && errno != EINTR) {
      error = "cannot write to serial port " + path_ + ": " + std::strerror(errno);
      return false;
    }
    if (n > 0) done += static_cast<size_t>(n);
  }
  return true;
}

void SerialPort::discard_input() {
  if (port_ != nullptr) {
    sp_flush(port_, SP_BUF_INPUT);
  } else {
    tcflush(fd_, TCIFLUSH);
  }
}

bool serial_port_exists(const std::string& path) {
  struct stat info {};
  return !path.empty() && ::stat(path.c_str(), &info) == 0;
}

}  // namespace dx::kit
