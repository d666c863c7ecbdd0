// SerialPort through libserialport on a pseudo-terminal, as the serial drivers use it.
#include <deixis/kit/serial_port.hpp>

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <future>
#include <thread>

#include "support/pty.hpp"

namespace {

using dx::kit::SerialPort;

std::string link_path(const char* name) { return "/tmp/deixis_kit_" + std::string(name) + "_" + std::to_string(getpid()); }

TEST(KitSerialPort, BytesFlowBothWaysUntranslated) {
  dx::test::PseudoTerminal pty(link_path("flow"));
  std::string error;
  auto port = SerialPort::open(pty.port(), 115200, error);
  ASSERT_NE(port, nullptr) << error;
  // Bytes a cooked terminal would translate or eat: CR, LF, ^C, ^D, XOFF, 0xFF.
  const std::vector<uint8_t> raw = {0xF7, 0x0D, 0x0A, 0x03, 0x04, 0x13, 0xFF, 0x00};
  ASSERT_TRUE(port->write(raw, 1000, error)) << error;
  EXPECT_EQ(pty.read(dx::test::kPtyPatienceMs), raw);
  pty.write(raw);
  std::vector<uint8_t> got;
  uint8_t buffer[64];
  while (got.size() < raw.size()) {
    size_t n = 0;
    ASSERT_EQ(port->read(buffer, dx::test::kPtyPatienceMs, n, error), SerialPort::ReadResult::Data) << error;
    got.insert(got.end(), buffer, buffer + n);
  }
  EXPECT_EQ(got, raw);
}

TEST(KitSerialPort, SilenceIsATimeout) {
  dx::test::PseudoTerminal pty(link_path("silence"));
  std::string error;
  auto port = SerialPort::open(pty.port(), 19200, error);
  ASSERT_NE(port, nullptr) << error;
  uint8_t buffer[8];
  size_t n = 99;
  EXPECT_EQ(port->read(buffer, 20, n, error), SerialPort::ReadResult::Timeout);
  EXPECT_EQ(n, 0u);
}

TEST(KitSerialPort, UnplugIsLostAndNamesThePort) {
  const std::string link = link_path("unplug");
  dx::test::PseudoTerminal pty(link);
  std::string error;
  auto port = SerialPort::open(pty.port(), 115200, error);
  ASSERT_NE(port, nullptr) << error;
  pty.unplug();
  uint8_t buffer[8];
  size_t n = 0;
  EXPECT_EQ(port->read(buffer, dx::test::kPtyPatienceMs, n, error), SerialPort::ReadResult::Lost);
  EXPECT_NE(error.find(link), std::string::npos) << error;
  EXPECT_FALSE(dx::kit::serial_port_exists(link));
  pty.replug();  // the same path again, a new pty behind it
  EXPECT_TRUE(dx::kit::serial_port_exists(link));
  port = SerialPort::open(link, 115200, error);
  ASSERT_NE(port, nullptr) << error;
  pty.write(std::vector<uint8_t>{0x42});
  EXPECT_EQ(port->read(buffer, dx::test::kPtyPatienceMs, n, error), SerialPort::ReadResult::Data);
  EXPECT_EQ(buffer[0], 0x42);
}

// A reader that waits with no timeout (no periodic wake-ups) is stopped by interrupt() from
// another thread; the port stays usable and the next wait blocks again.
TEST(KitSerialPort, InterruptEndsAWaitWithoutTimeout) {
  dx::test::PseudoTerminal pty(link_path("interrupt"));
  std::string error;
  auto port = SerialPort::open(pty.port(), 115200, error);
  ASSERT_NE(port, nullptr) << error;
  std::promise<SerialPort::ReadResult> result;
  std::thread reader([&] {
    uint8_t buffer[8];
    size_t n = 0;
    std::string e;
    result.set_value(port->read(buffer, -1, n, e));
  });
  std::future<SerialPort::ReadResult> done = result.get_future();
  port->interrupt();
  const bool returned = done.wait_for(std::chrono::seconds(30)) == std::future_status::ready;
  if (!returned) pty.unplug();  // ends the wait as "lost", so the thread can be joined
  reader.join();
  ASSERT_TRUE(returned) << "read(-1) did not return after interrupt()";
  EXPECT_EQ(done.get(), SerialPort::ReadResult::Timeout);
  uint8_t buffer[8];
  size_t n = 99;
  EXPECT_EQ(port->read(buffer, 20, n, error), SerialPort::ReadResult::Timeout) << "the wake-up was consumed";
  pty.write(std::vector<uint8_t>{0x42});
  ASSERT_EQ(port->read(buffer, -1, n, error), SerialPort::ReadResult::Data) << error;
  EXPECT_EQ(buffer[0], 0x42);
}

// An interrupt() while no read is waiting ends the next wait at once instead of being lost.
TEST(KitSerialPort, InterruptBeforeTheWaitEndsIt) {
  dx::test::PseudoTerminal pty(link_path("interrupt_early"));
  std::string error;
  auto port = SerialPort::open(pty.port(), 115200, error);
  ASSERT_NE(port, nullptr) << error;
  port->interrupt();
  uint8_t buffer[8];
  size_t n = 99;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(port->read(buffer, 60000, n, error), SerialPort::ReadResult::Timeout);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30)) << "waited out the timeout instead";
  EXPECT_EQ(n, 0u);
}

TEST(KitSerialPort, MissingPortIsAClearError) {
  std::string error;
  EXPECT_EQ(SerialPort::open("/nonexistent/ttyDEIXIS", 9600, error), nullptr);
  EXPECT_NE(error.find("/nonexistent/ttyDEIXIS"), std::string::npos) << error;
}

TEST(KitSerialPort, BarePseudoTerminalOpensToo) {
  dx::test::PseudoTerminal pty;  // /dev/pts/N itself, no link
  std::string error;
  auto port = SerialPort::open(pty.port(), 9600, error);
  ASSERT_NE(port, nullptr) << error;
  ASSERT_TRUE(port->write(std::vector<uint8_t>{'A'}, 1000, error)) << error;
  EXPECT_EQ(pty.read(dx::test::kPtyPatienceMs), std::vector<uint8_t>{'A'});
}

}  // namespace
