// The HTML report page: text is escaped, every local reference is recorded and found again in the
// page, and references that would break when the folder moves are refused.
#include <codex/io/html_report.hpp>

#include <gtest/gtest.h>

#include <algorithm>

namespace {

using codex::io::html_escape;
using codex::io::html_local_references;
using codex::io::HtmlReport;

TEST(HtmlReport, EscapesTextSoNoMarkupGetsThrough) {
  EXPECT_EQ(html_escape("<b>a & \"b\" 'c'</b>"),
            "&lt;b&gt;a &amp; &quot;b&quot; &#39;c&#39;&lt;/b&gt;");
  HtmlReport page("a <script> & co");
  page.paragraph("<img src=x onerror=alert(1)>");
  const std::string html = page.str();
  EXPECT_EQ(html.find("<script>"), std::string::npos);
  EXPECT_EQ(html.find("<img src=x"), std::string::npos);
  EXPECT_NE(html.find("<title>a &lt;script&gt; &amp; co</title>"), std::string::npos);
  EXPECT_TRUE(html_local_references(html).empty());
}

TEST(HtmlReport, EveryReferencedFileIsRecordedAndFoundInThePage) {
  HtmlReport page("run");
  page.table({"task", "success"}, {{HtmlReport::Cell("spray & plant", "spray&plant/report.html"),
                                    "92 %"}});
  page.begin_gallery();
  page.image("goal.png", "goal");
  page.video("videos/policy_success_trial03.mp4", "policy", "videos/policy_success_trial03.png");
  page.end_gallery();
  page.link("training.csv", "training curve data");
  std::vector<std::string> recorded = page.referenced_files(),
                           found = html_local_references(page.str());
  std::sort(recorded.begin(), recorded.end());
  std::sort(found.begin(), found.end());
  EXPECT_EQ(recorded, found);
  EXPECT_NE(std::find(found.begin(), found.end(), "spray&plant/report.html"), found.end())
      << "references are unescaped";
  // Remote and in-page links are not local files.
  EXPECT_TRUE(html_local_references("<a href=\"https://example.org\">x</a><a href=\"#t\">y</a>"
                                    "<img src=\"data:image/png;base64,AA\">")
                  .empty());
}

TEST(HtmlReport, BadInputIsRefusedByName) {
  HtmlReport page("run");
  const auto message = [](auto&& f) {
    try {
      f();
    } catch (const codex::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { page.image("/tmp/goal.png", "goal"); }).find("not a relative path"),
            std::string::npos);
  EXPECT_NE(message([&] { page.link("file:///etc/passwd", "x"); }).find("not a relative path"),
            std::string::npos);
  EXPECT_NE(message([&] { page.table({"a", "b"}, {{"1"}}); }).find("row 0 has 1 cells for 2"),
            std::string::npos);
  EXPECT_NE(message([&] { page.heading("x", 7); }).find("level"), std::string::npos);
}

}  // namespace
