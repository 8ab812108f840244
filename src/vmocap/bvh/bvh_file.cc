// The BVH file format: tokenizer and parser with line-numbered errors, the writer, and plain
// forward kinematics in the file's units and axes.
#include "vmocap/bvh/bvh_file.h"

#include <Eigen/Geometry>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <sstream>
#include <string_view>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"

namespace vmocap {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr size_t kMaxJointNameBytes = 200;

// A number for messages: "3e+09", "0.5".
std::string Shown(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", value);
  return buffer;
}

// Up to 40 bytes of a token for messages, bytes outside printable ASCII as \xNN (a byte order mark
// or a control character shows).
std::string Quoted(std::string_view text) {
  std::string out;
  for (const char c : text.substr(0, 40)) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte < 0x7f) {
      out += c;
    } else {
      char escaped[8];
      std::snprintf(escaped, sizeof(escaped), "\\x%02X", byte);
      out += escaped;
    }
  }
  return text.size() > 40 ? out + "..." : out;
}

struct Token {
  std::string_view text;
  int line = 0;
};

// Splits the hierarchy part of a BVH text into whitespace-separated tokens with their line numbers.
class Tokenizer {
 public:
  Tokenizer(std::string_view text, std::string file) : text_(text), file_(std::move(file)) {}

  // Returns the next token, or an empty one at the end of the text.
  Token Next() {
    SkipSpace();
    const size_t start = pos_;
    while (pos_ < text_.size() && !IsSpace(text_[pos_])) ++pos_;
    return {text_.substr(start, pos_ - start), line_};
  }
  // Returns the next token; throws InputError naming `expected` when the text ends.
  Token Expect(const std::string& expected) {
    Token t = Next();
    if (t.text.empty()) throw Error(line_, "file ends early, expected " + expected);
    return t;
  }
  // Returns the rest of the current line, trimmed (a joint name may hold spaces).
  std::string RestOfLine() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
    const size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    std::string_view rest = text_.substr(start, pos_ - start);
    while (!rest.empty() && IsSpace(rest.back())) rest.remove_suffix(1);
    return std::string(rest);
  }
  double Number(const std::string& what) {
    const Token t = Expect(what);
    double value = 0;
    const auto [end, ec] = std::from_chars(t.text.data(), t.text.data() + t.text.size(), value);
    if (ec != std::errc() || end != t.text.data() + t.text.size()) {
      throw Error(t.line, "expected " + what + ", found '" + Quoted(t.text) + "'");
    }
    if (!std::isfinite(value))
      throw Error(t.line, what + " is " + Quoted(t.text) + ", expected a finite number");
    return value;
  }
  InputError Error(int line, const std::string& problem) const {
    return InputError(file_, "line " + std::to_string(line), problem);
  }
  int line() const { return line_; }
  size_t position() const { return pos_; }

 private:
  static bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
  void SkipSpace() {
    while (pos_ < text_.size() && IsSpace(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }

  std::string_view text_;
  std::string file_;
  size_t pos_ = 0;
  int line_ = 1;
};

std::optional<BvhChannel> ChannelFromName(std::string_view name) {
  static const std::pair<const char*, BvhChannel> kNames[] = {
      {"Xposition", BvhChannel::kXposition},
      {"Yposition", BvhChannel::kYposition},
      {"Zposition", BvhChannel::kZposition},
      {"Xrotation", BvhChannel::kXrotation},
      {"Yrotation", BvhChannel::kYrotation},
      {"Zrotation", BvhChannel::kZrotation}};
  for (const auto& [text, channel] : kNames) {
    if (name == text) return channel;
  }
  return std::nullopt;
}

const char* ChannelName(BvhChannel channel) {
  switch (channel) {
    case BvhChannel::kXposition:
      return "Xposition";
    case BvhChannel::kYposition:
      return "Yposition";
    case BvhChannel::kZposition:
      return "Zposition";
    case BvhChannel::kXrotation:
      return "Xrotation";
    case BvhChannel::kYrotation:
      return "Yrotation";
    case BvhChannel::kZrotation:
      return "Zrotation";
  }
  return "";
}

void ParseHierarchy(Tokenizer& tokens, BvhFile* file) {
  std::vector<int> open;  // joints whose '{' is open
  int current = -1;       // the joint whose body is being read
  bool seen_root = false;
  for (;;) {
    const Token t = tokens.Expect(seen_root ? "'}' or MOTION" : "ROOT");
    if (t.text == "ROOT" || t.text == "JOINT" || t.text == "End") {
      if (t.text == "ROOT" && (seen_root || !open.empty())) {
        throw tokens.Error(t.line, "a second ROOT, expected one skeleton");
      }
      if (t.text != "ROOT" && open.empty()) {
        throw tokens.Error(t.line, std::string(t.text) + " outside a joint, expected ROOT first");
      }
      BvhJoint joint;
      joint.parent = open.empty() ? -1 : open.back();
      joint.line = t.line;
      if (t.text == "End") {
        const Token site = tokens.Expect("'Site'");
        if (site.text != "Site") throw tokens.Error(site.line, "expected 'End Site'");
        joint.end_site = true;
        joint.name = file->joints[joint.parent].name + "/End Site";
      } else {
        joint.name = tokens.RestOfLine();
        if (joint.name.empty())
          throw tokens.Error(t.line, "expected a joint name after " + std::string(t.text));
        if (joint.name.size() > kMaxJointNameBytes) {
          throw tokens.Error(t.line,
                             "joint name '" + Quoted(joint.name) + "' is longer than " +
                                 std::to_string(kMaxJointNameBytes) + " bytes, the limit");
        }
      }
      seen_root = true;
      if (file->joints.size() == static_cast<size_t>(kMaxBvhJoints)) {
        throw tokens.Error(t.line,
                           "more than " + std::to_string(kMaxBvhJoints) +
                               " joints and End Sites, the limit (docs/FORMATS.md)");
      }
      file->joints.push_back(std::move(joint));
      current = static_cast<int>(file->joints.size()) - 1;
      const Token brace = tokens.Expect("'{'");
      if (brace.text != "{")
        throw tokens.Error(brace.line, "expected '{', found '" + Quoted(brace.text) + "'");
      open.push_back(current);
    } else if (t.text == "OFFSET") {
      if (open.empty()) throw tokens.Error(t.line, "OFFSET outside a joint");
      BvhJoint& joint = file->joints[open.back()];
      for (int a = 0; a < 3; ++a) {
        joint.offset[a] = tokens.Number("an OFFSET value");
        if (std::abs(joint.offset[a]) > kMaxBvhValue) {
          throw tokens.Error(tokens.line(),
                             "OFFSET value " + Shown(joint.offset[a]) +
                                 " is beyond the limit of +-" + Shown(kMaxBvhValue) +
                                 " (docs/FORMATS.md)");
        }
      }
    } else if (t.text == "CHANNELS") {
      if (open.empty()) throw tokens.Error(t.line, "CHANNELS outside a joint");
      BvhJoint& joint = file->joints[open.back()];
      if (joint.end_site)
        throw tokens.Error(t.line, "CHANNELS in an End Site, expected OFFSET only");
      const double count = tokens.Number("the channel count");
      if (count < 0 || count > 6 || count != std::floor(count)) {
        throw tokens.Error(t.line, "channel count " + std::to_string(count) + ", expected 0 to 6");
      }
      joint.first_channel = file->num_channels;
      for (int c = 0; c < static_cast<int>(count); ++c) {
        const Token name = tokens.Expect("a channel name");
        const std::optional<BvhChannel> channel = ChannelFromName(name.text);
        if (!channel) {
          throw tokens.Error(name.line,
                             "unknown channel '" + Quoted(name.text) +
                                 "', expected [XYZ]position or [XYZ]rotation");
        }
        joint.channels.push_back(*channel);
      }
      file->num_channels += static_cast<int>(count);
    } else if (t.text == "}") {
      if (open.empty()) throw tokens.Error(t.line, "unmatched '}'");
      open.pop_back();
    } else if (t.text == "MOTION") {
      if (!open.empty()) {
        throw tokens.Error(t.line,
                           "MOTION before the hierarchy is closed, expected '}' for joint '" +
                               file->joints[open.back()].name + "'");
      }
      if (!seen_root) throw tokens.Error(t.line, "MOTION before any ROOT");
      return;
    } else {
      throw tokens.Error(t.line,
                         "unexpected '" + Quoted(t.text) +
                             "', expected ROOT, JOINT, End Site, OFFSET, CHANNELS, '}' or MOTION");
    }
  }
}

void ParseMotion(std::string_view text, Tokenizer& tokens, BvhFile* file) {
  const Token frames_word = tokens.Expect("'Frames:'");
  if (frames_word.text != "Frames:") {
    throw tokens.Error(frames_word.line,
                       "expected 'Frames:', found '" + Quoted(frames_word.text) + "'");
  }
  const double num_frames = tokens.Number("the frame count");
  if (num_frames < 0 || num_frames != std::floor(num_frames)) {
    throw tokens.Error(tokens.line(),
                       "frame count " + Shown(num_frames) + ", expected a whole number >= 0");
  }
  if (num_frames > kMaxBvhFrames ||
      num_frames * static_cast<double>(file->joints.size()) > kMaxBvhFrameJoints) {
    throw tokens.Error(
        tokens.line(),
        "frame count " + Shown(num_frames) + " with " + std::to_string(file->joints.size()) +
            " joints is beyond the limit of " + std::to_string(kMaxBvhFrames) + " frames and " +
            std::to_string(kMaxBvhFrameJoints) + " frames x joints (docs/FORMATS.md)");
  }
  const Token frame_word = tokens.Expect("'Frame Time:'");
  const Token time_word = tokens.Expect("'Frame Time:'");
  if (frame_word.text != "Frame" || time_word.text != "Time:") {
    throw tokens.Error(frame_word.line, "expected 'Frame Time:'");
  }
  file->frame_time_s = tokens.Number("the frame time");
  if (!(file->frame_time_s > 0 && file->frame_time_s <= kMaxBvhFrameTimeS)) {
    throw tokens.Error(tokens.line(),
                       "frame time " + Shown(file->frame_time_s) + " s, expected > 0 and at most " +
                           Shown(kMaxBvhFrameTimeS) + " seconds");
  }

  // One frame per line: read the rest of the text line by line.
  const int expected_frames = static_cast<int>(num_frames);
  // Never more than the text can hold (a value takes two bytes at least): 'Frames:' may lie.
  file->values.reserve(
      std::min(static_cast<size_t>(expected_frames) * file->num_channels, text.size() / 2 + 1));
  size_t pos = tokens.position();
  int line = tokens.line();
  // Skip the rest of the "Frame Time" line.
  while (pos < text.size() && text[pos] != '\n') ++pos;
  int frames_read = 0;
  while (pos < text.size()) {
    ++pos;  // past '\n'
    ++line;
    const size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view row = text.substr(pos, end - pos);
    pos = end;
    int count = 0;
    size_t i = 0;
    auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
    while (true) {
      while (i < row.size() && is_space(row[i])) ++i;
      if (i >= row.size()) break;
      size_t j = i;
      while (j < row.size() && !is_space(row[j])) ++j;
      const std::string_view word = row.substr(i, j - i);
      double value = 0;
      const auto [ptr, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
      if (ec != std::errc() || ptr != word.data() + word.size()) {
        throw tokens.Error(
            line,
            "value " + std::to_string(count + 1) + " is '" + Quoted(word) + "', expected a number");
      }
      if (!std::isfinite(value)) {
        throw tokens.Error(line,
                           "value " + std::to_string(count + 1) + " is " + Quoted(word) +
                               ", expected a finite number");
      }
      if (std::abs(value) > kMaxBvhValue) {
        throw tokens.Error(line,
                           "value " + std::to_string(count + 1) + " is " + Quoted(word) +
                               ", beyond the limit of +-" + Shown(kMaxBvhValue) +
                               " (docs/FORMATS.md)");
      }
      if (frames_read < expected_frames && count < file->num_channels)
        file->values.push_back(value);
      ++count;
      i = j;
    }
    if (count == 0) continue;  // blank line
    if (frames_read >= expected_frames) {
      throw tokens.Error(
          line,
          "more frames than the " + std::to_string(expected_frames) + " that 'Frames:' declares");
    }
    if (count != file->num_channels) {
      throw tokens.Error(line,
                         "frame " + std::to_string(frames_read) + " has " + std::to_string(count) +
                             " values, expected " + std::to_string(file->num_channels) +
                             " (the channels of the hierarchy)");
    }
    ++frames_read;
  }
  if (frames_read != expected_frames) {
    throw tokens.Error(line,
                       "file ends after " + std::to_string(frames_read) +
                           " frames, 'Frames:' declares " + std::to_string(expected_frames) +
                           " (truncated?)");
  }
}

Eigen::Matrix3d AxisRotation(BvhChannel channel, double degrees) {
  const int axis = static_cast<int>(channel) - static_cast<int>(BvhChannel::kXrotation);
  return Eigen::AngleAxisd(degrees * kDegToRad, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

void AppendNumber(std::string* out, double value) {
  char buffer[64];
  if (std::abs(value) < 5e-7) value = 0;  // no "-0.000000"
  std::snprintf(buffer, sizeof(buffer), "%.6f", value);
  out->append(buffer);
}

}  // namespace

int BvhFile::Find(const std::string& name) const {
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

BvhFile ParseBvh(const std::string& whole_text, const std::string& file_name) {
  std::string_view text = whole_text;
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // a UTF-8 byte order mark
  Tokenizer tokens(text, file_name);
  const Token first = tokens.Next();
  if (first.text != "HIERARCHY") {
    throw tokens.Error(
        first.line,
        first.text.empty()
            ? "empty file, expected a BVH file starting with HIERARCHY"
            : "not a BVH file: expected HIERARCHY, found '" + Quoted(first.text) + "'");
  }
  BvhFile file;
  ParseHierarchy(tokens, &file);
  ParseMotion(text, tokens, &file);
  return file;
}

BvhFile ReadBvhFile(const std::filesystem::path& path) {
  return ParseBvh(ReadTextFile(path), path.string());
}

std::string FormatBvh(const BvhFile& file) {
  std::string out = "HIERARCHY\n";
  std::vector<int> depth(file.joints.size(), 0);
  std::vector<int> open;  // joints whose braces are open
  auto indent = [&](int level) { out.append(static_cast<size_t>(level), '\t'); };
  auto close_until = [&](int parent) {
    while (!open.empty() && open.back() != parent) {
      indent(depth[open.back()]);
      out += "}\n";
      open.pop_back();
    }
  };
  for (size_t i = 0; i < file.joints.size(); ++i) {
    const BvhJoint& joint = file.joints[i];
    close_until(joint.parent);
    depth[i] = joint.parent < 0 ? 0 : depth[joint.parent] + 1;
    indent(depth[i]);
    out += joint.end_site ? "End Site" : (joint.parent < 0 ? "ROOT " : "JOINT ") + joint.name;
    out += "\n";
    indent(depth[i]);
    out += "{\n";
    indent(depth[i] + 1);
    out += "OFFSET";
    for (int a = 0; a < 3; ++a) {
      out += ' ';
      AppendNumber(&out, joint.offset[a]);
    }
    out += "\n";
    if (!joint.end_site) {
      indent(depth[i] + 1);
      out += "CHANNELS " + std::to_string(joint.channels.size());
      for (BvhChannel c : joint.channels) out += std::string(" ") + ChannelName(c);
      out += "\n";
    }
    open.push_back(static_cast<int>(i));
  }
  close_until(-1);
  out += "MOTION\nFrames: " + std::to_string(file.num_frames()) + "\nFrame Time: ";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.9g", file.frame_time_s);
  out += buffer;
  out += "\n";
  for (int f = 0; f < file.num_frames(); ++f) {
    const double* values = file.frame(f);
    for (int c = 0; c < file.num_channels; ++c) {
      if (c > 0) out += ' ';
      AppendNumber(&out, values[c]);
    }
    out += "\n";
  }
  return out;
}

void BvhForwardKinematics(const BvhFile& file, int frame, BvhWorldPose* pose) {
  const size_t n = file.joints.size();
  pose->world_from_joint.resize(n);
  pose->position.resize(n);
  const double* values = frame >= 0 ? file.frame(frame) : nullptr;
  for (size_t i = 0; i < n; ++i) {
    const BvhJoint& joint = file.joints[i];
    Eigen::Vector3d translation = joint.offset;
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    for (size_t c = 0; c < joint.channels.size(); ++c) {
      const BvhChannel channel = joint.channels[c];
      const double value = values ? values[joint.first_channel + c] : 0.0;
      if (channel <= BvhChannel::kZposition) {
        if (values) translation[static_cast<int>(channel)] = value;
      } else {
        rotation = rotation * AxisRotation(channel, value);
      }
    }
    if (joint.parent < 0) {
      pose->position[i] = translation;
      pose->world_from_joint[i] = rotation;
    } else {
      const Eigen::Matrix3d& parent_rotation = pose->world_from_joint[joint.parent];
      pose->position[i] = pose->position[joint.parent] + parent_rotation * translation;
      pose->world_from_joint[i] = parent_rotation * rotation;
    }
  }
}

}  // namespace vmocap
