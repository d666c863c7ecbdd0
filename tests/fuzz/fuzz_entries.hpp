#pragma once
// One entry point per parser of outside bytes (issue 13). The libFuzzer targets (fuzz_main.cpp,
// built with -DDEIXIS_FUZZ=ON) call them with the fuzzer's bytes; fuzz_tests (every build)
// replays the seed corpus and every saved crash in tests/fuzz/regressions/<target>/ through
// the same functions. An entry reads everything the input holds, the way the application would.
#include <algorithm>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace dx::fuzz {

struct Outcome {
  bool accepted = false;  // the parser took the input (a valid file, at least one packet)
  std::string error;      // otherwise why not: the parser's message (one line)
};

using Entry = Outcome (*)(std::span<const uint8_t> data);

struct Target {
  const char* name;  // the libFuzzer executable is fuzz_<name>
  Entry entry;
};

// Every target of this build (the device codecs only when the plugins are built).
std::span<const Target> targets();
const Target* find_target(std::string_view name);

// Writes `data` to `file_name` in a private temporary folder of this process (made once) and
// returns its path. An SQLite file's companions beside it (-wal, -shm, -journal), which a
// previous input may have left, are removed first.
std::string write_scratch_file(std::string_view file_name, std::span<const uint8_t> data);

// Length-prefixed records for datagram and report codecs: each record is one byte n, then n
// bytes (a truncated last record keeps what there is). Seeds are written the same way.
template <class Visit>
void for_each_record(std::span<const uint8_t> data, Visit&& visit) {
  size_t at = 0;
  while (at < data.size()) {
    const size_t length = data[at++];
    const size_t take = std::min(length, data.size() - at);
    visit(data.subspan(at, take));
    at += take;
  }
}

// Entry points, by parser.
Outcome gltf(std::span<const uint8_t> data);             // .glb or .gltf (with data: URIs)
Outcome bvh(std::span<const uint8_t> data);
Outcome scenario(std::span<const uint8_t> data);
Outcome vest(std::span<const uint8_t> data);
Outcome orientation_csv(std::span<const uint8_t> data);  // first byte: options (rate, t column)
Outcome dxrec(std::span<const uint8_t> data);            // a recording file
Outcome gesture_db(std::span<const uint8_t> data);       // a gesture database file
Outcome threespace(std::span<const uint8_t> data);       // first byte: header flags; a byte stream
Outcome slimevr(std::span<const uint8_t> data);          // records: datagrams
Outcome glove5dt(std::span<const uint8_t> data);         // first byte: which codec
Outcome wiimote(std::span<const uint8_t> data);          // records: input reports

}  // namespace dx::fuzz
