// handrig serve's HTTP server, in process, over real loopback sockets: the model index, models
// with ETag / ranges, request-target handling, and hostile clients (traversal, symlinks, huge
// headers, slow senders, slow readers, floods) that must be refused without holding up others.
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include <nlohmann/json.hpp>

#include "io/gltf/hand_model_glb.h"
#include "io/gltf/take_glb.h"
#include "tests/gltf_test_model.h"
#include "tests/raw_http.h"
#include "tools/serve/http_server.h"
#include "tools/serve/model_index.h"
#include "tools/serve/pose_hub.h"
#include "tools/serve/request_target.h"

namespace handrig::serve {
namespace {
namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;
using namespace handrig::test;

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// --- fixture: a MODELS_DIR with models, a take, a playback copy, junk, hidden files, links ---

class ServeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    base_ = fs::temp_directory_path() / ("handrig-serve-test-" + std::to_string(::getpid()));
    fs::remove_all(base_);
    root_ = base_ / "models";
    fs::create_directories(root_ / "lab");
    const io::HandModel hand = test::MakeTestHand();
    io::WriteHandModelGlb((root_ / "alice.glb").string(), hand);
    io::WriteHandModelGlb((root_ / "alice.playback.glb").string(), test::MakeTestHand({.rings_per_bone = 3}));
    io::WriteHandModelGlb((root_ / "lab" / "bob.glb").string(), hand);
    io::DracoOptions parts;  // a large model's layout: one mesh of several primitives
    parts.max_part_vertices = hand.mesh.vertex_count() / 3 + 1;
    io::WriteHandModelGlb((root_ / "lab" / "parts.glb").string(), hand, parts);
    io::Take take;
    for (int k = 0; k < 3; ++k) {
      take.times.push_back(0.5f * k);
      for (const auto& j : hand.joints) {
        take.translations.insert(take.translations.end(), j.translation.begin(), j.translation.end());
        take.rotations.insert(take.rotations.end(), {0, 0, 0, 1});
      }
    }
    io::WriteTakeGlb((root_ / "alice-take.glb").string(), hand, take);
    {
      // asset.version "2.1": io/gltf reads any 2.x, so serve lists it too (its own parser wanted "2.0").
      std::string v21 = ReadFile(root_ / "alice.glb");
      const size_t at = v21.find("\"2.0\"", v21.find("\"version\""));
      ASSERT_NE(at, std::string::npos);
      v21[at + 3] = '1';
      std::ofstream(root_ / "minor.glb", std::ios::binary) << v21;
      ASSERT_NO_THROW(io::ReadHandModelGlb((root_ / "minor.glb").string()));
    }
    std::ofstream(root_ / "junk.glb") << "this is not a glb, though it is long enough to have a header";
    std::ofstream(root_ / ".hidden.glb") << ReadFile(root_ / "alice.glb");
    std::ofstream(root_ / "notes.txt") << "not a model";
    std::ofstream(base_ / "secret.glb", std::ios::binary) << ReadFile(root_ / "alice.glb").substr(0, 12) << "SECRET-OUTSIDE";
    fs::create_symlink(base_ / "secret.glb", root_ / "escape.glb");
    fs::create_symlink(root_ / "lab" / "bob.glb", root_ / "bob-link.glb");  // stays inside: served
    fs::create_directory_symlink(base_, root_ / "up");                      // never followed
    // A big model for slow-reader tests: alice with her BIN chunk padded (buffers[0] still
    // covers her data, so the model reader accepts it and the index serves it).
    std::string big = ReadFile(root_ / "alice.glb");
    big_bytes_ = 24u << 20;
    uint32_t json_len, bin_len;
    std::memcpy(&json_len, big.data() + 12, 4);
    std::memcpy(&bin_len, big.data() + 20 + json_len, 4);
    const uint32_t padded = static_cast<uint32_t>((big_bytes_ - 28 - json_len) & ~size_t(3));
    std::string glb = big.substr(0, 28 + json_len + bin_len) + std::string(padded - bin_len, '\0');
    std::memcpy(glb.data() + 20 + json_len, &padded, 4);
    const uint32_t total = static_cast<uint32_t>(glb.size());
    std::memcpy(glb.data() + 8, &total, 4);
    big_bytes_ = glb.size();
    std::ofstream(root_ / "big.glb", std::ios::binary) << glb;
  }
  static void TearDownTestSuite() { fs::remove_all(base_); }

