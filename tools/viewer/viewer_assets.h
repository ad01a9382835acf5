// The browser viewer (tools/viewer: index.html, viewer.js, viewer.css and the pinned three.js
// files it imports), embedded into the binary at build time by tools/viewer/CMakeLists.txt.
#pragma once

#include <span>
#include <string_view>

namespace handrig::viewer {

struct StaticAsset {
  std::string_view path;          // URL path: "/index.html", "/viewer/viewer.js", "/viewer/three/..."
  std::string_view content_type;  // "text/html; charset=utf-8", "text/javascript", "text/css", "application/wasm", "text/plain"
  std::span<const unsigned char> data;
};

// The viewer's files embedded at build time ("/index.html", "/viewer/viewer.js",
// "/viewer/three/build/three.module.min.js", ...); empty if three.js was not
// installed in tools/viewer/node_modules at configure time.
std::span<const StaticAsset> ViewerAssets();

// The asset with this exact path, or nullptr.
const StaticAsset* FindViewerAsset(std::string_view path);

// Why the viewer is missing ("" when present), e.g.
// "tools/viewer/node_modules/three is missing: run tools/setup.sh".
std::string_view ViewerMissingReason();

}  // namespace handrig::viewer
