#pragma once
// Where the files a content file names may lie. A scenario shared by someone else must not make
// the tool read /etc/passwd or ~/.ssh as a "model": every path inside a scenario
// stays, after links are resolved, inside its content folder, as glTF URIs stay inside the
// asset's folder.
//
// The content folder is the nearest folder at or above the scenario's own folder that holds the
// marker file `deixis-content.txt` (content/ ships one, so content/scenarios/default.json may
// name ../characters/trainer.glb); without a marker it is the scenario's own folder. Deixis's
// own content folder (the characters and props it ships) is always allowed too, so a room made
// anywhere may use the trainer.
#include <string>

#include "deixis/core/error.hpp"

namespace dx {

constexpr const char* kContentRootMarker = "deixis-content.txt";

// The content folder of a file at `file_path` (canonical, links resolved).
std::string content_root_of(const std::string& file_path);
// Deixis's own content folder (canonical), which every content file may name files in.
std::string shipped_content_root();

// The folders a content file's paths are checked against, found once per file (a walk up the
// folder tree and two canonicalisations) for all the paths it names.
struct ContentFolders {
  std::string file;         // the content file, as named in errors
  std::string file_folder;  // its folder, canonical: relative paths start here
  std::string root;         // content_root_of(file)
  std::string shipped;      // shipped_content_root()

  static ContentFolders of(const std::string& file_path);
  // check_content_path for one path of this file.
  Status check(const std::string& field, const std::string& path) const;
};

// Checks `path` as written in the file at `file_path` (at JSON path `field`): relative to the
// file's folder (or absolute), it lies inside the content folder or Deixis's own once resolved. The error names the file, the field and the folder.
Status check_content_path(const std::string& file_path, const std::string& field, const std::string& path);

}  // namespace dx