  void StartServer(ServerOptions o = {}, PoseHub* hub = nullptr) {
    o.port = 0;
    index_ = std::make_unique<ModelIndex>(root_);
    static const unsigned char page[] = "<!doctype html><title>viewer</title>";
    static const StaticFile files[] = {{"/index.html", "text/html; charset=utf-8", {page, sizeof page - 1}}};
    server_ = std::make_unique<Server>(o, *index_, hub, "alice", std::span<const StaticFile>(files), "");
    server_->Start();
    port_ = server_->port();
  }
  void TearDown() override {
    if (server_) server_->Stop();
  }

  // The server still answers a normal request quickly.
  void ExpectHealthy(const char* when) {
    const auto t0 = Clock::now();
    const Response r = Get(port_, "/models/alice.glb");
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    EXPECT_EQ(r.status, 200) << when;
    EXPECT_EQ(r.body, ReadFile(root_ / "alice.glb")) << when;
    EXPECT_LT(s, 2.0) << when << ": a normal request took " << s << " s";
  }

  static inline fs::path base_, root_;
  static inline size_t big_bytes_ = 0;
  std::unique_ptr<ModelIndex> index_;
  std::unique_ptr<Server> server_;
  uint16_t port_ = 0;
};

TEST(RequestTarget, PercentDecodingIsStrict) {
  EXPECT_EQ(PercentDecode("/models/a%20b.glb").value(), "/models/a b.glb");
  EXPECT_EQ(PercentDecode("%2e%2E%2f").value(), "../");
  EXPECT_FALSE(PercentDecode("%"));
  EXPECT_FALSE(PercentDecode("%4"));
  EXPECT_FALSE(PercentDecode("%zz"));
  EXPECT_FALSE(PercentDecode("a%00b"));  // encoded NUL
  EXPECT_FALSE(PercentDecode("a%0ab"));  // encoded newline
}

TEST(RequestTarget, ModelNamesCannotLeaveTheFolder) {
  EXPECT_EQ(ModelNameProblem("alice"), "");
  EXPECT_EQ(ModelNameProblem("lab/bob.playback"), "");
  for (const char* bad : {"", "..", ".", "../x", "a/../b", "a//b", "/abs", "a/", ".hidden", "a/.b", "a\\b", "a b",
                          "a:b", "-x"}) {
    EXPECT_NE(ModelNameProblem(bad), "") << bad;
  }
  EXPECT_NE(ModelNameProblem(std::string(300, 'a')), "");
  EXPECT_NE(ModelNameProblem("a/b/c/d/e/f/g/h/i"), "");
}

TEST(RequestTarget, RangesFollowRfc9110) {
  ByteRange r;
  EXPECT_EQ(ParseRange("bytes=0-99", 1000, &r), RangeResult::Satisfiable);
  EXPECT_EQ(r.first, 0u);
  EXPECT_EQ(r.last, 99u);
  EXPECT_EQ(ParseRange("bytes=990-", 1000, &r), RangeResult::Satisfiable);
  EXPECT_EQ(r.length(), 10u);
  EXPECT_EQ(ParseRange("bytes=-10", 1000, &r), RangeResult::Satisfiable);
  EXPECT_EQ(r.first, 990u);
  EXPECT_EQ(ParseRange("bytes=-5000", 1000, &r), RangeResult::Satisfiable);
  EXPECT_EQ(r.first, 0u);
  EXPECT_EQ(ParseRange("bytes=500-99999", 1000, &r), RangeResult::Satisfiable);
  EXPECT_EQ(r.last, 999u);
  EXPECT_EQ(ParseRange("bytes=1000-", 1000, &r), RangeResult::Unsatisfiable);
  EXPECT_EQ(ParseRange("bytes=-0", 1000, &r), RangeResult::Unsatisfiable);
  EXPECT_EQ(ParseRange("bytes=0-1,5-6", 1000, &r), RangeResult::None);  // whole body
  EXPECT_EQ(ParseRange("bytes=9-3", 1000, &r), RangeResult::None);
  EXPECT_EQ(ParseRange("items=0-3", 1000, &r), RangeResult::None);
  EXPECT_EQ(ParseRange("bytes=99999999999999999999-", 1000, &r), RangeResult::None);
  EXPECT_TRUE(IfNoneMatchMatches("\"a\", W/\"b\"", "\"b\""));
  EXPECT_TRUE(IfNoneMatchMatches("*", "\"x\""));
  EXPECT_FALSE(IfNoneMatchMatches("\"a\"", "\"b\""));
}

