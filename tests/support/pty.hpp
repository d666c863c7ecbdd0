// The device side of a serial line, for driver tests: a pseudo-terminal whose slave end the
// real plugin opens through libserialport, and whose master end the test's emulator reads and
// writes. `link` gives the port a stable path (like /dev/serial/by-id/...): unplug() closes the
// master (the plugin sees a hang-up) and replug() makes a new pty behind the same path.
#ifndef DEIXIS_TEST_SUPPORT_PTY_HPP
#define DEIXIS_TEST_SUPPORT_PTY_HPP

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace dx::test {

// How long a test waits for bytes through a pty when the wait only guards against a hang: on a
// loaded 2-core VM every pty on the machine can stall for up to ~5 s at once (the kernel's flush
// worker waits in the run queue, docs/devices.md "Faults"). A wait ends when the bytes arrive.
inline constexpr int kPtyPatienceMs = 15000;

class PseudoTerminal {
 public:
  // `link`: optional path of a symlink to the slave, replaced on replug().
  explicit PseudoTerminal(std::string link = "") : link_(std::move(link)) { create(); }
  ~PseudoTerminal() { unplug(); }
  PseudoTerminal(const PseudoTerminal&) = delete;
  PseudoTerminal& operator=(const PseudoTerminal&) = delete;

  // The path a plugin opens: the link when there is one, else /dev/pts/N.
  const std::string& port() const { return link_.empty() ? slave_path_ : link_; }
  int master() const { return master_; }
  bool plugged() const { return master_ >= 0; }

  void write(std::span<const uint8_t> bytes) const {
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(master_, bytes.data() + done, bytes.size() - done);
      if (n <= 0) throw std::runtime_error("pty write failed");
      done += static_cast<size_t>(n);
    }
  }
  void write(const std::vector<uint8_t>& bytes) const { write(std::span<const uint8_t>(bytes)); }

  // What the plugin wrote, waiting up to timeout_ms for the first byte; empty on timeout.
  std::vector<uint8_t> read(int timeout_ms) const {
    std::vector<uint8_t> out;
    pollfd p{master_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0 || (p.revents & POLLIN) == 0) return out;
    uint8_t buffer[4096];
    const ssize_t n = ::read(master_, buffer, sizeof buffer);
    if (n > 0) out.assign(buffer, buffer + n);
    return out;
  }

  // The cable is pulled: the plugin's next read sees a hang-up.
  void unplug() {
    if (master_ >= 0) ::close(master_);
    if (slave_keep_ >= 0) ::close(slave_keep_);
    master_ = slave_keep_ = -1;
    if (!link_.empty()) std::filesystem::remove(link_);
  }
  void replug() {
    unplug();
    create();
  }

 private:
  void create() {
    master_ = posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || grantpt(master_) != 0 || unlockpt(master_) != 0) throw std::runtime_error("no pty");
    slave_path_ = ptsname(master_);
    // Raw on both ends before the plugin opens it, so no byte is echoed or translated.
    slave_keep_ = ::open(slave_path_.c_str(), O_RDWR | O_NOCTTY);
    termios raw{};
    tcgetattr(slave_keep_, &raw);
    cfmakeraw(&raw);
    tcsetattr(slave_keep_, TCSANOW, &raw);
    ::close(slave_keep_);  // kept closed: an open slave would hide the hang-up from the plugin
    slave_keep_ = -1;
    if (!link_.empty()) {
      std::filesystem::remove(link_);
      std::filesystem::create_symlink(slave_path_, link_);
    }
  }

  std::string link_;
  std::string slave_path_;
  int master_ = -1;
  int slave_keep_ = -1;
};

}  // namespace dx::test

#endif  // DEIXIS_TEST_SUPPORT_PTY_HPP
