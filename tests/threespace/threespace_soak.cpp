// Soak and latency of the threespace plugin: N 3-Space units at R Hz on pseudo-terminals for S
// seconds, the emulators in a child process so that this process's CPU time is the plugin's
// reader threads plus the host's reads, nothing else.
//
//   threespace_soak [--seconds 600] [--units 5] [--rate 120] [--mode bus|ports] [--plugin FILE]
//                   [--realtime auto|on|off]
//
// bus: one dongle with logical ids 0..N-1 (0xF8 framing); ports: one wired unit per pty.
// Prints one JSON object: samples sent and received per unit, lost, measured rate, CPU % of one
// core (the whole host process, and split per thread: the plugin's reader threads, which are the
// driver, and the host's read loop; the emulators' own CPU separately, from the child), wake-ups
// per second per thread, and latency (a packet's last byte written -> the sample returned by
// read) median, p99, max, split into its two hops: written -> the reader's read() returned (the
// kernel's pty and the reader's wake-up), and that -> the host's read returned (the queue hand-off).
// --realtime is passed to the plugin (its reader thread) and, unless off, also puts the
// emulators (SCHED_FIFO 20: hardware is not preempted between stamping a packet and sending it)
// and the host's read loop (SCHED_FIFO 10, an input thread) on real-time priority where allowed;
// "realtime" in the JSON says what each got.
#include <sched.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <dirent.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>
#include <chrono>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "deixis/plugin/plugin_host.hpp"
#include "emulator.hpp"

namespace {

using dx::test::ThreeSpaceEmulator;

struct Args {
  double seconds = 10;
  int units = 5;
  double rate = 120;
  bool bus = true;
  std::string plugin = std::string(DEIXIS_PLUGIN_DIR) + "/threespace.so";
  std::string realtime = "auto";
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--seconds") a.seconds = std::stod(argv[i + 1]);
    if (key == "--units") a.units = std::stoi(argv[i + 1]);
    if (key == "--rate") a.rate = std::stod(argv[i + 1]);
    if (key == "--mode") a.bus = std::string(argv[i + 1]) != "ports";
    if (key == "--plugin") a.plugin = argv[i + 1];
    if (key == "--realtime") a.realtime = argv[i + 1];
  }
  return a;
}

// SCHED_FIFO for the calling thread (and the threads it creates after) unless --realtime off;
// what it got, for the JSON.
std::string request_realtime(const Args& a, int priority) {
  if (a.realtime == "off") return "normal (realtime=off)";
  sched_param param{};
  param.sched_priority = priority;
  if (::sched_setscheduler(0, SCHED_FIFO, &param) == 0) return "SCHED_FIFO " + std::to_string(priority);
  return std::string("normal (SCHED_FIFO refused: ") + std::strerror(errno) + ")";
}

std::string link(int i) { return "/tmp/deixis_threespace_soak_" + std::to_string(::getpid()) + "_" + std::to_string(i); }