TEST_F(ServeTest, IndexListsModelsTakesAndPlaybackCopiesAndSaysWhatItSkipped) {
  StartServer();
  Response r = Get(port_, "/models");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.headers["content-type"], "application/json");
  const json j = json::parse(r.body);
  std::map<std::string, json> by_name;
  for (const json& m : j["models"]) by_name[m["name"]] = m;
  ASSERT_TRUE(by_name.count("alice"));
  ASSERT_TRUE(by_name.count("lab/bob"));
  ASSERT_TRUE(by_name.count("alice-take"));
  ASSERT_TRUE(by_name.count("bob-link"));  // a symlink that stays inside MODELS_DIR
  EXPECT_FALSE(by_name.count("alice.playback")) << "playback copies hang off their model";
  EXPECT_FALSE(by_name.count("escape"));
  EXPECT_FALSE(by_name.count("junk"));
  EXPECT_FALSE(by_name.count(".hidden"));
  for (const auto& [name, m] : by_name) EXPECT_EQ(name.rfind("up/", 0), std::string::npos) << "followed a folder symlink: " << name;
  EXPECT_EQ(by_name["alice"]["kind"], "model");
  EXPECT_EQ(by_name["alice"]["joints"], 25);
  EXPECT_EQ(by_name["alice"]["url"], "/models/alice.glb");
  EXPECT_EQ(by_name["alice"]["bytes"], fs::file_size(root_ / "alice.glb"));
  EXPECT_EQ(by_name["alice"]["playback"]["url"], "/models/alice.playback.glb");
  EXPECT_EQ(by_name["alice"]["vertices"], test::MakeTestHand().mesh.vertex_count());
  // A model in parts: its vertices are all its primitives' (as the reader merges them).
  ASSERT_TRUE(by_name.count("lab/parts"));
  EXPECT_EQ(by_name["lab/parts"]["vertices"], io::ReadHandModelGlb((root_ / "lab" / "parts.glb").string()).mesh.vertex_count());
  ASSERT_TRUE(by_name.count("minor")) << "what io/gltf reads is served";
  EXPECT_EQ(by_name["minor"]["vertices"], by_name["alice"]["vertices"]);
  EXPECT_EQ(by_name["minor"]["measurements_mm"], by_name["alice"]["measurements_mm"]);
  EXPECT_EQ(by_name["alice-take"]["kind"], "take");
  EXPECT_EQ(by_name["alice-take"]["animation"]["keys"], 3);
  EXPECT_NEAR(by_name["alice-take"]["animation"]["duration_s"].get<double>(), 1.0, 1e-6);
  std::map<std::string, std::string> skipped;
  for (const json& s : j["skipped"]) skipped[s["path"]] = s["reason"];
  EXPECT_NE(skipped["junk.glb"].find("not a binary glTF"), std::string::npos) << skipped["junk.glb"];
  EXPECT_NE(skipped["escape.glb"].find("leaves MODELS_DIR"), std::string::npos) << skipped["escape.glb"];
  EXPECT_TRUE(j["live"].is_null());
  // Conditional GET of the index.
  const Response again = Get(port_, "/models", "If-None-Match: " + r.headers["etag"] + "\r\n");
  EXPECT_EQ(again.status, 304);
  EXPECT_TRUE(again.body.empty());
}

