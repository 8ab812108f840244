// Validated access to JSON input (nlohmann::json): each helper throws InputError naming the file,
// the field's path ("keyframes[2].joints.neck[0]") and what was expected. Shared by every JSON
// reader.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace vmocap {

// Returns `text` parsed as JSON; throws InputError naming `path` and the parser's byte position.
nlohmann::json ParseJson(const std::string& text, const std::filesystem::path& path);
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

}  // namespace vmocap
