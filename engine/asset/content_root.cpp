#include "deixis/asset/content_root.hpp"

#include <filesystem>
#include <system_error>

namespace dx {
namespace fs = std::filesystem;

namespace {

fs::path canonical_folder_of(const std::string& file_path) {
  std::error_code error;
  const fs::path folder = fs::absolute(file_path, error).parent_path();
  const fs::path canonical = fs::weakly_canonical(folder, error);
  return error ? folder.lexically_normal() : canonical;
}

bool is_inside(const fs::path& path, const fs::path& folder) {
  const std::string p = path.string(), f = folder.string();
  if (f == "/") return true;
  return p.size() > f.size() && p.compare(0, f.size(), f) == 0 && p[f.size()] == '/';
}

}  // namespace

std::string content_root_of(const std::string& file_path) {
  const fs::path own = canonical_folder_of(file_path);
  std::error_code error;
  for (fs::path folder = own; !folder.empty(); folder = folder.parent_path()) {
    if (fs::is_regular_file(folder / kContentRootMarker, error)) return folder.string();
    if (folder == folder.root_path()) break;
  }
  return own.string();
}

std::string shipped_content_root() {
  std::error_code error;
  const fs::path canonical = fs::weakly_canonical(DEIXIS_SHIPPED_CONTENT_DIR, error);
  return error ? std::string(DEIXIS_SHIPPED_CONTENT_DIR) : canonical.string();
}

ContentFolders ContentFolders::of(const std::string& file_path) {
  return ContentFolders{file_path, canonical_folder_of(file_path).string(), content_root_of(file_path),
                        shipped_content_root()};
}

Status ContentFolders::check(const std::string& field, const std::string& path) const {
  if (path.empty()) return {};
  std::error_code error;
  // operator/ keeps an absolute `path` as it is: it passes when it lies inside too.
  const fs::path resolved = fs::weakly_canonical(fs::path(file_folder) / path, error);
  if (error || (!is_inside(resolved, root) && !is_inside(resolved, shipped))) {
    return make_error("{}: {}: '{}' leaves the content folder {} (a {} file marks a larger one)", file, field, path,
                      root, kContentRootMarker);
  }
  return {};
}

Status check_content_path(const std::string& file_path, const std::string& field, const std::string& path) {
  return ContentFolders::of(file_path).check(field, path);
}

}  // namespace dx