TEST_F(ServeTest, ModelsComeWithContentTypeETagAndRanges) {
  StartServer();
  const std::string bytes = ReadFile(root_ / "alice.glb");
  Response r = Get(port_, "/models/alice.glb");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.headers["content-type"], "model/gltf-binary");
  EXPECT_EQ(r.headers["accept-ranges"], "bytes");
  EXPECT_EQ(r.body, bytes);
  const std::string etag = r.headers["etag"];
  ASSERT_FALSE(etag.empty());
  EXPECT_EQ(Get(port_, "/models/lab/bob.glb").body, ReadFile(root_ / "lab" / "bob.glb"));
  EXPECT_EQ(Get(port_, "/models/alice.playback.glb").status, 200);

  r = Get(port_, "/models/alice.glb", "If-None-Match: \"other\", " + etag + "\r\n");
  EXPECT_EQ(r.status, 304);
  EXPECT_EQ(r.headers["etag"], etag);
  r = Get(port_, "/models/alice.glb", "Range: bytes=100-199\r\n");
  EXPECT_EQ(r.status, 206);
  EXPECT_EQ(r.headers["content-range"], "bytes 100-199/" + std::to_string(bytes.size()));
  EXPECT_EQ(r.body, bytes.substr(100, 100));
  r = Get(port_, "/models/alice.glb", "Range: bytes=-16\r\n");
  EXPECT_EQ(r.status, 206);
  EXPECT_EQ(r.body, bytes.substr(bytes.size() - 16));
  r = Get(port_, "/models/alice.glb", "Range: bytes=" + std::to_string(bytes.size()) + "-\r\n");
  EXPECT_EQ(r.status, 416);
  EXPECT_EQ(r.headers["content-range"], "bytes */" + std::to_string(bytes.size()));
  r = Get(port_, "/models/alice.glb", "Range: bytes=0-3\r\nIf-Range: \"stale\"\r\n");
  EXPECT_EQ(r.status, 200) << "If-Range with another validator gets the whole model";
  EXPECT_EQ(r.body.size(), bytes.size());
  r = Request(port_, "HEAD", "/models/alice.glb");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.headers["content-length"], std::to_string(bytes.size()));
  EXPECT_TRUE(r.body.empty());
  EXPECT_EQ(Get(port_, "/").headers["content-type"], "text/html; charset=utf-8");
  EXPECT_EQ(Get(port_, "/health").status, 200);
  EXPECT_EQ(Get(port_, "/live").status, 404) << "no live source configured";
  EXPECT_EQ(Get(port_, "/models/nobody.glb").status, 404);
  EXPECT_EQ(Get(port_, "/nowhere").status, 404);
}

TEST_F(ServeTest, TheContentCacheKeepsWithinItsBudget) {
  IndexLimits limits;
  limits.cache_bytes = fs::file_size(root_ / "alice.glb") + 1000;  // room for one model, not two
  ModelIndex index(root_, limits);
  const auto snap = index.Snapshot();
  for (const char* name : {"alice", "lab/bob", "alice", "alice-take"}) {
    const ModelEntry* e = snap->Find(name);
    ASSERT_NE(e, nullptr) << name;
    const auto content = index.Content(*e);
    ASSERT_NE(content, nullptr) << name;
    EXPECT_EQ(content->bytes, ReadFile(e->path)) << name;
    EXPECT_LE(index.cached_bytes(), limits.cache_bytes);
    EXPECT_GT(index.cached_bytes(), 0u);
  }
}

TEST_F(ServeTest, ARewrittenModelGetsANewETagAndItsNewBytes) {
  ServerOptions o;
  StartServer(o);
  Response before = Get(port_, "/models/lab/bob.glb");
  ASSERT_EQ(before.status, 200);
  io::WriteHandModelGlb((root_ / "lab" / "bob.glb").string(), test::MakeTestHand({.rings_per_bone = 4}));
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // the index rescans at most once a second
  Response after = Get(port_, "/models/lab/bob.glb", "If-None-Match: " + before.headers["etag"] + "\r\n");
  EXPECT_EQ(after.status, 200) << "the old validator must not match the new file";
  EXPECT_NE(after.headers["etag"], before.headers["etag"]);
  EXPECT_EQ(after.body, ReadFile(root_ / "lab" / "bob.glb"));
  EXPECT_NE(after.body, before.body);
}