// Child: the emulators. Streams until a byte arrives on `control`, then goes silent and writes
// the valid packets sent per unit to `report`.
[[noreturn]] void run_emulators(const Args& a, const std::vector<std::string>& links, int control, int report) {
  const std::string emulator_priority = request_realtime(a, 20);  // before the emulators' threads
  std::vector<std::unique_ptr<ThreeSpaceEmulator>> emulators;
  if (a.bus) {
    std::vector<uint8_t> ids;
    for (int i = 0; i < a.units; ++i) ids.push_back(static_cast<uint8_t>(i));
    emulators.push_back(std::make_unique<ThreeSpaceEmulator>(ThreeSpaceEmulator::Options{links[0], ids}));
  } else {
    for (const std::string& l : links) emulators.push_back(std::make_unique<ThreeSpaceEmulator>(ThreeSpaceEmulator::Options{l}));
  }
  char byte = 0;
  while (::read(control, &byte, 1) < 0) {
  }
  for (auto& e : emulators) e->set_silent(true);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // a tick in progress finishes
  std::string text;
  for (auto& e : emulators) {
    const size_t n = a.bus ? static_cast<size_t>(a.units) : 1;
    for (size_t u = 0; u < n; ++u) text += std::to_string(e->sent(u)) + " ";
  }
  text += emulator_priority + "\n";
  (void)!::write(report, text.data(), text.size());
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the parent drains before hang-up
  _exit(0);
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// One thread's CPU time (ns, from schedstat: exact, not in clock ticks) and its context
// switches (voluntary ones are its wake-ups), read from /proc/self/task/TID.
struct ThreadUsage {
  std::string name;
  uint64_t cpu_ns = 0;
  uint64_t wakeups = 0;
};

std::map<int, ThreadUsage> thread_usage() {
  std::map<int, ThreadUsage> out;
  DIR* dir = ::opendir("/proc/self/task");
  if (dir == nullptr) return out;
  while (const dirent* e = ::readdir(dir)) {
    const int tid = std::atoi(e->d_name);
    if (tid <= 0) continue;
    const std::string base = std::string("/proc/self/task/") + e->d_name;
    ThreadUsage u;
    std::getline(std::ifstream(base + "/comm"), u.name);
    std::ifstream(base + "/schedstat") >> u.cpu_ns;
    std::ifstream status(base + "/status");
    for (std::string line; std::getline(status, line);) {
      if (line.rfind("voluntary_ctxt_switches:", 0) == 0) u.wakeups = std::stoull(line.substr(24));
    }
    out[tid] = u;
  }
  ::closedir(dir);
  return out;
}

// Per thread name: CPU % of one core and wake-ups per second between two snapshots. Threads
// that exist only in `after` count from zero.
std::string thread_json(const std::map<int, ThreadUsage>& before, const std::map<int, ThreadUsage>& after, double wall,
                        int main_tid, double& driver_percent) {
  std::map<std::string, std::pair<double, double>> by_name;  // name -> (cpu ns, wake-ups)
  for (const auto& [tid, a] : after) {
    const auto b = before.find(tid);
    const ThreadUsage zero;
    const ThreadUsage& from = b != before.end() ? b->second : zero;
    const std::string name = tid == main_tid ? std::string("host read loop") : a.name;
    by_name[name].first += double(a.cpu_ns - from.cpu_ns);
    by_name[name].second += double(a.wakeups - from.wakeups);
  }
  driver_percent = 0;
  std::ostringstream out;
  out << "{";
  bool first = true;
  for (const auto& [name, usage] : by_name) {
    const double percent = 100.0 * usage.first * 1e-9 / wall;
    if (name != "host read loop") driver_percent += percent;
    char text[200];
    std::snprintf(text, sizeof text, "%s\"%s\": {\"cpu_percent\": %.3f, \"wakeups_per_s\": %.1f}", first ? "" : ", ",
                  name.c_str(), percent, usage.second / wall);
    out << text;
    first = false;
  }
  out << "}";
  return out.str();
}

double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(p * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

std::string distribution_json(std::vector<double>& v) {
  const double p50 = percentile(v, 0.5), p99 = percentile(v, 0.99);
  const double max = v.empty() ? 0 : *std::max_element(v.begin(), v.end());
  char text[160];
  std::snprintf(text, sizeof text, "{\"samples\": %zu, \"median\": %.1f, \"p99\": %.1f, \"max\": %.1f}", v.size(), p50, p99,
                max);
  return text;
}

struct Totals {
  std::vector<uint64_t> received;
  std::vector<uint64_t> first_ns, last_ns;
  std::vector<double> latency_us;
  std::vector<double> to_reader_us;  // written -> the reader's read() returned (the sample's host timestamp)
  std::vector<double> to_host_us;    // that -> the host's read returned
  uint64_t errors = 0;
};

// Reads every device until `until`, recording per channel counts, arrival times and latency.
void read_until(std::vector<dx::Device>& devices, int units_per_device, std::chrono::steady_clock::time_point until,
                Totals& t, bool record_latency) {
  std::vector<dx_sample> buffer(512);
  while (std::chrono::steady_clock::now() < until) {
    for (size_t d = 0; d < devices.size(); ++d) {
      const dx::ReadReport r = devices[d].read_batch(buffer, devices.size() == 1 ? 100 : 2);
      const uint64_t now_us_full = ThreeSpaceEmulator::monotonic_us();
      const uint32_t now_us = static_cast<uint32_t>(now_us_full);
      for (uint32_t i = 0; i < r.count; ++i) {
        const size_t unit = d * static_cast<size_t>(units_per_device) + buffer[i].channel;
        if (t.received[unit]++ == 0) t.first_ns[unit] = buffer[i].timestamp_ns;
        t.last_ns[unit] = buffer[i].timestamp_ns;
        if (record_latency) {
          const uint32_t written_us = uint32_t(buffer[i].device_time_ns / 1000);
          const uint32_t read_us = uint32_t(buffer[i].timestamp_ns / 1000);
          t.latency_us.push_back(double(uint32_t(now_us - written_us)));
          t.to_reader_us.push_back(double(int32_t(read_us - written_us)));
          t.to_host_us.push_back(double(now_us_full) - double(buffer[i].timestamp_ns) * 1e-3);
        }
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
  const auto started = std::chrono::steady_clock::now();
  std::vector<std::string> links;
  for (int i = 0; i < (a.bus ? 1 : a.units); ++i) links.push_back(link(i));
  int control[2], report[2];
  if (::pipe(control) != 0 || ::pipe(report) != 0) return 1;
  const pid_t child = ::fork();
  if (child == 0) run_emulators(a, links, control[0], report[1]);
  for (const std::string& l : links) {
    while (!std::filesystem::exists(l)) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }

  dx::PluginHostOptions options;
  options.use_environment = false;
  options.use_default_dir = false;
  dx::PluginHost host(options);
  const dx::PluginRecord& record = host.load(a.plugin);
  if (record.status != dx::PluginStatus::Ok) {
    std::fprintf(stderr, "threespace_soak: %s\n", record.reason.c_str());
    return 1;
  }
  std::vector<dx::Device> devices;
  std::string ids;
  for (int i = 0; i < a.units; ++i) ids += (i ? "," : "") + std::to_string(i);
  for (const std::string& l : links) {
    const std::string config =
        "port=" + l + " rate=" + std::to_string(a.rate) + (a.bus ? " ids=" + ids : "") + " realtime=" + a.realtime;
    auto device = host.open_device("threespace", config);
    if (!device) {
      std::fprintf(stderr, "threespace_soak: %s\n", device.error().message.c_str());
      return 1;
    }
    devices.push_back(std::move(*device));
  }
  const std::string host_priority = request_realtime(a, 10);
  const int per_device = a.bus ? a.units : 1;
  Totals warmup{std::vector<uint64_t>(a.units), std::vector<uint64_t>(a.units), std::vector<uint64_t>(a.units), {}, {}, {}, 0};
  read_until(devices, per_device, std::chrono::steady_clock::now() + std::chrono::seconds(1), warmup, false);

  // From here every sample counts; the emulators' counts include the warm-up, so add it back.
  Totals t{std::vector<uint64_t>(a.units), std::vector<uint64_t>(a.units), std::vector<uint64_t>(a.units), {}, {}, {}, 0};
  const size_t expected = static_cast<size_t>(a.seconds * a.rate * a.units * 1.1);
  t.latency_us.reserve(expected);
  t.to_reader_us.reserve(expected);
  t.to_host_us.reserve(expected);
  const std::map<int, ThreadUsage> threads0 = thread_usage();
  const double cpu0 = cpu_seconds();
  const auto wall0 = std::chrono::steady_clock::now();
  read_until(devices, per_device,
             wall0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(a.seconds)),
             t, true);
  const double cpu = cpu_seconds() - cpu0;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const std::map<int, ThreadUsage> threads1 = thread_usage();

  (void)!::write(control[1], "x", 1);
  char text[4096] = {};
  size_t got = 0;
  while (got == 0 || text[got - 1] != '\n') {
    const ssize_t n = ::read(report[0], text + got, sizeof text - 1 - got);
    if (n <= 0) break;
    got += static_cast<size_t>(n);
  }
  read_until(devices, per_device, std::chrono::steady_clock::now() + std::chrono::milliseconds(300), t, false);
  uint64_t errors = 0;
  for (dx::Device& d : devices) {
    const std::string stats = d.command("stats").reply;
    const size_t at = stats.find("errors=");
    if (at != std::string::npos) errors += std::stoull(stats.substr(at + 7));
  }
  ::waitpid(child, nullptr, 0);
  rusage emulator{};
  getrusage(RUSAGE_CHILDREN, &emulator);
  const double emulator_cpu = double(emulator.ru_utime.tv_sec + emulator.ru_stime.tv_sec) +
                              1e-6 * double(emulator.ru_utime.tv_usec + emulator.ru_stime.tv_usec);
  const double emulator_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  double driver_percent = 0;
  const std::string threads = thread_json(threads0, threads1, wall, static_cast<int>(::gettid()), driver_percent);

  std::printf("{\"mode\": \"%s\", \"units\": %d, \"rate_hz\": %.1f, \"seconds\": %.1f, \"units_detail\": [", a.bus ? "bus" : "ports",
              a.units, a.rate, wall);
  char* cursor = text;
  uint64_t lost_total = 0;
  for (int u = 0; u < a.units; ++u) {
    const uint64_t sent = std::strtoull(cursor, &cursor, 10);
    const uint64_t received = t.received[u] + warmup.received[u];
    const int64_t lost = int64_t(sent) - int64_t(received);
    lost_total += lost > 0 ? uint64_t(lost) : 0;
    const double span_s = double(t.last_ns[u] - t.first_ns[u]) * 1e-9;
    std::printf("%s{\"sent\": %llu, \"received\": %llu, \"lost\": %lld, \"measured_hz\": %.3f}", u ? ", " : "",
                (unsigned long long)sent, (unsigned long long)received, (long long)lost,
                span_s > 0 ? double(t.received[u] - 1) / span_s : 0.0);
  }
  std::printf("], \"lost\": %llu, \"errors\": %llu, \"cpu_percent_of_one_core\": %.3f, \"driver_cpu_percent\": %.3f, "
              "\"threads\": %s, \"emulator_cpu_percent\": %.3f, ",
              (unsigned long long)lost_total, (unsigned long long)errors, 100.0 * cpu / wall, driver_percent, threads.c_str(),
              100.0 * emulator_cpu / emulator_wall);
  const std::string emulator_priority = cursor + (*cursor == ' ' ? 1 : 0);
  std::printf("\"realtime\": {\"reader\": \"%s\", \"host\": \"%s\", \"emulator\": \"%s\"}, ",
              devices.front().command("priority").reply.c_str(), host_priority.c_str(),
              emulator_priority.substr(0, emulator_priority.find('\n')).c_str());
  std::printf("\"latency_us\": %s, \"written_to_reader_us\": %s, \"reader_to_host_us\": %s}\n",
              distribution_json(t.latency_us).c_str(), distribution_json(t.to_reader_us).c_str(),
              distribution_json(t.to_host_us).c_str());
  return 0;
}
