#pragma once
// The seed corpus: valid inputs of every fuzz target, made by the project's own writers and
// encoders (the emulators' and tests' way of producing device bytes) and read from content/.
// tools/fuzz.sh writes them with fuzz_seeds before a run; fuzz_tests checks each one is accepted.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace dx::fuzz {

struct Seed {
  std::string name;
  std::vector<uint8_t> bytes;
};

// `scratch` is a folder for the files the writers make (it is created when missing).
std::vector<Seed> make_seeds(std::string_view target, const std::filesystem::path& scratch);

// Helpers shared by the seed makers.
std::vector<uint8_t> read_bytes(const std::filesystem::path& path);
std::vector<uint8_t> text_bytes(std::string_view text);
// Appends one length-prefixed record (fuzz_entries.hpp for_each_record); at most 255 bytes.
void append_record(std::vector<uint8_t>& out, const std::vector<uint8_t>& record);
std::vector<Seed> device_seeds(std::string_view target, const std::filesystem::path& scratch);

}  // namespace dx::fuzz