TEST_F(ServeTest, TraversalAndSymlinkEscapesNeverReachFilesOutside) {
  StartServer();
  const std::string secret = "SECRET-OUTSIDE";
  for (const char* target :
       {"/models/../secret.glb", "/models/%2e%2e/secret.glb", "/models/%2E%2E%2Fsecret.glb", "/models/..%2fsecret.glb",
        "/models/lab/../../secret.glb", "/models/lab/%2e%2e/%2e%2e/secret.glb", "/models//secret.glb",
        "/models/escape.glb", "/models/up/secret.glb", "/models/up/models/alice.glb", "/models/.hidden.glb",
        "/models/%00.glb", "/models/alice.glb%00.txt", "/models/%252e%252e/secret.glb", "/models/..\\secret.glb",
        "/models/%5c..%5csecret.glb", "/viewer/../../secret.glb", "/../secret.glb", "/models/junk.glb",
        "/models/notes.txt", "/models/alice", "http://127.0.0.1/models/alice.glb", "*"}) {
    const Response r = Get(port_, target);
    EXPECT_TRUE(r.status == 400 || r.status == 404) << target << " -> " << r.status;
    EXPECT_EQ(r.body.find(secret), std::string::npos) << target << " leaked the file outside MODELS_DIR";
    EXPECT_EQ(r.body.find("glTF"), std::string::npos) << target;
  }
  ExpectHealthy("after the traversal attempts");
}

TEST_F(ServeTest, HugeHeadersAndMethodsAreRefused) {
  StartServer();
  Response r = Get(port_, "/models/alice.glb", "X-Padding: " + std::string(100000, 'a') + "\r\n");
  EXPECT_EQ(r.status, 431);
  r = Get(port_, "/models/" + std::string(20000, 'a') + ".glb");
  EXPECT_EQ(r.status, 431);
  std::string many;
  for (int i = 0; i < 2000; ++i) many += "X-H" + std::to_string(i) + ": v\r\n";
  EXPECT_EQ(Get(port_, "/health", many).status, 431);
  r = Request(port_, "POST", "/models/alice.glb", "Content-Length: 5\r\n\r\nhello");
  EXPECT_TRUE(r.status == 413 || r.status == 405) << r.status;
  EXPECT_EQ(Request(port_, "DELETE", "/models/alice.glb").status, 405);
  EXPECT_EQ(Request(port_, "OPTIONS", "/models").status, 405) << "no CORS unless --allow-origin";
  // Garbage instead of HTTP.
  const int fd = Connect(port_);
  static const char tls_hello[] = "\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03garbage\r\n\r\n";
  SendAll(fd, std::string_view(tls_hello, sizeof tls_hello - 1));
  const Response g = Parse(ReadFor(fd, std::chrono::seconds(5)));
  ::close(fd);
  EXPECT_EQ(g.status, 400);
  ExpectHealthy("after huge headers and garbage");
}

