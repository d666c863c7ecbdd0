// The table of fuzz targets and the scratch files of the entries that need a path.
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "fuzz_entries.hpp"

namespace dx::fuzz {

std::span<const Target> targets() {
  static const Target kTargets[] = {
      {"gltf", &gltf},
      {"bvh", &bvh},
      {"scenario", &scenario},
      {"vest", &vest},
      {"orientation_csv", &orientation_csv},
      {"dxrec", &dxrec},
      {"gesture_db", &gesture_db},
#ifdef DEIXIS_FUZZ_DEVICE_CODECS
      {"threespace", &threespace},
      {"slimevr", &slimevr},
      {"glove5dt", &glove5dt},
      {"wiimote", &wiimote},
#endif
  };
  return kTargets;
}

const Target* find_target(std::string_view name) {
  for (const auto& target : targets())
    if (name == target.name) return &target;
  return nullptr;
}

namespace {

// A folder of this process under $TMPDIR (tools/fuzz.sh points it into its work folder, so
// what a crashed run leaves stays there), removed at exit.
class ScratchFolder {
 public:
  ScratchFolder() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/deixis-fuzz-XXXXXX";
    if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a scratch folder from " + pattern);
    path_ = pattern;
  }
  ~ScratchFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace

std::string write_scratch_file(std::string_view file_name, std::span<const uint8_t> data) {
  static const ScratchFolder folder;
  const std::string path = (folder.path() / file_name).string();
  for (const char* companion : {"-wal", "-shm", "-journal"}) ::unlink((path + companion).c_str());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
  if (!out.flush()) throw std::runtime_error("cannot write the scratch file " + path);
  return path;
}

}  // namespace dx::fuzz
