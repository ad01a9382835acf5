// The browser viewer embedded at build time (tools/viewer): every file is there and non-empty,
// and the bundle is self-contained: every script, stylesheet and ES module import that
// index.html and the embedded modules make resolves (through index.html's import map for bare
// specifiers) to an embedded path; nothing is loaded from another origin.
#include <gtest/gtest.h>

#include <cctype>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/viewer/viewer_assets.h"

namespace handrig::viewer {
namespace {

std::string Text(const StaticAsset& a) { return {reinterpret_cast<const char*>(a.data.data()), a.data.size()}; }

class ViewerAssets_ : public ::testing::Test {
 protected:
  void SetUp() override {
    if (ViewerAssets().empty()) {
      EXPECT_NE(ViewerMissingReason().find("tools/setup.sh"), std::string_view::npos) << ViewerMissingReason();
      GTEST_SKIP() << "viewer not embedded: " << ViewerMissingReason();
    }
    EXPECT_EQ(ViewerMissingReason(), "");
  }
};

// "/a/b/c.js" + "../d.js" -> "/a/d.js"
std::string Resolve(const std::string& base, const std::string& rel) {
  if (rel.starts_with("/")) return rel;
  std::vector<std::string> parts;
  const std::string dir = base.substr(0, base.rfind('/'));
  auto push = [&](const std::string& path) {
    size_t start = 0;
    while (start <= path.size()) {
      size_t end = path.find('/', start);
      if (end == std::string::npos) end = path.size();
      const std::string seg = path.substr(start, end - start);
      if (seg == "..") {
        if (!parts.empty()) parts.pop_back();
      } else if (!seg.empty() && seg != ".") {
        parts.push_back(seg);
      }
      start = end + 1;
    }
  };
  push(dir);
  push(rel);
  std::string out;
  for (const auto& p : parts) out += "/" + p;
  return out;
}

// The import map of index.html: {"three": "...", "three/addons/": "..."}.
std::map<std::string, std::string> ImportMap(const std::string& html) {
  const std::regex re(R"re(<script\s+type="importmap"\s*>([\s\S]*?)</script>)re");
  std::smatch m;
  if (!std::regex_search(html, m, re)) return {};
  std::map<std::string, std::string> out;
  const nlohmann::json map = nlohmann::json::parse(m[1].str());  // kept alive for the loop
  for (const auto& [k, v] : map.at("imports").items()) out[k] = v.get<std::string>();
  return out;
}

// Static `import ... from '...'`, `import '...'`, `export ... from '...'` at the start of a
// statement, and dynamic import('...'); not the examples inside comments (" * @three_import
// import { X } from 'three/addons/...'" has text before `import` on its line).
// A hand-written scanner rather than std::regex: libstdc++'s regex recurses per character and
// overflows the stack on three.js's 700 KB minified module under AddressSanitizer.
std::vector<std::string> ImportSpecifiers(const std::string& js) {
  std::vector<std::string> out;
  const auto ident = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '$'; };
  const auto skip_ws = [&](size_t i) {
    while (i < js.size() && std::isspace(static_cast<unsigned char>(js[i]))) ++i;
    return i;
  };
  // The quoted string at i ('...' or "..."), or npos.
  const auto quoted = [&](size_t i, std::string* value) {
    if (i >= js.size() || (js[i] != '\'' && js[i] != '"')) return std::string::npos;
    const size_t end = js.find_first_of("'\"", i + 1);
    if (end == std::string::npos || end == i + 1) return std::string::npos;
    *value = js.substr(i + 1, end - i - 1);
    return end + 1;
  };
  for (const std::string keyword : {"import", "export"}) {
    for (size_t at = js.find(keyword); at != std::string::npos; at = js.find(keyword, at + 1)) {
      const size_t after = at + keyword.size();
      if ((at > 0 && ident(js[at - 1])) || (after < js.size() && ident(js[after]))) continue;
      std::string spec;
      // Dynamic import('...') anywhere.
      if (keyword == "import") {
        size_t i = skip_ws(after);
        if (i < js.size() && js[i] == '(') {
          const size_t end = quoted(skip_ws(i + 1), &spec);
          if (end != std::string::npos && skip_ws(end) < js.size() && js[skip_ws(end)] == ')') out.push_back(spec);
          continue;
        }
      }
      // Static forms only at the start of a statement: after start, a newline or ';' and blanks.
      size_t b = at;
      while (b > 0 && (js[b - 1] == ' ' || js[b - 1] == '\t')) --b;
      if (b > 0 && js[b - 1] != '\n' && js[b - 1] != ';') continue;
      if (keyword == "import" && quoted(skip_ws(after), &spec) != std::string::npos) {  // import '...'
        out.push_back(spec);
        continue;
      }
      const size_t stop = js.find_first_of(";'\"`", after);
      if (stop == std::string::npos || js[stop] == ';' || js[stop] == '`') continue;
      size_t e = stop;
      while (e > after && std::isspace(static_cast<unsigned char>(js[e - 1]))) --e;
      if (e - after >= 4 && js.compare(e - 4, 4, "from") == 0 && !ident(js[e - 5]) && quoted(stop, &spec) != std::string::npos)
        out.push_back(spec);
    }
  }
  return out;
}

TEST_F(ViewerAssets_, EveryFileIsThereAndNonEmpty) {
  std::set<std::string> paths;
  for (const StaticAsset& a : ViewerAssets()) {
    EXPECT_TRUE(paths.insert(std::string(a.path)).second) << "duplicate " << a.path;
    EXPECT_FALSE(a.data.empty()) << a.path;
    EXPECT_TRUE(a.path.starts_with("/index.html") || a.path.starts_with("/viewer/")) << a.path;
    const std::set<std::string_view> types = {"text/html; charset=utf-8", "text/javascript", "text/css",
                                              "application/wasm", "text/plain"};
    EXPECT_TRUE(types.contains(a.content_type)) << a.path << ": " << a.content_type;
    EXPECT_EQ(FindViewerAsset(a.path), &a);
  }
  for (const char* p : {"/index.html", "/viewer/viewer.js", "/viewer/viewer.css",
                        "/viewer/three/build/three.module.min.js", "/viewer/three/build/three.core.min.js",
                        "/viewer/three/examples/jsm/loaders/GLTFLoader.js",
                        "/viewer/three/examples/jsm/loaders/DRACOLoader.js",
                        "/viewer/three/examples/jsm/controls/OrbitControls.js",
                        "/viewer/three/examples/jsm/libs/draco/gltf/draco_decoder.wasm",
                        "/viewer/three/examples/jsm/libs/draco/gltf/draco_wasm_wrapper.js",
                        "/viewer/three/examples/jsm/libs/draco/gltf/draco_decoder.js", "/viewer/three/LICENSE"}) {
    EXPECT_TRUE(paths.contains(p)) << p << " is not embedded";
  }
  EXPECT_EQ(FindViewerAsset("/nope"), nullptr);
  EXPECT_EQ(FindViewerAsset("/index.html")->content_type, "text/html; charset=utf-8");
  EXPECT_EQ(FindViewerAsset("/viewer/viewer.css")->content_type, "text/css");
  EXPECT_EQ(FindViewerAsset("/viewer/three/LICENSE")->content_type, "text/plain");
  EXPECT_NE(Text(*FindViewerAsset("/viewer/three/LICENSE")).find("MIT"), std::string::npos);

  const StaticAsset* wasm = FindViewerAsset("/viewer/three/examples/jsm/libs/draco/gltf/draco_decoder.wasm");
  ASSERT_NE(wasm, nullptr);
  EXPECT_EQ(wasm->content_type, "application/wasm");
  ASSERT_GE(wasm->data.size(), 8u);
  EXPECT_EQ(Text(*wasm).substr(0, 4), std::string("\0asm", 4));
  // The pinned three.js (tools/viewer/package-lock.json).
  EXPECT_NE(Text(*FindViewerAsset("/viewer/three/build/three.core.min.js")).find("=\"180\""), std::string::npos);
}

TEST_F(ViewerAssets_, IndexLoadsNothingFromOtherOrigins) {
  const std::string html = Text(*FindViewerAsset("/index.html"));
  const std::regex attr(R"re(\b(?:src|href)\s*=\s*["']([^"']*)["'])re");
  int local = 0;
  for (std::sregex_iterator it(html.begin(), html.end(), attr), end; it != end; ++it) {
    const std::string url = (*it)[1].str();
    EXPECT_FALSE(url.starts_with("http://") || url.starts_with("https://") || url.starts_with("//")) << url;
    if (url.starts_with("data:")) continue;
    EXPECT_NE(FindViewerAsset(Resolve("/index.html", url)), nullptr) << url << " is not embedded";
    ++local;
  }
  EXPECT_GE(local, 2) << "index.html loads viewer.css and viewer.js";
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
}

