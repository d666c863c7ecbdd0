// kit::prepare_reader_thread and check_realtime: the scheduling a device's reader thread gets.
#include <deixis/kit/reader_thread.hpp>

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <thread>

namespace {

using dx::kit::Realtime;

const dx_config_key kKeys[] = {dx::kit::kRealtimeKey};

bool parse(const char* text, Realtime& mode, std::string& error) {
  dx::kit::Config config;
  return dx::kit::Config::parse(text, kKeys, config, error) && dx::kit::parse_realtime(config, mode, error);
}

struct Outcome {
  bool ok = false;
  int policy = -1;
  std::string priority, error, name;
};

// Runs prepare_reader_thread on a fresh thread (as a driver's reader does) and reads back what
// the kernel says that thread got.
Outcome prepare_on_new_thread(Realtime mode) {
  Outcome out;
  std::thread([&] {
    out.ok = dx::kit::prepare_reader_thread("kit_reader_test_long_name", mode, out.priority, out.error);
    sched_param param{};
    pthread_getschedparam(pthread_self(), &out.policy, &param);
    char name[16] = {};
    pthread_getname_np(pthread_self(), name, sizeof name);
    out.name = name;
  }).join();
  return out;
}

bool realtime_granted() {
  std::string error;
  return dx::kit::check_realtime(Realtime::kOn, error);
}

TEST(KitReaderThread, RealtimeKeyDefaultsToAutoAndRejectsOtherValues) {
  Realtime mode = Realtime::kOff;
  std::string error;
  ASSERT_TRUE(parse("", mode, error)) << error;
  EXPECT_EQ(mode, Realtime::kAuto);
  ASSERT_TRUE(parse("realtime=off", mode, error)) << error;
  EXPECT_EQ(mode, Realtime::kOff);
  EXPECT_FALSE(parse("realtime=fast", mode, error));
  EXPECT_NE(error.find("realtime=fast"), std::string::npos) << error;
  EXPECT_NE(error.find("auto|on|off"), std::string::npos) << error;
}

TEST(KitReaderThread, NamesTheThreadWithinTheKernelsLimit) {
  const Outcome out = prepare_on_new_thread(Realtime::kOff);
  EXPECT_TRUE(out.ok);
  EXPECT_EQ(out.name, "kit_reader_test");  // 15 characters kept
}

TEST(KitReaderThread, AutoGetsFifoWhereGrantedAndNormalPriorityElse) {
  const Outcome out = prepare_on_new_thread(Realtime::kAuto);
  ASSERT_TRUE(out.ok) << out.error;  // auto never fails
  if (realtime_granted()) {
    EXPECT_EQ(out.policy, SCHED_FIFO);
    EXPECT_EQ(out.priority, "SCHED_FIFO " + std::to_string(dx::kit::kReaderPriority));
  } else {
    EXPECT_EQ(out.policy, SCHED_OTHER);
    EXPECT_NE(out.priority.find("refused"), std::string::npos) << out.priority;
  }
}

TEST(KitReaderThread, OffUndoesARealtimePolicyInheritedFromTheHost) {
  if (!realtime_granted()) GTEST_SKIP() << "this process may not use SCHED_FIFO, so no thread can inherit it";
  Outcome out;
  std::thread([&] {
    sched_param fifo{};
    fifo.sched_priority = 5;
    ASSERT_EQ(pthread_setschedparam(pthread_self(), SCHED_FIFO, &fifo), 0);
    out = prepare_on_new_thread(Realtime::kOff);  // created by a real-time thread
  }).join();
  EXPECT_TRUE(out.ok);
  EXPECT_EQ(out.policy, SCHED_OTHER);
  EXPECT_EQ(out.priority, "normal (realtime=off)");
}

// Without the right to real-time priority (an unprivileged user, RLIMIT_RTPRIO 0), realtime=on
// fails with the reason and the fix, and auto falls back. Run in a child that drops to nobody.
TEST(KitReaderThread, OnFailsWithTheReasonWhenRealtimeIsRefused) {
  if (::geteuid() != 0 && realtime_granted())
    GTEST_SKIP() << "this user may use SCHED_FIFO and cannot drop that right without being root";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    if (::geteuid() == 0 && ::setresuid(65534, 65534, 65534) != 0) _exit(10);
    rlimit none{0, 0};
    ::setrlimit(RLIMIT_RTPRIO, &none);
    std::string error;
    if (dx::kit::check_realtime(Realtime::kOn, error)) _exit(11);
    if (error.find("realtime=on") == std::string::npos || error.find("RLIMIT_RTPRIO") == std::string::npos) _exit(12);
    const Outcome on = prepare_on_new_thread(Realtime::kOn);
    if (on.ok || on.policy != SCHED_OTHER) _exit(13);
    const Outcome fallback = prepare_on_new_thread(Realtime::kAuto);
    _exit(fallback.ok && fallback.policy == SCHED_OTHER ? 0 : 14);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "10 setresuid, 11 granted, 12 reason, 13 on, 14 auto";
}

}  // namespace
