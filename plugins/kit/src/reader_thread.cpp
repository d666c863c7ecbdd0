#include "deixis/kit/reader_thread.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>

#include <cstring>
#include <thread>

namespace dx::kit {

bool parse_realtime(const Config& config, Realtime& out, std::string& error) {
  std::string value = "auto";
  if (!config.choice("realtime", {"auto", "on", "off"}, value, error)) return false;
  out = value == "on" ? Realtime::kOn : value == "off" ? Realtime::kOff : Realtime::kAuto;
  return true;
}

namespace {

// Asks for SCHED_FIFO for the calling thread; on refusal, why, and what would allow it.
bool request_fifo(std::string& reason) {
  sched_param param{};
  param.sched_priority = kReaderPriority;
  const int code = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (code == 0) return true;
  rlimit limit{};
  getrlimit(RLIMIT_RTPRIO, &limit);
  reason = std::string("SCHED_FIFO ") + std::to_string(kReaderPriority) + " refused: " + std::strerror(code) +
           " (RLIMIT_RTPRIO is " + std::to_string(limit.rlim_cur) +
           "; allow it with an rtprio line in /etc/security/limits.conf, or run as root)";
  return false;
}

}  // namespace

bool check_realtime(Realtime mode, std::string& error) {
  if (mode != Realtime::kOn) return true;
  bool granted = false;
  std::string reason;
  std::thread([&] { granted = request_fifo(reason); }).join();
  if (!granted) error = "realtime=on: " + reason;
  return granted;
}

bool prepare_reader_thread(const char* name, Realtime mode, std::string& priority, std::string& error) {
  char short_name[16] = {};
  std::strncpy(short_name, name, sizeof short_name - 1);  // the kernel's limit: 15 and the NUL
  pthread_setname_np(pthread_self(), short_name);
  if (mode == Realtime::kOff) {
    // Explicitly: a thread inherits its creator's policy, and the host's may be real-time.
    const sched_param normal{};
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
    priority = "normal (realtime=off)";
    return true;
  }
  std::string reason;
  if (request_fifo(reason)) {
    priority = "SCHED_FIFO " + std::to_string(kReaderPriority);
    return true;
  }
  priority = "normal (realtime=" + std::string(mode == Realtime::kOn ? "on" : "auto") + ": " + reason + ")";
  if (mode == Realtime::kOn) {
    error = "realtime=on: " + reason;
    return false;
  }
  return true;
}

}  // namespace dx::kit
