#include "vmocap/core/json_fields.h"

#include <cmath>

#include "vmocap/core/error.h"

namespace vmocap {
namespace fs = std::filesystem;
using nlohmann::json;

json ParseJson(const std::string& text, const fs::path& path) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(path.string(), "byte " + std::to_string(e.byte), "not valid JSON");
  }
}

const json& Field(const json& object,
                  const std::string& key,
                  const fs::path& path,
                  const std::string& where) {
  if (!object.is_object() || !object.contains(key)) {
    throw InputError(
        path.string(), where.empty() ? key : where + "." + key, "missing, expected a value");
  }
  return object.at(key);
}

double Number(const json& value, const fs::path& path, const std::string& where) {
  if (!value.is_number()) {
    throw InputError(path.string(), where, "expected a number, got " + value.dump());
  }
  const double v = value.get<double>();
  if (!std::isfinite(v)) throw InputError(path.string(), where, "expected a finite number");
  return v;
}

}  // namespace vmocap
