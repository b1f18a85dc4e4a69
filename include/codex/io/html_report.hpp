// A self-contained HTML report page: one file with its style inline and relative links to the
// images and videos beside it, so the folder can be moved or served as it is. Text is escaped;
// the page records every local file it references, and html_local_references() lists those of any
// page, so a test can check that each exists.
//
//   HtmlReport page("codex-demo: spray_plant");
//   page.paragraph("...");
//   page.table({"", "success"}, {{"policy", "92 %"}});
//   page.image("goal.png", "goal pose");
//   page.video("videos/policy_success_trial03.mp4", "policy, a success", "videos/....png");
//   page.write("report.html");
#pragma once

#include <codex/atomic_file.hpp>
#include <codex/error.hpp>

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace codex::io {

inline std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

// The values of src="...", href="..." and poster="..." attributes that name local files (not http(s):, data:,
// mailto: or #fragments), unescaped, in order of appearance.
inline std::vector<std::string> html_local_references(std::string_view html) {
  std::vector<std::string> out;
  for (const std::string_view attribute :
       {std::string_view("src=\""), std::string_view("href=\""), std::string_view("poster=\"")}) {
    std::size_t at = 0;
    while ((at = html.find(attribute, at)) != std::string_view::npos) {
      const std::size_t begin = at + attribute.size(), end = html.find('"', begin);
      if (end == std::string_view::npos) break;
      std::string value(html.substr(begin, end - begin));
      at = end;
      for (const auto& [escaped, plain] :
           {std::pair<std::string, std::string>{"&quot;", "\""}, {"&#39;", "'"}, {"&lt;", "<"},
            {"&gt;", ">"}, {"&amp;", "&"}}) {
        std::size_t k = 0;
        while ((k = value.find(escaped, k)) != std::string::npos) {
          value.replace(k, escaped.size(), plain);
          k += plain.size();
        }
      }
      if (value.empty() || value.front() == '#' || value.rfind("http://", 0) == 0 ||
          value.rfind("https://", 0) == 0 || value.rfind("data:", 0) == 0 ||
          value.rfind("mailto:", 0) == 0)
        continue;
      out.push_back(value);
    }
  }
  return out;
}

class HtmlReport {
 public:
  explicit HtmlReport(std::string title) : title_(std::move(title)) {}

  void heading(std::string_view text, int level = 2) {
    if (level < 1 || level > 6) throw Error("HtmlReport: heading level must be in [1, 6]");
    const std::string h = "h" + std::to_string(level);
    body_ += "<" + h + ">" + html_escape(text) + "</" + h + ">\n";
  }
  void paragraph(std::string_view text) { body_ += "<p>" + html_escape(text) + "</p>\n"; }
  // A paragraph whose emphasis is the warning colour.
  void warning(std::string_view text) {
    body_ += "<p class=\"warning\"><strong>Warning:</strong> " + html_escape(text) + "</p>\n";
  }

  // Every row must have as many cells as the header. A cell may link to a local file.
  struct Cell {
    std::string text, link;
    Cell(const char* t) : text(t) {}
    Cell(std::string t, std::string l = {}) : text(std::move(t)), link(std::move(l)) {}
  };
  void table(const std::vector<std::string>& header, const std::vector<std::vector<Cell>>& rows) {
    body_ += "<table>\n<tr>";
    for (const auto& h : header) body_ += "<th>" + html_escape(h) + "</th>";
    body_ += "</tr>\n";
    for (std::size_t r = 0; r < rows.size(); ++r) {
      if (rows[r].size() != header.size())
        throw Error("HtmlReport: table row " + std::to_string(r) + " has " +
                    std::to_string(rows[r].size()) + " cells for " +
                    std::to_string(header.size()) + " columns");
      body_ += "<tr>";
      for (const auto& c : rows[r]) {
        body_ += "<td>";
        if (c.link.empty()) {
          body_ += html_escape(c.text);
        } else {
          body_ += "<a href=\"" + reference(c.link) + "\">" + html_escape(c.text) + "</a>";
        }
        body_ += "</td>";
      }
      body_ += "</tr>\n";
    }
    body_ += "</table>\n";
  }

  // Figures are laid out side by side inside a gallery (begin_gallery ... end_gallery) and one per
  // line outside it.
  void begin_gallery() { body_ += "<div class=\"gallery\">\n"; }
  void end_gallery() { body_ += "</div>\n"; }
  void image(const std::string& src, std::string_view caption) {
    body_ += "<figure><a href=\"" + reference(src) + "\"><img src=\"" + reference(src) +
             "\" alt=\"" + html_escape(caption) + "\"></a><figcaption>" + html_escape(caption) +
             "</figcaption></figure>\n";
  }
  void video(const std::string& src, std::string_view caption, const std::string& poster = {}) {
    body_ += "<figure><video controls preload=\"metadata\"";
    if (!poster.empty()) body_ += " poster=\"" + reference(poster) + "\"";
    body_ += "><source src=\"" + reference(src) + "\" type=\"video/mp4\"></video><figcaption>" +
             html_escape(caption) + " (<a href=\"" + reference(src) + "\">MP4</a>)</figcaption></figure>\n";
  }
  void link(const std::string& href, std::string_view text) {
    body_ += "<p><a href=\"" + reference(href) + "\">" + html_escape(text) + "</a></p>\n";
  }

  // The local files this page references (in order, with repeats).
  const std::vector<std::string>& referenced_files() const { return files_; }

  std::string str() const {
    return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
           html_escape(title_) +
           "</title>\n<style>\n"
           "body{font-family:system-ui,sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;"
           "color:#222}\n"
           "table{border-collapse:collapse;margin:1em 0}th,td{border:1px solid #ccc;"
           "padding:.3em .6em;text-align:left}th{background:#f2f2f2}\n"
           ".gallery{display:flex;flex-wrap:wrap;gap:1em}figure{margin:0}"
           "img,video{max-width:640px;width:100%;border:1px solid #ddd}\n"
           "figcaption{font-size:.9em;color:#555}.warning{color:#a40}\n"
           "</style>\n</head>\n<body>\n<h1>" +
           html_escape(title_) + "</h1>\n" + body_ + "</body>\n</html>\n";
  }

  void write(const std::filesystem::path& path) const { write_file_atomically(path, str()); }

 private:
  // A relative path (no scheme, not absolute): escaped, recorded.
  std::string reference(const std::string& path) {
    if (path.empty()) throw Error("HtmlReport: an empty file reference");
    if (path.front() == '/' || path.find("://") != std::string::npos)
      throw Error("HtmlReport: '" + path + "' is not a relative path (the report must stay "
                  "movable with its folder)");
    files_.push_back(path);
    return html_escape(path);
  }

  std::string title_, body_;
  std::vector<std::string> files_;
};

}  // namespace codex::io
