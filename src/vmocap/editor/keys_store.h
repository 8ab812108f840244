// keys.json on disk for the editor: validated saves written atomically keeping the previous file as
// keys.json.bak, and an autosave side file (keys.json.autosave) for unsaved work. One mutex
// serialises every write, so concurrent saves from several requests cannot interleave or corrupt
// keys.json.
#pragma once

#include <filesystem>
#include <mutex>
#include <optional>
#include <string>

#include "vmocap/core/motion_files.h"

namespace vmocap::editor {

// The keys file of one editing session.
class KeysStore {
 public:
  // `keys_path`: keys.json (need not exist yet); `video_path`: the edited video (its name goes into
  // the file's "video" field); `num_frames`: the video's length (keyframes must lie in
  // 0..num_frames-1). Throws InputError when keys.json exists but is invalid or keys frames beyond
  // the video.
  KeysStore(std::filesystem::path keys_path,
            const std::filesystem::path& video_path,
            int num_frames);

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path backup_path() const { return path_.string() + ".bak"; }
  std::filesystem::path autosave_path() const { return path_.string() + ".autosave"; }

  // Returns the keys as last saved (or read at start-up); nullopt when keys.json does not exist
  // yet.
  std::optional<KeysFile> Saved() const;
  // Returns the autosaved work when it is newer than keys.json (unsaved changes of an earlier
  // session).
  std::optional<KeysFile> Autosaved() const;

  // Returns the keys in JSON `text` (a request body, named `source` in errors), validated like
  // keys.json plus the video's frame range; `allow_no_keyframes` for work in progress. Throws
  // InputError.
  KeysFile Parse(const std::string& text, const std::string& source, bool allow_no_keyframes) const;

  // Writes `keys` (at least one keyframe) to keys.json atomically, copies the previous keys.json to
  // keys.json.bak first, and removes the autosave file.
  void Save(KeysFile keys);
  // Writes `keys` (possibly without keyframes) to keys.json.autosave atomically.
  void Autosave(KeysFile keys);
  // Removes keys.json.autosave (the user discarded the unsaved work).
  void DiscardAutosave();

 private:
  // Sets the "video" field to the video's path relative to keys.json's folder.
  void Stamp(KeysFile* keys) const;

  std::filesystem::path path_;
  std::string video_field_;
  int num_frames_;
  mutable std::mutex mutex_;
  std::optional<KeysFile> saved_;
};

}  // namespace vmocap::editor
