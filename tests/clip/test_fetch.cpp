// fetch-model's download path against an HTTP server on 127.0.0.1 run inside
// the test (CI has no network): fresh download, resume with Range, checksum
// failure, offline failure, reuse of a verified file.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <mutex>
#include <thread>

#include "clip_test_util.h"
#include "r3m/clip/fetch.h"

namespace r3m::clip {
namespace {

// A one-file HTTP/1.0 server: GET with optional "Range: bytes=N-".
class LocalServer {
 public:
  LocalServer(std::string body, bool honor_range) : body_(std::move(body)), honor_range_(honor_range) {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = 0;
    const int one = 1;
    ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(listen_fd_, 8) != 0)
      throw std::runtime_error("LocalServer: cannot listen on 127.0.0.1");
    socklen_t len = sizeof addr;
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] { serve(); });
  }
  ~LocalServer() {
    stop_ = true;
    thread_.join();
    ::close(listen_fd_);
  }
  std::string url(const std::string& path) const { return "http://127.0.0.1:" + std::to_string(port_) + path; }
  int requests() const { return requests_; }
  std::vector<std::string> range_headers() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return ranges_;
  }

 private:
  std::string body_;
  bool honor_range_;
  int listen_fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<int> requests_{0};
  mutable std::mutex mutex_;
  std::vector<std::string> ranges_;
  std::thread thread_;

  void serve() {
    while (!stop_) {
      pollfd p{listen_fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const int fd = ::accept(listen_fd_, nullptr, nullptr);
      if (fd < 0) continue;
      handle(fd);
      ::close(fd);
    }
  }

  static std::string read_request(int fd) {
    std::string request;
    char buf[1024];
    while (request.find("\r\n\r\n") == std::string::npos) {
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) break;
      request.append(buf, static_cast<size_t>(n));
    }
    return request;
  }

  void handle(int fd) {
    const std::string request = read_request(fd);
    ++requests_;
    size_t start = 0;
    const size_t range = request.find("Range: bytes=");
    if (range != std::string::npos) {
      const std::string value = request.substr(range + 13, request.find("\r\n", range) - range - 13);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ranges_.push_back(value);
      }
      if (honor_range_) start = std::stoul(value);
    }
    std::string head;
    if (start >= body_.size() && start > 0) {
      head = "HTTP/1.0 416 Range Not Satisfiable\r\nContent-Length: 0\r\n\r\n";
      send_all(fd, head);
      return;
    }
    if (start > 0) {
      head = "HTTP/1.0 206 Partial Content\r\nContent-Range: bytes " + std::to_string(start) + "-" +
             std::to_string(body_.size() - 1) + "/" + std::to_string(body_.size()) + "\r\n";
    } else {
      head = "HTTP/1.0 200 OK\r\n";
    }
    head += "Content-Length: " + std::to_string(body_.size() - start) + "\r\nConnection: close\r\n\r\n";
    send_all(fd, head);
    send_all(fd, body_.substr(start));
  }

  static void send_all(int fd, const std::string& data) {
    size_t sent = 0;
    while (sent < data.size()) {
      const ssize_t n = ::send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return;
      sent += static_cast<size_t>(n);
    }
  }
};

std::string fixture_body() {
  // The fixture: the first 300 KB of the shared vocabulary file.
  return test::read_file(test::vocab_path()).substr(0, 300000);
}

RemoteFile remote_for(const LocalServer& server, const std::string& body) {
  const std::string sha = sha256_hex(body);
  return {server.url("/" + sha + "/fixture.bin"), sha, "fixture.bin"};
}

TEST(ClipFetch, Sha256MatchesKnownDigests) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_file(test::vocab_path()), vocab_file().sha256);
}