TEST_F(ServeTest, SlowSendersAreCutOffWithoutHoldingUpOthers) {
  ServerOptions o;
  o.request_timeout = std::chrono::milliseconds(1500);
  StartServer(o);
  // 60 slowloris connections trickle one header byte every 100 ms and never finish.
  std::vector<int> slow;
  for (int i = 0; i < 60; ++i) {
    const int fd = Connect(port_);
    ASSERT_GE(fd, 0);
    SendAll(fd, "GET /models/alice.glb HTTP/1.1\r\nHost: x\r\n");
    slow.push_back(fd);
  }
  std::atomic<bool> stop{false};
  std::thread trickle([&] {
    while (!stop) {
      for (int fd : slow) ::send(fd, "X", 1, MSG_NOSIGNAL | MSG_DONTWAIT);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  for (int i = 0; i < 5; ++i) ExpectHealthy("while 60 clients trickle headers");
  // Within the request deadline (+ margin) the server has closed every one of them.
  int closed = 0;
  for (int fd : slow) {
    bool c = false;
    ReadFor(fd, std::chrono::milliseconds(4000), &c);
    closed += c;
  }
  stop = true;
  trickle.join();
  for (int fd : slow) ::close(fd);
  EXPECT_EQ(closed, 60) << "slow senders must be disconnected at the request deadline";
  EXPECT_GE(server_->stats().timeouts, 60u);
  ExpectHealthy("after the slow senders");
}

TEST_F(ServeTest, ASlowReaderIsCutOffWithoutHoldingUpOthers) {
  ServerOptions o;
  o.min_send_bytes_per_second = 16.0 * (1 << 20);  // 24 MiB must be read within ~11.5 s
  StartServer(o);
  // Several clients ask for the 24 MiB model with tiny receive windows and never read.
  std::vector<int> readers;
  for (int i = 0; i < 4; ++i) {
    const int fd = Connect(port_, 4096);
    ASSERT_GE(fd, 0);
    SendAll(fd, "GET /models/big.glb HTTP/1.1\r\nHost: x\r\n\r\n");
    readers.push_back(fd);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  for (int i = 0; i < 5; ++i) ExpectHealthy("while 4 clients do not read a 24 MiB model");
  // After the send deadline, their connections end before the whole model was sent.
  std::this_thread::sleep_for(std::chrono::seconds(12));
  for (int fd : readers) {
    bool closed = false;
    const std::string got = ReadFor(fd, std::chrono::seconds(5), &closed);
    EXPECT_TRUE(closed);
    EXPECT_LT(got.size(), big_bytes_) << "a reader this slow should not have received the whole model";
    ::close(fd);
  }
  EXPECT_GE(server_->stats().timeouts, 4u);
  ExpectHealthy("after the slow readers");
}

TEST_F(ServeTest, FloodsAreRateLimitedAndConnectionsBounded) {
  ServerOptions o;
  o.requests_per_second = 20;
  o.request_burst = 20;
  o.max_connections_per_client = 8;
  StartServer(o);
  int ok = 0, limited = 0;
  for (int i = 0; i < 60; ++i) {
    Response r = Get(port_, "/health");
    ok += r.status == 200;
    if (r.status == 429) {
      ++limited;
      EXPECT_EQ(r.headers["retry-after"], "1");
    }
  }
  EXPECT_GE(limited, 30) << ok << " ok";
  EXPECT_LE(ok, 30);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // the bucket refills
  EXPECT_EQ(Get(port_, "/health").status, 200);

  // Waits (up to 10 s: a loaded machine) until the server holds `n` connections open.
  const auto open_becomes = [&](uint64_t n) {
    for (int i = 0; i < 1000 && server_->stats().open_connections != n; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return server_->stats().open_connections;
  };
  std::vector<int> idle;
  for (int i = 0; i < 8; ++i) idle.push_back(Connect(port_));
  ASSERT_EQ(open_becomes(8), 8u);
  const Response over = Get(port_, "/health");
  EXPECT_EQ(over.status, 503) << "a ninth connection from one address";
  ::close(idle.back());
  idle.pop_back();
  ASSERT_EQ(open_becomes(7), 7u);
  EXPECT_EQ(Get(port_, "/health").status, 200) << "a slot freed by a closed connection is usable again";
  for (int fd : idle) ::close(fd);
}

// --- the live stream -------------------------------------------------------------------------

std::shared_ptr<LivePose> Pose(uint64_t seq) {
  auto p = std::make_shared<LivePose>();
  p->seq = seq;
  p->event = "event: pose\nid: " + std::to_string(seq) + "\ndata: {\"seq\":" + std::to_string(seq) + "}\n\n";
  return p;
}

std::vector<uint64_t> Seqs(const std::string& stream) {
  std::vector<uint64_t> out;
  for (size_t p = stream.find("\"seq\":"); p != std::string::npos; p = stream.find("\"seq\":", p + 1))
    out.push_back(std::stoull(stream.substr(p + 6, 24)));  // not the rest of a 16 MB stream per pose
  return out;
}

TEST_F(ServeTest, LiveStreamFansOutNewestFirstAndEnds) {
  PoseHub hub;
  hub.SetHello("event: hello\ndata: {\"model\":\"alice\"}\n\n");
  ServerOptions o;
  o.live_write_timeout = std::chrono::milliseconds(1500);
  o.max_live_clients = 6;
  StartServer(o, &hub);
  std::vector<int> clients;
  for (int i = 0; i < 4; ++i) {
    clients.push_back(Connect(port_));
    SendAll(clients.back(), "GET /live HTTP/1.1\r\nHost: x\r\n\r\n");
  }
  const int limited = Connect(port_);
  SendAll(limited, "GET /live?rate=10 HTTP/1.1\r\nHost: x\r\n\r\n");
  // A live client that never reads: its socket fills up and the server drops it.
  const int stuck = Connect(port_, 4096);
  SendAll(stuck, "GET /live HTTP/1.1\r\nHost: x\r\n\r\n");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(Get(port_, "/live").status, 503) << "a seventh live client";
  EXPECT_EQ(Get(port_, "/live?rate=abc").status, 400);
  EXPECT_EQ(Get(port_, "/live?rate=-1").status, 400);
  for (const char* rate : {"1e-10", "5e-324", "%00", "5%00", "0", "nan", ""})  // issue 16: these streamed at full rate
    EXPECT_EQ(Get(port_, std::string("/live?rate=") + rate).status, 400) << rate;

  // Readers drain the healthy clients while poses are published.
  std::vector<std::string> got(clients.size());
  std::vector<char> closed(clients.size(), 0);
  std::string slow_got;
  std::vector<std::thread> readers;
  for (size_t i = 0; i < clients.size(); ++i) {
    readers.emplace_back([&, i] {
      bool c = false;
      got[i] = ReadFor(clients[i], std::chrono::seconds(15), &c);
      closed[i] = c;
    });
  }
  readers.emplace_back([&] { slow_got = ReadFor(limited, std::chrono::seconds(15)); });

  // 2 s at 500 Hz, with 16 KiB padded events so the stuck client's socket buffers fill; on until
  // the server has cut the stuck client off (its write timeout is 1.5 s; at most 8 s).
  const std::string pad(16384, 'p');
  const auto t0 = Clock::now();
  uint64_t seq = 0;
  while (Clock::now() - t0 < std::chrono::seconds(2) ||
         (server_->stats().live_dropped == 0 && Clock::now() - t0 < std::chrono::seconds(8))) {
    auto p = Pose(++seq);
    p->event.insert(p->event.size() - 1, ": " + pad + "\n");
    hub.Publish(p);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const double published_s = std::chrono::duration<double>(Clock::now() - t0).count();
  hub.End("test over");
  for (auto& t : readers) t.join();
  for (size_t i = 0; i < clients.size(); ++i) {
    ::close(clients[i]);
    EXPECT_EQ(got[i].compare(0, 15, "HTTP/1.1 200 OK"), 0);
    EXPECT_NE(got[i].find("text/event-stream"), std::string::npos);
    EXPECT_NE(got[i].find("event: hello"), std::string::npos);
    EXPECT_NE(got[i].find("event: end"), std::string::npos);
    EXPECT_TRUE(closed[i]) << "the stream closes after event: end";
    const std::vector<uint64_t> s = Seqs(got[i]);
    ASSERT_GT(s.size(), 100u);
    EXPECT_TRUE(std::is_sorted(s.begin(), s.end()) && std::adjacent_find(s.begin(), s.end()) == s.end())
        << "poses arrive in order, each once";
    EXPECT_EQ(s.back(), seq) << "the last pose is always delivered";
  }
  const std::vector<uint64_t> slow = Seqs(slow_got);
  ::close(limited);
  EXPECT_GE(slow.size(), static_cast<size_t>(10 * published_s - 5));
  EXPECT_LE(slow.size(), static_cast<size_t>(10 * published_s + 6)) << "rate=10 over " << published_s << " s";
  EXPECT_GE(server_->stats().live_dropped, 1u) << "the client that stopped reading was dropped";
  ::close(stuck);
  ExpectHealthy("after the live stream");
  server_->Stop();  // before the hub (a local) goes
}

}  // namespace
}  // namespace handrig::serve
