// Devices under faults, the long run (issue 13; docs/devices.md "Faults"):
//
//   device_fault_soak --driver threespace|glove5dt|slimevr [--seconds 600] [--units 5]
//                     [--rate 120] [--seed S] [--json]
//
// The real plugin through the PluginHost and the DeviceManager reads N emulated units at R Hz
// whose streams a seeded FaultInjector per unit damages (garbage, flipped bits, truncated
// packets, bursts, silence, unplug/replug). The soak runs in a child process, so a crash
// anywhere (plugin, host, emulator) is reported with its signal instead of ending the run
// silently. Prints a summary, or with --json one object (fault_soak.cpp). Exit 0: the stream
// continued, errors were counted, every outage recovered within 1 s; 1: a target missed or a
// crash; 2: bad usage.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <nlohmann/json.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "fault_soak.hpp"

namespace {

using dx::test::FaultSoakOptions;

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "device_fault_soak: %s\nusage: device_fault_soak --driver threespace|glove5dt|slimevr [--seconds S] "
               "[--units N] [--rate HZ] [--seed S] [--json]\n",
               why.c_str());
  std::exit(2);
}

double number(const char* flag, const char* text, double low, double high) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(v >= low && v <= high)) {
    usage(std::string(flag) + " " + text + ": expected a number in " + std::to_string(low) + ".." + std::to_string(high));
  }
  return v;
}

FaultSoakOptions parse(int argc, char** argv, bool& json) {
  FaultSoakOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--json") {
      json = true;
      continue;
    }
    if (flag.rfind("--", 0) != 0) usage("unknown argument " + flag);
    if (i + 1 >= argc) usage(flag + " needs a value");
    const char* value = argv[++i];
    if (flag == "--driver") {
      o.driver = value;
    } else if (flag == "--seconds") {
      o.seconds = number("--seconds", value, 1, 86400);
    } else if (flag == "--units") {
      o.units = static_cast<int>(number("--units", value, 1, 15));
    } else if (flag == "--rate") {
      o.rate_hz = number("--rate", value, 1, 1000);
    } else if (flag == "--seed") {
      o.seed = static_cast<uint64_t>(number("--seed", value, 0, 1e15));
    } else {
      usage("unknown flag " + flag);
    }
  }
  if (o.driver != "threespace" && o.driver != "glove5dt" && o.driver != "slimevr") {
    usage(o.driver.empty() ? "--driver is required" : "--driver " + o.driver + ": expected threespace, glove5dt or slimevr");
  }
  return o;
}

void print_summary(const dx::test::FaultSoakReport& r) {
  const auto j = nlohmann::json::parse(r.json());
  std::printf("%s: %d units at %.0f Hz for %.0f s, seed %llu\n", r.options.driver.c_str(), r.options.units,
              r.options.rate_hz, r.wall_s, static_cast<unsigned long long>(r.options.seed));
  std::printf("  injected: %s\n", j["injected"].dump().c_str());
  for (size_t u = 0; u < r.units.size(); ++u) {
    std::printf("  unit %zu: %llu samples of %llu intact packets sent\n", u,
                static_cast<unsigned long long>(r.units[u].samples), static_cast<unsigned long long>(r.units[u].intact_sent));
  }
  std::printf("  probe: %s; final status %s\n", j["probe"].dump().c_str(), r.final_status.c_str());
  std::printf("  longest gap while the hardware was up: %.3f s\n", r.max_gap_s());
  std::printf("  outages %llu, recovered %zu, interrupted %llu, unrecovered %llu; recovery %s\n",
              static_cast<unsigned long long>(r.outages()), r.recoveries().size(),
              static_cast<unsigned long long>(j["interrupted"].get<uint64_t>()),
              static_cast<unsigned long long>(r.unrecovered()), j["recovery_s"].dump().c_str());
}

// The targets of issue 13: every unit kept streaming (no second without a sample while its
// hardware was up), errors counted, recovery under 1 s.
bool met(const dx::test::FaultSoakReport& r) {
  bool ok = r.probe.errors > 0 && r.unrecovered() == 0 && r.max_gap_s() < 1.0;
  for (const auto& u : r.units) ok = ok && u.samples > 0;
  for (double s : r.recoveries()) ok = ok && s < 1.0;
  return ok;
}

int soak(const FaultSoakOptions& o, bool json) {
  const auto report = dx::test::run_fault_soak(o);
  if (!report) {
    std::fprintf(stderr, "device_fault_soak: %s\n", report.error().message.c_str());
    return 1;
  }
  if (json) {
    std::printf("%s\n", report->json().c_str());
  } else {
    print_summary(*report);
  }
  std::fflush(stdout);
  return met(*report) ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  const FaultSoakOptions o = parse(argc, argv, json);
  spdlog::set_default_logger(spdlog::stderr_color_mt("device_fault_soak"));  // stdout carries only the report
  const pid_t child = ::fork();
  if (child < 0) return 1;
  if (child == 0) _exit(soak(o, json));
  int status = 0;
  ::waitpid(child, &status, 0);
  if (WIFSIGNALED(status)) {
    std::fprintf(stderr, "device_fault_soak: the soak crashed: signal %d (%s)\n", WTERMSIG(status), strsignal(WTERMSIG(status)));
    return 1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}