TEST_F(ViewerAssets_, EveryModuleImportResolvesToAnEmbeddedFile) {
  const std::string html = Text(*FindViewerAsset("/index.html"));
  const auto import_map = ImportMap(html);
  ASSERT_TRUE(import_map.contains("three")) << "index.html needs an import map for 'three'";
  ASSERT_TRUE(import_map.contains("three/addons/"));
  auto resolve = [&](const std::string& from, const std::string& spec) -> std::string {
    if (spec.starts_with("./") || spec.starts_with("../") || spec.starts_with("/")) return Resolve(from, spec);
    // Bare specifier: the longest matching import-map key (exact, or a prefix ending in '/').
    std::string best_key;
    for (const auto& [key, value] : import_map) {
      if ((key == spec || (key.ends_with('/') && spec.starts_with(key))) && key.size() > best_key.size()) best_key = key;
    }
    if (best_key.empty()) return "<unmapped bare specifier " + spec + ">";
    return Resolve("/index.html", import_map.at(best_key) + spec.substr(best_key.size()));
  };
  for (const auto& [key, value] : import_map) {
    EXPECT_NE(FindViewerAsset(resolve("/index.html", key == "three/addons/" ? key + "loaders/GLTFLoader.js" : key)), nullptr)
        << "import map " << key << " -> " << value;
  }
  // Every ES module the viewer loads, followed from viewer.js.
  std::set<std::string> seen;
  std::vector<std::string> todo = {"/viewer/viewer.js"};
  while (!todo.empty()) {
    const std::string path = todo.back();
    todo.pop_back();
    if (!seen.insert(path).second) continue;
    const StaticAsset* asset = FindViewerAsset(path);
    ASSERT_NE(asset, nullptr) << path;
    for (const std::string& spec : ImportSpecifiers(Text(*asset))) {
      const std::string target = resolve(path, spec);
      EXPECT_NE(FindViewerAsset(target), nullptr) << path << " imports '" << spec << "' -> " << target << ", not embedded";
      if (FindViewerAsset(target)) todo.push_back(target);
    }
  }
  for (const char* p : {"/viewer/three/build/three.module.min.js", "/viewer/three/build/three.core.min.js",
                        "/viewer/three/examples/jsm/loaders/GLTFLoader.js",
                        "/viewer/three/examples/jsm/utils/BufferGeometryUtils.js",
                        "/viewer/three/examples/jsm/loaders/DRACOLoader.js",
                        "/viewer/three/examples/jsm/controls/OrbitControls.js"}) {
    EXPECT_TRUE(seen.contains(p)) << p << " is not reached from viewer.js's imports";
  }
  // No module fetches code from another origin.
  for (const std::string& path : seen) {
    for (const std::string& spec : ImportSpecifiers(Text(*FindViewerAsset(path)))) {
      EXPECT_FALSE(spec.starts_with("http:") || spec.starts_with("https:")) << path << ": " << spec;
    }
  }
  // The Draco decoder comes from the embedded copy: viewer.js points DRACOLoader there.
  const std::string viewer = Text(*FindViewerAsset("/viewer/viewer.js"));
  const std::regex decoder(R"re(setDecoderPath\(\s*['"]([^'"]+)['"])re");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(viewer, m, decoder)) << "viewer.js sets DRACOLoader's decoder path";
  const std::string dir = Resolve("/index.html", m[1].str());
  for (const char* f : {"draco_wasm_wrapper.js", "draco_decoder.wasm", "draco_decoder.js"}) {
    EXPECT_NE(FindViewerAsset(dir + "/" + f), nullptr) << dir << "/" << f;
  }
}

TEST(ViewerImportParser, FindsStatementsNotComments) {
  const auto specs = ImportSpecifiers(
      "import {\n  A,\n  B\n} from 'three';\nimport{C as c}from\"./x.min.js\";export { D } from '../d.js';\n"
      " * @three_import import { G } from 'three/addons/g.js';\n// see `from 'https://cdn/x.js'`\n"
      "const m = await import('./lazy.js');\nimport './side.js';\n");
  EXPECT_EQ(std::set<std::string>(specs.begin(), specs.end()),
            (std::set<std::string>{"three", "./x.min.js", "../d.js", "./side.js", "./lazy.js"}));
  EXPECT_EQ(specs.size(), 5u);
  EXPECT_EQ(Resolve("/viewer/three/examples/jsm/loaders/GLTFLoader.js", "../utils/B.js"),
            "/viewer/three/examples/jsm/utils/B.js");
  EXPECT_EQ(Resolve("/index.html", "viewer/viewer.js"), "/viewer/viewer.js");
  EXPECT_EQ(Resolve("/index.html", "./viewer/three/"), "/viewer/three");
}

}  // namespace
}  // namespace handrig::viewer
