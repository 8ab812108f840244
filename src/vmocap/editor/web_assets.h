// The editor's page (web/ in the source tree), embedded into the binary at build time by
// embed_web.cmake.
#pragma once

#include <span>
#include <string_view>

namespace vmocap::editor {

// One embedded file: its URL path ("/index.html"), MIME type and bytes.
struct WebAsset {
  std::string_view path;
  std::string_view content_type;
  std::string_view content;
};

// Returns every embedded file of web/ (generated code).
std::span<const WebAsset> WebAssets();

// Returns the asset served at URL path `path` ("/" is "/index.html"), or nullptr for any other
// path.
const WebAsset* FindWebAsset(std::string_view path);

}  // namespace vmocap::editor