TEST(ClipFetch, DownloadsVerifiesAndRenames) {
  const std::string body = fixture_body();
  LocalServer server(body, true);
  test::TempDir dir;
  uint64_t last_done = 0, last_total = 0;
  FetchOptions options;
  options.cache_dir = dir.path();
  options.progress = [&](const std::string&, uint64_t done, uint64_t total) {
    last_done = done;
    last_total = total;
  };
  const auto path = download_verified(remote_for(server, body), options);
  EXPECT_EQ(path, dir / "fixture.bin");
  EXPECT_EQ(test::read_file(path), body);
  EXPECT_FALSE(std::filesystem::exists(dir / "fixture.bin.part"));
  EXPECT_EQ(last_done, body.size());
  EXPECT_EQ(last_total, body.size());
}

TEST(ClipFetch, ResumesFromPartialFileWithRange) {
  const std::string body = fixture_body();
  LocalServer server(body, true);
  test::TempDir dir;
  test::write_file(dir / "fixture.bin.part", body.substr(0, 123456));
  FetchOptions options;
  options.cache_dir = dir.path();
  const auto path = download_verified(remote_for(server, body), options);
  EXPECT_EQ(test::read_file(path), body);
  ASSERT_EQ(server.range_headers().size(), 1u);
  EXPECT_EQ(server.range_headers()[0], "123456-");
}

TEST(ClipFetch, ServerIgnoringRangeStillGivesTheRightFile) {
  const std::string body = fixture_body();
  LocalServer server(body, false);
  test::TempDir dir;
  test::write_file(dir / "fixture.bin.part", body.substr(0, 1000));
  FetchOptions options;
  options.cache_dir = dir.path();
  EXPECT_EQ(test::read_file(download_verified(remote_for(server, body), options)), body);
}

TEST(ClipFetch, CompletePartialFileIsVerifiedAndKept) {
  const std::string body = fixture_body();
  LocalServer server(body, true);
  test::TempDir dir;
  test::write_file(dir / "fixture.bin.part", body);
  FetchOptions options;
  options.cache_dir = dir.path();
  EXPECT_EQ(test::read_file(download_verified(remote_for(server, body), options)), body);
}

TEST(ClipFetch, ChecksumMismatchFailsAndLeavesNothing) {
  const std::string body = fixture_body();
  LocalServer server(body, true);
  test::TempDir dir;
  RemoteFile remote = remote_for(server, body);
  remote.sha256 = sha256_hex("something else");
  FetchOptions options;
  options.cache_dir = dir.path();
  EXPECT_THROW(download_verified(remote, options), DownloadError);
  EXPECT_FALSE(std::filesystem::exists(dir / "fixture.bin"));
  EXPECT_FALSE(std::filesystem::exists(dir / "fixture.bin.part"));
}

TEST(ClipFetch, VerifiedFileIsNotDownloadedAgain) {
  const std::string body = fixture_body();
  LocalServer server(body, true);
  test::TempDir dir;
  test::write_file(dir / "fixture.bin", body);
  FetchOptions options;
  options.cache_dir = dir.path();
  download_verified(remote_for(server, body), options);
  EXPECT_EQ(server.requests(), 0);
}

TEST(ClipFetch, OfflineFailsWithOneClearError) {
  int port = 0;
  {
    LocalServer server("x", true);  // learn a free port, then close it
    port = std::stoi(server.url("").substr(17));
  }
  test::TempDir dir;
  FetchOptions options;
  options.cache_dir = dir.path();
  options.connect_timeout_s = 2;
  const RemoteFile remote{"http://127.0.0.1:" + std::to_string(port) + "/x/model.pt", sha256_hex("x"), "model.pt"};
  try {
    download_verified(remote, options);
    FAIL() << "download from a closed port succeeded";
  } catch (const DownloadError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot download"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "model.pt"));
  EXPECT_FALSE(std::filesystem::exists(dir / "model.pt.part"));
}

TEST(ClipFetch, KnownModelsCarryTheirDigestInTheUrl) {
  ASSERT_EQ(known_models().size(), 4u);
  for (const KnownModel& m : known_models())
    EXPECT_NE(m.weights.url.find("/" + m.weights.sha256 + "/"), std::string::npos) << m.name;
  EXPECT_THROW(fetch_model("RN50"), ConfigError);
}

}  // namespace
}  // namespace r3m::clip
