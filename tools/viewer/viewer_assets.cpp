#include "tools/viewer/viewer_assets.h"

namespace handrig::viewer {

const StaticAsset* FindViewerAsset(std::string_view path) {
  for (const StaticAsset& asset : ViewerAssets()) {
    if (asset.path == path) return &asset;
  }
  return nullptr;
}

}  // namespace handrig::viewer
