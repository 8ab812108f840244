// Image sequences as video input: listing a folder or a printf-style pattern (image_sequence.h).
#include "vmocap/video/image_sequence.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <map>
#include <system_error>

#include "vmocap/core/error.h"

namespace vmocap {
namespace fs = std::filesystem;
namespace {

// Longest run of digits read as a frame number (keeps it within int).
constexpr size_t kMaxDigits = 9;

// A printf-style file name: PREFIX %d or %0Nd SUFFIX.
struct NamePattern {
  std::string prefix, suffix;
  int width = 0;  // %0Nd: N, %d: 0
};

// Returns the pattern in `name`, nullopt when it has no conversion; throws InputError (naming
// `path`) for a conversion other than %d / %0Nd or more than one.
std::optional<NamePattern> ParsePattern(const std::string& name, const fs::path& path) {
  std::optional<NamePattern> pattern;
  std::string literal;
  for (size_t i = 0; i < name.size(); ++i) {
    if (name[i] != '%') {
      literal += name[i];
      continue;
    }
    if (i + 1 < name.size() && name[i + 1] == '%') {
      literal += '%';
      ++i;
      continue;
    }
    size_t j = i + 1;
    while (j < name.size() && std::isdigit(static_cast<unsigned char>(name[j]))) ++j;
    const std::string width = name.substr(i + 1, j - i - 1);
    const bool valid =
        j < name.size() && name[j] == 'd' &&
        (width.empty() || (width[0] == '0' && width.size() >= 2 && width.size() <= 3));
    if (!valid || pattern) {
      throw InputError(
          path.string(), "", "expected one %d or %0Nd (e.g. %04d) in the image name pattern");
    }
    pattern = NamePattern{literal, "", width.empty() ? 0 : std::stoi(width)};
    literal.clear();
    i = j;
  }
  if (pattern) pattern->suffix = literal;
  return pattern;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool IsImageName(const fs::path& name) {
  const std::string ext = Lower(name.extension().string());
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

bool AllDigits(const std::string& s) {
  return !s.empty() && s.size() <= kMaxDigits && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c));
  });
}

// The regular files in `folder` (sorted by name, for deterministic messages).
std::vector<fs::path> FilesIn(const fs::path& folder, const fs::path& shown) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw InputError(shown.string(), "", "no such folder of images");
  }
  std::vector<fs::path> files;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->is_regular_file(ec)) files.push_back(it->path());
  }
  if (ec) throw InputError(shown.string(), "", "cannot be listed: " + ec.message());
  std::sort(files.begin(), files.end());
  return files;
}

// Orders `numbered` (number -> file) into a sequence; throws InputError naming `path` at a gap.
ImageSequence Consecutive(const std::map<int, fs::path>& numbered, const fs::path& path) {
  if (numbered.empty()) {
    throw InputError(path.string(), "", "holds no images (expected numbered .png or .jpg files)");
  }
  ImageSequence sequence;
  sequence.first_number = numbered.begin()->first;
  int expected = sequence.first_number;
  for (const auto& [number, file] : numbered) {
    if (number != expected) {
      throw InputError(path.string(),
                       "",
                       "no image numbered " + std::to_string(expected) + " (between " +
                           sequence.files.back().filename().string() + " and " +
                           file.filename().string() +
                           "): the numbers must run without a gap, one image per frame");
    }
    sequence.files.push_back(file);
    ++expected;
  }
  return sequence;
}

void AddNumbered(int number,
                 const fs::path& file,
                 const fs::path& path,
                 std::map<int, fs::path>* numbered) {
  const auto [it, added] = numbered->emplace(number, file);
  if (!added) {
    throw InputError(path.string(),
                     file.filename().string(),
                     "has the number of " + it->second.filename().string() + " (" +
                         std::to_string(number) + "): expected one image per number");
  }
}

ImageSequence ListPattern(const fs::path& path, const NamePattern& pattern) {
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::map<int, fs::path> numbered;
  for (const fs::path& file : FilesIn(folder, path)) {
    const std::string name = file.filename().string();
    if (name.size() <= pattern.prefix.size() + pattern.suffix.size() ||
        !name.starts_with(pattern.prefix) || !name.ends_with(pattern.suffix)) {
      continue;
    }
    const std::string digits = name.substr(
        pattern.prefix.size(), name.size() - pattern.prefix.size() - pattern.suffix.size());
    if (!AllDigits(digits)) continue;
    const int number = std::stoi(digits);
    char printed[32];
    std::snprintf(printed, sizeof printed, "%0*d", pattern.width, number);
    if (digits != printed) continue;  // e.g. 7.png for %04d
    AddNumbered(number, file, path, &numbered);
  }
  return Consecutive(numbered, path);
}

ImageSequence ListFolder(const fs::path& path) {
  std::map<int, fs::path> numbered;
  std::optional<std::pair<std::string, std::string>> affixes;  // prefix, suffix of the first
  fs::path first;
  for (const fs::path& file : FilesIn(path, path)) {
    if (!IsImageName(file.filename())) continue;
    const std::string name = file.filename().string();
    const std::string stem = file.stem().string();
    // The number is the last run of digits of the name without its extension.
    size_t end = stem.size();
    while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
    size_t begin = end;
    while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
    const std::string digits = stem.substr(begin, end - begin);
    if (!AllDigits(digits)) {
      throw InputError(path.string(),
                       name,
                       digits.empty() ? "has no number: expected numbered images only"
                                      : "has a number of more than 9 digits");
    }
    const std::pair<std::string, std::string> these{stem.substr(0, begin), name.substr(end)};
    if (!affixes) {
      affixes = these;
      first = file;
    } else if (these != *affixes) {
      throw InputError(path.string(),
                       name,
                       "is not named like " + first.filename().string() +
                           " (expected one sequence: the same name around the number)");
    }
    AddNumbered(std::stoi(digits), file, path, &numbered);
  }
  return Consecutive(numbered, path);
}

}  // namespace

bool IsImageSequence(const fs::path& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (fs::is_directory(status)) return true;
  if (fs::exists(status)) return false;
  const std::string name = path.filename().string();
  for (size_t i = 0; i + 1 < name.size(); ++i) {
    if (name[i] != '%') continue;
    size_t j = i + 1;
    while (j < name.size() && std::isdigit(static_cast<unsigned char>(name[j]))) ++j;
    if (j < name.size() && name[j] == 'd') return true;
  }
  return false;
}

ImageSequence ListImageSequence(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return ListFolder(path);
  const std::optional<NamePattern> pattern = ParsePattern(path.filename().string(), path);
  if (!pattern) throw InputError(path.string(), "", "is not a folder or an image name pattern");
  return ListPattern(path, *pattern);
}

}  // namespace vmocap
