// tracks.json: the writer and the validating reader.
#include "vmocap/export/tracks_file.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/core/json_fields.h"

namespace vmocap {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A 32-bit integer field; larger values are refused, never cut.
int Int(const json& value, const fs::path& path, const std::string& where) {
  return static_cast<int>(Integer(
      value, std::numeric_limits<int>::min(), std::numeric_limits<int>::max(), path, where));
}

}  // namespace

std::string TracksToJson(const TracksFile& file) {
  const PointTracks& t = file.tracks;
  json points = json::array();
  for (const PointTrack& track : t.tracks) {
    const PointAnchor anchor = AnchorOf(track.point);
    points.push_back({{"name", TrackedPointName(track.point)},
                      {"from", LandmarkName(anchor.from)},
                      {"to", LandmarkName(anchor.to)},
                      {"fraction", anchor.fraction},
                      {"template_size", track.template_size}});
  }
  json frames = json::array();
  for (int i = 0; i < t.num_frames(); ++i) {
    json per_point = json::object();
    for (const PointTrack& track : t.tracks) {
      per_point[TrackedPointName(track.point)] = {
          {"position", {track.position[i].x(), track.position[i].y()}},
          {"angle", track.angle_rad[i]},
          {"confidence", track.confidence[i]},
          {"state", TrackStateName(track.state[i])}};
    }
    frames.push_back({{"frame", t.first_frame + i}, {"points", per_point}});
  }
  const json j = {{"version", file.version},
                  {"video", file.video},
                  {"width", file.width},
                  {"height", file.height},
                  {"fps", file.fps},
                  {"first_frame", t.first_frame},
                  {"last_frame", t.last_frame},
                  {"points", points},
                  {"frames", frames}};
  return j.dump(1) + "\n";
}

TracksFile ReadTracksFile(const fs::path& path) {
  const json j = ParseJson(ReadTextFile(path), path);
  TracksFile file;
  file.version = Int(Field(j, "version", path, ""), path, "version");
  if (file.version != 1) throw InputError(path.string(), "version", "expected 1");
  const json& video = Field(j, "video", path, "");
  if (!video.is_string()) throw InputError(path.string(), "video", "expected a string");
  file.video = video.get<std::string>();
  file.width = Int(Field(j, "width", path, ""), path, "width");
  file.height = Int(Field(j, "height", path, ""), path, "height");
  file.fps = Number(Field(j, "fps", path, ""), path, "fps");
  PointTracks& t = file.tracks;
  t.first_frame = Int(Field(j, "first_frame", path, ""), path, "first_frame");
  t.last_frame = Int(Field(j, "last_frame", path, ""), path, "last_frame");
  if (t.first_frame < 0 || t.last_frame < t.first_frame) {
    throw InputError(path.string(), "last_frame", "expected 0 <= first_frame <= last_frame");
  }
  const json& points = Field(j, "points", path, "");
  if (!points.is_array()) throw InputError(path.string(), "points", "expected an array");
  for (size_t p = 0; p < points.size(); ++p) {
    const std::string where = "points[" + std::to_string(p) + "]";
    const json& name = Field(points[p], "name", path, where);
    const auto point =
        name.is_string() ? TrackedPointFromName(name.get<std::string>()) : std::nullopt;
    if (!point) {
      throw InputError(path.string(),
                       where + ".name",
                       "expected head, l_hand, r_hand, l_foot or r_foot, got " + Excerpt(name));
    }
    PointTrack track;
    track.point = *point;
    track.template_size =
        Int(Field(points[p], "template_size", path, where), path, where + ".template_size");
    t.tracks.push_back(std::move(track));
  }
  const json& frames = Field(j, "frames", path, "");
  if (!frames.is_array() || static_cast<int>(frames.size()) != t.num_frames()) {
    throw InputError(path.string(),
                     "frames",
                     "expected one entry per frame " + std::to_string(t.first_frame) + ".." +
                         std::to_string(t.last_frame));
  }
  for (int i = 0; i < t.num_frames(); ++i) {
    const std::string where = "frames[" + std::to_string(i) + "]";
    const int frame = Int(Field(frames[i], "frame", path, where), path, where + ".frame");
    if (frame != t.first_frame + i) {
      throw InputError(
          path.string(), where + ".frame", "expected frame " + std::to_string(t.first_frame + i));
    }
    const json& per_point = Field(frames[i], "points", path, where);
    for (PointTrack& track : t.tracks) {
      const std::string name = TrackedPointName(track.point);
      const std::string at = where + ".points." + name;
      const json& entry = Field(per_point, name, path, where + ".points");
      const json& position = Field(entry, "position", path, at);
      if (!position.is_array() || position.size() != 2) {
        throw InputError(path.string(), at + ".position", "expected [x, y] in pixels");
      }
      track.position.emplace_back(Number(position[0], path, at + ".position[0]"),
                                  Number(position[1], path, at + ".position[1]"));
      // "angle" came with the rotating templates; files written before it read as angle 0.
      track.angle_rad.push_back(
          entry.contains("angle") ? Number(entry["angle"], path, at + ".angle") : 0.0);
      const double confidence =
          Number(Field(entry, "confidence", path, at), path, at + ".confidence");
      if (confidence < 0 || confidence > 1) {
        throw InputError(path.string(), at + ".confidence", "expected a number in [0, 1]");
      }
      track.confidence.push_back(confidence);
      const json& state = Field(entry, "state", path, at);
      const auto parsed =
          state.is_string() ? TrackStateFromName(state.get<std::string>()) : std::nullopt;
      if (!parsed) {
        throw InputError(path.string(),
                         at + ".state",
                         "expected tracked, lost or keyframe, got " + Excerpt(state));
      }
      track.state.push_back(*parsed);
    }
  }
  return file;
}

}  // namespace vmocap
