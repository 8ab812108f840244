// keys.json on disk for the editor (keys_store.h): validated atomic saves, backup and autosave.
#include "vmocap/editor/keys_store.h"

#include <system_error>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"

namespace vmocap::editor {
namespace fs = std::filesystem;

KeysStore::KeysStore(fs::path keys_path, const fs::path& video_path, int num_frames)
    : path_(std::move(keys_path)), num_frames_(num_frames) {
  CheckNotSameFile(video_path, path_);
  ResolveOutputPath(path_, "--keys");  // never a folder, device or FIFO: saves replace it
  const fs::path keys_folder = fs::absolute(path_).parent_path();
  video_field_ = fs::absolute(video_path).lexically_proximate(keys_folder).generic_string();
  std::error_code ec;
  if (fs::exists(path_, ec)) {
    KeysFile keys = ReadKeysFile(path_);
    CheckKeyframesInVideo(keys, num_frames_, path_);
    saved_ = std::move(keys);
  }
}

std::optional<KeysFile> KeysStore::Saved() const {
  std::lock_guard lock(mutex_);
  return saved_;
}

std::optional<KeysFile> KeysStore::Autosaved() const {
  std::lock_guard lock(mutex_);
  std::error_code ec;
  const fs::path autosave = autosave_path();
  if (!fs::exists(autosave, ec)) return std::nullopt;
  if (fs::exists(path_, ec) && fs::last_write_time(autosave, ec) < fs::last_write_time(path_, ec)) {
    return std::nullopt;  // saved after the autosave: nothing was lost
  }
  try {
    return Parse(ReadTextFile(autosave, kMaxKeysFileBytes),
                 autosave.string(),
                 /*allow_no_keyframes=*/true);
  } catch (const InputError&) {
    return std::nullopt;  // a damaged side file must not stop the editor; keys.json is intact
  }
}

KeysFile KeysStore::Parse(const std::string& text,
                          const std::string& source,
                          bool allow_no_keyframes) const {
  KeysFile keys = KeysFromJson(text, source, allow_no_keyframes);
  CheckKeyframesInVideo(keys, num_frames_, source);
  return keys;
}

void KeysStore::Stamp(KeysFile* keys) const { keys->video = video_field_; }

void KeysStore::Save(KeysFile keys) {
  VMOCAP_CHECK(!keys.keyframes.empty()) << "keys.json needs at least one keyframe";
  Stamp(&keys);
  const std::string text = KeysToJson(keys);
  std::lock_guard lock(mutex_);
  std::error_code ec;
  if (fs::exists(path_, ec)) WriteFileAtomically(backup_path(), ReadTextFile(path_));
  WriteFileAtomically(path_, text);
  fs::remove(autosave_path(), ec);
  saved_ = std::move(keys);
}

void KeysStore::Autosave(KeysFile keys) {
  Stamp(&keys);
  const std::string text = KeysToJson(keys);
  std::lock_guard lock(mutex_);
  WriteFileAtomically(autosave_path(), text);
}

void KeysStore::DiscardAutosave() {
  std::lock_guard lock(mutex_);
  std::error_code ec;
  fs::remove(autosave_path(), ec);
}

}  // namespace vmocap::editor
