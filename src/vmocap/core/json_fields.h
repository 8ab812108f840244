// Validated access to JSON input (nlohmann::json): each helper throws InputError naming the file,
// the field's path ("keyframes[2].joints.neck[0]") and what was expected. Shared by every JSON
// reader. Bounds (docs/FORMATS.md): nesting depth, and messages quote a short excerpt only.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace vmocap {

// Deepest nesting of arrays and objects a JSON input may have (the contract's files need 5).
inline constexpr int kMaxJsonDepth = 64;
// Longest excerpt of a bad value that an error message quotes, characters.
inline constexpr std::size_t kMaxExcerptChars = 48;

// Returns `text` parsed as JSON; throws InputError naming `path` and the byte position when it is
// not JSON, nests deeper than kMaxJsonDepth, or holds a number out of the double range.
nlohmann::json ParseJson(const std::string& text, const std::filesystem::path& path);
// Returns `value` as JSON text of at most about kMaxExcerptChars characters ("..." where cut).
std::string Excerpt(const nlohmann::json& value);
// Returns `text` (a name read from input) whole when short, else its first kMaxExcerptChars bytes
// (cut at a UTF-8 boundary) and "...".
std::string ShortText(const std::string& text);
// Returns object[key]; throws InputError ("where.key: missing") when absent or `object` is no
// object.
const nlohmann::json& Field(const nlohmann::json& object,
                            const std::string& key,
                            const std::filesystem::path& path,
                            const std::string& where);
// Returns `value` as a finite number; throws InputError naming `where` otherwise.
double Number(const nlohmann::json& value,
              const std::filesystem::path& path,
              const std::string& where);
// Returns `value` as a JSON integer in [min, max]; throws InputError naming `where` and the range
// otherwise (never wraps: 4294967316 is out of range, not 20).
std::int64_t Integer(const nlohmann::json& value,
                     std::int64_t min,
                     std::int64_t max,
                     const std::filesystem::path& path,
                     const std::string& where);

}  // namespace vmocap
