// The editor's server against its neighbours (issue #23): a second server on its port, request
// bodies bounded whatever the transfer encoding, idle connections, deep and out-of-range JSON.
// clang-format off
#include "vmocap/editor/editor_server.h"  // first: Eigen must precede httplib (resolv.h's _res)
// clang-format on

#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "vmocap/core/error.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/editor/testing/editor_fixture.h"

namespace vmocap::editor {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using namespace test_support;  // NOLINT: the fixture and its helpers

// A raw connection, for requests httplib's client does not make (chunked, half-sent, no length).
class RawConnection {
 public:
  explicit RawConnection(int port) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
  }
  ~RawConnection() { ::close(fd_); }
  // True once the peer has closed the connection (a read returns 0 without waiting).
  bool Closed() const {
    char byte = 0;
    return ::recv(fd_, &byte, 1, MSG_DONTWAIT) == 0;
  }
  void Send(const std::string& data) { ::send(fd_, data.data(), data.size(), MSG_NOSIGNAL); }
  // Returns what arrives until the server closes, `stop` appears, or `timeout_s` passes.
  std::string Receive(int timeout_s, const std::string& stop = "\r\n\r\n{") {
    timeval timeout{timeout_s, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
    std::string got;
    char buffer[4096];
    ssize_t n = 0;
    while ((stop.empty() || got.find(stop) == std::string::npos) &&
           (n = ::recv(fd_, buffer, sizeof(buffer), 0)) > 0)
      got.append(buffer, static_cast<size_t>(n));
    return got;
  }

 private:
  int fd_;
};

TEST_F(EditorServerTest, ASecondServerOnTheSamePortIsRefusedNamingThePort) {
  Start();
  EditorOptions options;
  options.video = video_;
  options.keys = folder_ / "other.keys.json";
  options.port = server_->port();
  try {
    EditorServer second(options, runner_);
    ADD_FAILURE() << "a second server bound port " << options.port;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("port " + std::to_string(options.port)), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(Alive());
}

TEST_F(EditorServerTest, BodiesAreBoundedWhateverTheTransferEncoding) {
  Start(/*max_body_bytes=*/64 << 10);
  const std::string host = "Host: 127.0.0.1:" + std::to_string(server_->port()) + "\r\n";
  const std::string put =
      "PUT /api/autosave HTTP/1.1\r\n" + host + "Content-Type: application/json\r\n";
  const std::string body = "{\"keyframes\": [" + std::string(200 << 10, ' ') + "]}";  // valid
  auto chunked = [](const std::string& data) {
    std::ostringstream out;
    out << std::hex << data.size() << "\r\n" << data << "\r\n0\r\n\r\n";
    return out.str();
  };
  for (const std::string& request :
       {put + "Transfer-Encoding: chunked\r\n\r\n" + chunked(body), put + "\r\n" + body}) {
    RawConnection connection(server_->port());
    connection.Send(request);
    const std::string response = connection.Receive(8);
    EXPECT_NE(response.find("400 Bad Request"), std::string::npos) << response.substr(0, 200);
    EXPECT_NE(response.find("too large"), std::string::npos) << response.substr(0, 200);
  }
  RawConnection on_delete(server_->port());
  on_delete.Send("DELETE /api/autosave HTTP/1.1\r\n" + host + "Transfer-Encoding: chunked\r\n\r\n" +
                 chunked(body));
  EXPECT_NE(on_delete.Receive(10).find("unexpected request body"), std::string::npos);
  EXPECT_FALSE(fs::exists(folder_ / "keys.json.autosave"));
  RawConnection small(server_->port());
  small.Send(put + "Transfer-Encoding: chunked\r\n\r\n" + chunked(KeysBody({}, 1)));
  EXPECT_NE(small.Receive(10).find("200 OK"), std::string::npos);
  EXPECT_TRUE(Alive());
}

// 40 half-sent requests hold no worker for long: the server answers beside them (its old 8 workers
// and 10 s read timeout made that take 50 s, past the client's 10 s read timeout) and drops them
// itself.
TEST_F(EditorServerTest, IdleConnectionsNeitherStallTheServerNorStayOpen) {
  Start();
  std::vector<std::unique_ptr<RawConnection>> idle;
  for (int i = 0; i < 40; ++i) {
    idle.push_back(std::make_unique<RawConnection>(server_->port()));
    idle.back()->Send("PUT /api/keys HTTP/1.1\r\nHost: 127.0.0.1\r\n");  // and nothing more
  }
  EXPECT_TRUE(Alive());
  // The server closes the idle connection (recv returns 0) well before the socket's own 30 s.
  idle.front()->Receive(30, /*stop=*/"");
  EXPECT_TRUE(idle.front()->Closed());
}

// Deep nesting and 64-bit numbers in a PUT: 400 with a short message, nothing saved.
TEST_F(EditorServerTest, DeepJsonAndOutOfRangeFramesGet400AndNothingIsSaved) {
  Start(/*max_body_bytes=*/4 << 20);
  const int depth = 100000;
  const std::string deep = R"({"keyframes":[{"frame":0,"joints":{"neck":)" +
                           std::string(depth, '[') + std::string(depth, ']') + "}}]}";
  for (const std::string path : {"/api/keys", "/api/autosave"}) {
    auto r = PutJson(path, deep);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 400) << path;
    EXPECT_NE(r->body.find("nested deeper than 64"), std::string::npos) << r->body.substr(0, 200);
    EXPECT_LT(r->body.size(), 400u) << path;
  }
  for (const char* frame : {"4294967316", "2147483648", "18446744073709551616"}) {
    auto r = PutJson(
        "/api/keys",
        std::string(R"({"keyframes":[{"frame":)") + frame + R"(,"joints":{"neck":[10,10]}}]})");
    ASSERT_TRUE(r) << frame;
    EXPECT_EQ(r->status, 400) << frame;
    EXPECT_NE(r->body.find("keyframes[0].frame: expected an integer in 0..2147483647"),
              std::string::npos)
        << r->body;
  }
  auto version = PutJson("/api/keys", R"({"version":4294967297,"keyframes":[]})");
  ASSERT_TRUE(version);
  EXPECT_EQ(version->status, 400);
  EXPECT_NE(version->body.find("version: expected 1, got 4294967297"), std::string::npos)
      << version->body;
  EXPECT_FALSE(fs::exists(keys_));
  EXPECT_FALSE(fs::exists(folder_ / "keys.json.autosave"));
  EXPECT_TRUE(Alive());
}

}  // namespace
}  // namespace vmocap::editor
