// The reader thread of a device plugin: its name (top -H, perf, the soak) and its scheduling.
//
// A sample's latency is mostly the time the reader waits to be scheduled after its bytes
// arrive; on a loaded machine that reaches milliseconds (docs/devices/threespace.md). So, as
// Monado asks for real-time priority on its driver threads and PipeWire on its audio threads,
// every reader asks for SCHED_FIFO at a low real-time priority. The reader sleeps in poll() and
// wakes once per burst, so it cannot starve the machine.
//
//   realtime=auto   (default) SCHED_FIFO where the system allows it (root, CAP_SYS_NICE, or an
//                   RLIMIT_RTPRIO of at least kReaderPriority), else normal priority
//   realtime=on     SCHED_FIFO or the device fails, saying why
//   realtime=off    normal priority
//
// What the thread got is answered by the kit's "priority" command ("SCHED_FIFO 10", or
// "normal (realtime=auto: ...reason)").
#ifndef DEIXIS_KIT_READER_THREAD_HPP
#define DEIXIS_KIT_READER_THREAD_HPP

#include <deixis/plugin.h>

#include <string>

#include "deixis/kit/config.hpp"

namespace dx::kit {

enum class Realtime { kOff, kAuto, kOn };

// Below the kernel's interrupt threads (50) and PipeWire's default (88): a driver yields to both.
inline constexpr int kReaderPriority = 10;

inline constexpr dx_config_key kRealtimeKey{
    sizeof(dx_config_key), "realtime", "auto|on|off", "auto",
    "reader thread scheduling: auto (real-time SCHED_FIFO where allowed), on (required), off"};

// Reads the "realtime" key (absent: auto). On a bad value: false, "realtime=x: expected ...".
bool parse_realtime(const Config& config, Realtime& out, std::string& error);

// At open, before the reader starts: for Realtime::kOn, whether the system grants SCHED_FIFO
// (tried on a short-lived thread), so a refusal fails the open as a configuration error that
// the host does not retry. Always true for auto and off.
bool check_realtime(Realtime mode, std::string& error);

// Called by the reader thread itself, first thing: names it (at most 15 characters) and applies
// `mode`. `priority` is set to what the thread got. Returns false only for Realtime::kOn when
// the system refuses, with `error` naming the reason and the fix.
bool prepare_reader_thread(const char* name, Realtime mode, std::string& priority, std::string& error);

}  // namespace dx::kit

#endif  // DEIXIS_KIT_READER_THREAD_HPP
