// Validated JSON access (json_fields.h): bounded parsing, short excerpts, checked numbers.
#include "vmocap/core/json_fields.h"

#include <cmath>
#include <limits>

#include "vmocap/core/error.h"

namespace vmocap {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Returns the byte offset where `text` first nests deeper than kMaxJsonDepth, or npos. A linear
// scan before parsing, so that nothing recursive (dump, messages) ever sees a deep value.
std::size_t TooDeepAt(const std::string& text) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) return i;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return std::string::npos;
}

// JSON text of a scalar, ASCII only (so that a cut never splits a UTF-8 sequence).
std::string AsciiDump(const json& value) {
  return value.dump(-1, ' ', /*ensure_ascii=*/true, json::error_handler_t::replace);
}

// Appends `value` to `out` until `out` holds more than `limit` characters; the budget bounds the
// recursion too. Returns false when it stopped early.
bool AppendExcerpt(const json& value, std::size_t limit, std::string* out) {
  if (out->size() > limit) return false;
  if (value.is_string()) {
    const std::string& s = value.get_ref<const std::string&>();
    const bool cut = s.size() > limit;
    out->append(AsciiDump(json(cut ? s.substr(0, limit) : s)));
    return !cut;
  }
  if (!value.is_structured()) {
    out->append(AsciiDump(value));
    return true;
  }
  out->push_back(value.is_array() ? '[' : '{');
  bool first = true;
  for (auto it = value.begin(); it != value.end(); ++it) {
    if (!first) out->push_back(',');
    first = false;
    if (value.is_object()) {
      out->append(AsciiDump(json(it.key().substr(0, limit))));
      out->push_back(':');
    }
    if (!AppendExcerpt(*it, limit, out)) return false;
  }
  out->push_back(value.is_array() ? ']' : '}');
  return true;
}

}  // namespace

json ParseJson(const std::string& text, const fs::path& path) {
  const std::size_t deep = TooDeepAt(text);
  if (deep != std::string::npos) {
    throw InputError(path.string(),
                     "byte " + std::to_string(deep + 1),
                     "nested deeper than " + std::to_string(kMaxJsonDepth) +
                         " arrays and objects (the limit; docs/FORMATS.md)");
  }
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(path.string(), "byte " + std::to_string(e.byte), "not valid JSON");
  } catch (const json::exception&) {
    // nlohmann reports a number beyond the double range (1e400) as out_of_range.
    throw InputError(path.string(), "", "holds a number beyond the range of a double (1.8e308)");
  }
}

std::string Excerpt(const json& value) {
  std::string out;
  const bool whole = AppendExcerpt(value, kMaxExcerptChars, &out);
  if (whole && out.size() <= kMaxExcerptChars) return out;
  out.resize(std::min(out.size(), kMaxExcerptChars));
  return out + "...";
}

std::string ShortText(const std::string& text) {
  if (text.size() <= kMaxExcerptChars) return text;
  std::size_t n = kMaxExcerptChars;
  while (n > 0 && (static_cast<unsigned char>(text[n]) & 0xC0) == 0x80) --n;
  return text.substr(0, n) + "...";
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
    throw InputError(path.string(), where, "expected a number, got " + Excerpt(value));
  }
  const double v = value.get<double>();
  if (!std::isfinite(v)) throw InputError(path.string(), where, "expected a finite number");
  return v;
}

std::int64_t Integer(const json& value,
                     std::int64_t min,
                     std::int64_t max,
                     const fs::path& path,
                     const std::string& where) {
  // Positive integers are stored unsigned: compare before any conversion, so nothing wraps.
  bool in_range = false;
  std::int64_t v = 0;
  if (value.is_number_unsigned()) {
    const std::uint64_t u = value.get<std::uint64_t>();
    in_range = u <= static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
    v = in_range ? static_cast<std::int64_t>(u) : 0;
  } else if (value.is_number_integer()) {
    v = value.get<std::int64_t>();
    in_range = true;
  }
  if (!in_range || v < min || v > max) {
    throw InputError(path.string(),
                     where,
                     "expected an integer in " + std::to_string(min) + ".." + std::to_string(max) +
                         ", got " + Excerpt(value));
  }
  return v;
}

}  // namespace vmocap
