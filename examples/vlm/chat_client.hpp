// A client for the OpenAI-compatible chat-completions API (llama.cpp's llama-server, vLLM, Ollama,
// hosted APIs) over libcurl: text and PNG image parts (base64 data URLs), temperature and seed
// always sent (Ollama's temperature defaults to 1.0 otherwise), a request timeout, bounded retries
// with exponential backoff on transport errors, HTTP 429 and 5xx, and a limit on concurrent
// requests.
//
//   POST {base_url}/v1/chat/completions   (base_url may already end in /v1)
//   {"model", "temperature", "seed", "messages": [{"role": "user", "content": [parts]}],
//    "response_format": {"type": "json_object"}}      reply text: choices[0].message.content
#pragma once

#include <codex/error.hpp>
#include <codex/io/utf8.hpp>

#include <curl/curl.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <semaphore>
#include <string>
#include <thread>

namespace codex::vlm {

using json = nlohmann::json;

class VlmError : public Error {
 public:
  // `what` may quote a server's reply: it is kept as valid UTF-8.
  VlmError(const std::string& what, int http_status = 0)
      : Error("VLM: " + io::sanitize_utf8(what)), status_(http_status) {}
  int http_status() const { return status_; }

 private:
  int status_;
};

inline std::string base64_encode(std::string_view bytes) {
  static constexpr char table[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += {table[v >> 18], table[(v >> 12) & 63], table[(v >> 6) & 63], table[v & 63]};
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += {table[v >> 18], table[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += {table[v >> 18], table[(v >> 12) & 63], table[(v >> 6) & 63], '='};
  }
  return out;
}

// Content parts of a user message.
inline json text_part(const std::string& text) { return {{"type", "text"}, {"text", text}}; }
inline json png_part(std::string_view png_bytes) {
  return {{"type", "image_url"},
          {"image_url", {{"url", "data:image/png;base64," + base64_encode(png_bytes)}}}};
}

struct ChatOptions {
  std::string base_url = "http://127.0.0.1:8080";
  std::string model = "default";
  std::string api_key;  // sent as "Authorization: Bearer ..." when set
  double temperature = 0.0;
  int seed = 0;
  bool json_response = true;                  // ask for response_format json_object
  std::chrono::milliseconds timeout{120000};  // per attempt
  int max_attempts = 3;
  std::chrono::milliseconds backoff{500};  // doubled after every failed attempt
  int max_concurrent = 2;
  std::size_t max_response_bytes = 16u << 20;  // a longer reply is refused, not buffered
  // When set and true, requests in flight are aborted and no new attempt starts (Ctrl-C).
  const std::atomic<bool>* cancel = nullptr;

  // CODEX_VLM_URL, CODEX_VLM_MODEL, CODEX_VLM_API_KEY (or OPENAI_API_KEY) override the defaults.
  static ChatOptions from_environment() {
    ChatOptions o;
    if (const char* v = std::getenv("CODEX_VLM_URL")) o.base_url = v;
    if (const char* v = std::getenv("CODEX_VLM_MODEL")) o.model = v;
    if (const char* v = std::getenv("CODEX_VLM_API_KEY"))
      o.api_key = v;
    else if (const char* k = std::getenv("OPENAI_API_KEY"))
      o.api_key = k;
    return o;
  }
};

struct ChatReply {
  std::string content;
  int attempts = 0;
};

class ChatClient {
 public:
  explicit ChatClient(ChatOptions options)
      : options_(std::move(options)), slots_(std::max(1, options_.max_concurrent)) {
    if (options_.base_url.empty()) throw VlmError("ChatOptions::base_url is empty");
    if (options_.max_attempts < 1) throw VlmError("ChatOptions::max_attempts must be >= 1");
    if (options_.max_concurrent < 1) throw VlmError("ChatOptions::max_concurrent must be >= 1");
    if (options_.timeout.count() < 1) throw VlmError("ChatOptions::timeout must be >= 1 ms");
    if (options_.max_response_bytes < 1)
      throw VlmError("ChatOptions::max_response_bytes must be >= 1");
    static std::once_flag once;
    std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
    std::string base = options_.base_url;
    while (!base.empty() && base.back() == '/') base.pop_back();
    endpoint_ = base + (base.size() >= 3 && base.substr(base.size() - 3) == "/v1" ? "" : "/v1") +
                "/chat/completions";
  }

  const ChatOptions& options() const { return options_; }
  const std::string& endpoint() const { return endpoint_; }

  // The request body for one user message made of `parts`.
  json request_body(const json& parts) const {
    json body = {{"model", options_.model},
                 {"temperature", options_.temperature},
                 {"seed", options_.seed},
                 {"messages", json::array({{{"role", "user"}, {"content", parts}}})}};
    if (options_.json_response) body["response_format"] = {{"type", "json_object"}};
    return body;
  }

  // Sends one user message; returns the assistant's text. Thread-safe; at most max_concurrent run
  // at once. Throws VlmError once the attempts are used up, or at once for a non-retryable status.
  ChatReply complete(const json& parts) {
    const std::string body = request_body(parts).dump();
    slots_.acquire();
    struct Release {
      std::counting_semaphore<>& s;
      ~Release() { s.release(); }
    } release{slots_};
    std::string last_error;
    auto wait = options_.backoff;
    for (int attempt = 1; attempt <= options_.max_attempts; ++attempt) {
      if (attempt > 1) {
        // The backoff, in slices, so that a cancel is seen within 50 ms.
        for (auto left = wait; left.count() > 0 && !cancelled();
             left -= std::chrono::milliseconds(50))
          std::this_thread::sleep_for(std::min(left, std::chrono::milliseconds(50)));
        wait *= 2;
      }
      if (cancelled()) throw VlmError("cancelled (interrupted) before the reply");
      long status = 0;
      Response response{{}, options_.max_response_bytes, false};
      const CURLcode rc = post(body, response, status);
      if (response.too_large)
        throw VlmError("the reply from " + endpoint_ + " is larger than " +
                       std::to_string(options_.max_response_bytes) + " bytes; refused");
      if (rc == CURLE_ABORTED_BY_CALLBACK || cancelled())
        throw VlmError("cancelled (interrupted) before the reply");
      if (rc != CURLE_OK) {
        last_error = std::string("request failed: ") + curl_easy_strerror(rc);
        continue;  // transport errors and timeouts are retried
      }
      if (status == 429 || status >= 500) {
        last_error = "HTTP " + std::to_string(status) + ": " + io::sanitize_utf8(response.text, 200);
        continue;
      }
      if (status != 200)
        throw VlmError("HTTP " + std::to_string(status) + " from " + endpoint_ + ": " +
                           io::sanitize_utf8(response.text, 300),
                       static_cast<int>(status));
      try {
        const json reply = json::parse(response.text);
        const auto& content = reply.at("choices").at(0).at("message").at("content");
        if (!content.is_string()) throw VlmError("choices[0].message.content is not text");
        // Kept as valid UTF-8: it is quoted in failure texts and saved in goal.json.
        return {io::sanitize_utf8(content.get<std::string>()), attempt};
      } catch (const json::exception& e) {
        throw VlmError(std::string("the server's reply is not a chat completion: ") + e.what());
      }
    }
    throw VlmError(last_error + " (after " + std::to_string(options_.max_attempts) +
                   " attempts to " + endpoint_ + ")");
  }

  // Whether a server answers at base_url at all (any HTTP status counts, as some servers have no
  // /v1/models), within `timeout`; the reason when it does not. Lets a run fail before it renders
  // and retries every candidate against nothing.
  std::optional<std::string> unreachable(std::chrono::milliseconds timeout) const {
    CURL* curl = curl_easy_init();
    if (!curl) return "curl_easy_init failed";
    std::string base = endpoint_.substr(0, endpoint_.size() - std::string("/chat/completions").size());
    const std::string url = base + "/models";
    Response sink{{}, 1u << 20, false};
    curl_easy_setopt(curl, CURLOPT_URL, url.c_str());
    curl_easy_setopt(curl, CURLOPT_WRITEFUNCTION, &ChatClient::collect);
    curl_easy_setopt(curl, CURLOPT_WRITEDATA, &sink);
    curl_easy_setopt(curl, CURLOPT_TIMEOUT_MS, static_cast<long>(timeout.count()));
    curl_easy_setopt(curl, CURLOPT_CONNECTTIMEOUT_MS, static_cast<long>(timeout.count()));
    curl_easy_setopt(curl, CURLOPT_NOSIGNAL, 1L);
    const CURLcode rc = curl_easy_perform(curl);
    curl_easy_cleanup(curl);
    if (rc == CURLE_OK || rc == CURLE_WRITE_ERROR) return std::nullopt;
    return "no server answers at " + url + ": " + curl_easy_strerror(rc);
  }

 private:
  struct Response {
    std::string text;
    std::size_t limit;
    bool too_large;
  };
  static std::size_t collect(char* data, std::size_t size, std::size_t n, void* out) {
    auto* r = static_cast<Response*>(out);
    if (r->text.size() + size * n > r->limit) {
      r->too_large = true;
      return 0;  // makes curl stop with CURLE_WRITE_ERROR
    }
    r->text.append(data, size * n);
    return size * n;
  }
  static int progress(void* self, curl_off_t, curl_off_t, curl_off_t, curl_off_t) {
    return static_cast<const ChatClient*>(self)->cancelled() ? 1 : 0;
  }
  bool cancelled() const { return options_.cancel && options_.cancel->load(); }

  CURLcode post(const std::string& body, Response& response, long& status) const {
    CURL* curl = curl_easy_init();
    if (!curl) throw VlmError("curl_easy_init failed");
    curl_slist* headers = curl_slist_append(nullptr, "Content-Type: application/json");
    if (!options_.api_key.empty())
      headers = curl_slist_append(headers, ("Authorization: Bearer " + options_.api_key).c_str());
    curl_easy_setopt(curl, CURLOPT_URL, endpoint_.c_str());
    curl_easy_setopt(curl, CURLOPT_HTTPHEADER, headers);
    curl_easy_setopt(curl, CURLOPT_POSTFIELDS, body.c_str());
    curl_easy_setopt(curl, CURLOPT_POSTFIELDSIZE, static_cast<long>(body.size()));
    curl_easy_setopt(curl, CURLOPT_WRITEFUNCTION, &ChatClient::collect);
    curl_easy_setopt(curl, CURLOPT_WRITEDATA, &response);
    curl_easy_setopt(curl, CURLOPT_TIMEOUT_MS, static_cast<long>(options_.timeout.count()));
    curl_easy_setopt(curl, CURLOPT_CONNECTTIMEOUT_MS,
                     static_cast<long>(std::min<long>(10000, options_.timeout.count())));
    curl_easy_setopt(curl, CURLOPT_NOSIGNAL, 1L);  // thread-safe timeouts
    curl_easy_setopt(curl, CURLOPT_XFERINFOFUNCTION, &ChatClient::progress);
    curl_easy_setopt(curl, CURLOPT_XFERINFODATA, this);
    curl_easy_setopt(curl, CURLOPT_NOPROGRESS, 0L);
    const CURLcode rc = curl_easy_perform(curl);
    curl_easy_getinfo(curl, CURLINFO_RESPONSE_CODE, &status);
    curl_slist_free_all(headers);
    curl_easy_cleanup(curl);
    return rc;
  }

  ChatOptions options_;
  std::string endpoint_;
  std::counting_semaphore<> slots_;
};

}  // namespace codex::vlm
