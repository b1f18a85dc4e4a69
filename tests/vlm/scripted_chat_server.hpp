// Test double: an OpenAI-compatible chat-completions server on loopback (HTTP/1.1, one thread per
// connection), started by the test itself. A script decides each reply (status, chat content or raw
// body, delay); every request body is kept for inspection, and the peak number of requests in
// flight is recorded.
#pragma once

#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace codex::testing {

struct ScriptedReply {
  ScriptedReply(int status_code, std::string chat_content, std::string raw = {},
                std::chrono::milliseconds wait = std::chrono::milliseconds(0))
      : status(status_code),
        content(std::move(chat_content)),
        raw_body(std::move(raw)),
        delay(wait) {}
  int status = 200;
  std::string content;   // becomes choices[0].message.content
  std::string raw_body;  // sent as is when not empty (for broken servers)
  std::chrono::milliseconds delay{0};
};

class ScriptedChatServer {
 public:
  using Script = std::function<ScriptedReply(const nlohmann::json& request, int index)>;

  explicit ScriptedChatServer(Script script) : script_(std::move(script)) {
    listener_ = ::socket(AF_INET, SOCK_STREAM, 0);
    int yes = 1;
    ::setsockopt(listener_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    if (::bind(listener_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0 ||
        ::listen(listener_, 16) != 0)
      throw std::runtime_error("cannot listen on loopback");
    socklen_t n = sizeof(a);
    ::getsockname(listener_, reinterpret_cast<sockaddr*>(&a), &n);
    port_ = ntohs(a.sin_port);
    acceptor_ = std::thread([this] { accept_loop(); });
  }
  ~ScriptedChatServer() {
    running_ = false;
    acceptor_.join();
    for (auto& t : workers_) t.join();
    ::close(listener_);
  }

  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  std::vector<nlohmann::json> requests() const {
    std::lock_guard l(m_);
    return requests_;
  }
  std::vector<std::string> paths() const {
    std::lock_guard l(m_);
    return paths_;
  }
  int peak_in_flight() const { return peak_; }

 private:
  void accept_loop() {
    while (running_) {
      pollfd p{listener_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      const int fd = ::accept(listener_, nullptr, nullptr);
      if (fd < 0) continue;
      std::lock_guard l(m_);
      workers_.emplace_back([this, fd] { serve(fd); });
    }
  }

  void serve(int fd) {
    std::string data;
    char buffer[65536];
    std::size_t header_end = std::string::npos, need = 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      const ssize_t n = ::recv(fd, buffer, sizeof(buffer), 0);
      if (n <= 0) break;
      data.append(buffer, static_cast<std::size_t>(n));
      if (header_end == std::string::npos &&
          (header_end = data.find("\r\n\r\n")) != std::string::npos) {
        const auto cl = data.find("Content-Length:");
        const auto cl2 = data.find("content-length:");
        const auto at = cl != std::string::npos ? cl : cl2;
        need = at == std::string::npos ? 0 : std::stoul(data.substr(at + 15));
      }
      if (header_end != std::string::npos && data.size() >= header_end + 4 + need) break;
    }
    if (header_end == std::string::npos) {
      ::close(fd);
      return;
    }
    const std::string path =
        data.substr(data.find(' ') + 1, data.find(' ', data.find(' ') + 1) - data.find(' ') - 1);
    const auto body = nlohmann::json::parse(data.substr(header_end + 4), nullptr, false);
    int index = 0;
    {
      std::lock_guard l(m_);
      index = static_cast<int>(requests_.size());
      requests_.push_back(body);
      paths_.push_back(path);
    }
    const int now = ++in_flight_;
    for (int seen = peak_; now > seen && !peak_.compare_exchange_weak(seen, now);) {
    }
    const ScriptedReply r = script_(body, index);
    std::this_thread::sleep_for(r.delay);
    --in_flight_;
    const std::string content =
        r.raw_body.empty()
            ? nlohmann::json({{"choices",
                               {{{"index", 0},
                                 {"message", {{"role", "assistant"}, {"content", r.content}}}}}}})
                  .dump()
            : r.raw_body;
    const std::string response = "HTTP/1.1 " + std::to_string(r.status) +
                                 " X\r\nContent-Type: application/json\r\n"
                                 "Content-Length: " +
                                 std::to_string(content.size()) + "\r\nConnection: close\r\n\r\n" +
                                 content;
    ::send(fd, response.data(), response.size(), MSG_NOSIGNAL);
    ::close(fd);
  }

  Script script_;
  int listener_ = -1, port_ = 0;
  std::atomic<bool> running_{true};
  std::atomic<int> in_flight_{0}, peak_{0};
  mutable std::mutex m_;
  std::vector<nlohmann::json> requests_;
  std::vector<std::string> paths_;
  std::thread acceptor_;
  std::vector<std::thread> workers_;
};

}  // namespace codex::testing
