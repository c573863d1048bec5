// The report page: every text from the user's file is escaped, the page carries its marker, and
// images, tables and links come out as written.
#include <gtest/gtest.h>

#include "renderer/figures/markup.h"
#include "renderer/figures/report_page.h"

namespace skinray {
namespace {

TEST(ReportPage, EscapesEveryText) {
  EXPECT_EQ(markup_escape("<b>\"Tom's\" & co</b>"),
            "&lt;b&gt;&quot;Tom&#39;s&quot; &amp; co&lt;/b&gt;");
  EXPECT_EQ(markup_escape("LeftForeArm"), "LeftForeArm");
  EXPECT_EQ(markup_escape(std::string("a\x01"
                                      "b\tc")),
            "a b\tc")
      << "no control characters (XML 1.0)";
}

TEST(ReportPage, HasTheMarkerAndTheSectionsInOrder) {
  ReportPage page;
  page.title = "skinray report: <evil>.glb";
  ReportSection joints;
  joints.heading = "Per joint";
  joints.tables.push_back(
      {{"joint", "p95"}, {{"<script>alert(1)</script>", "12.50"}}, {false, true}});
  ReportSection pictures;
  pictures.heading = "Stills";
  pictures.images.push_back({"compare.png", "a \"still\"", 640, 480});
  pictures.links.push_back({"stats.json", "statistics"});
  pictures.images.push_back({"close_up_1_elbow.png", "elbow", 200, 100, "close_up_1_elbow.png"});
  page.sections = {joints, pictures};
  const std::string html = report_html(page);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>\n", 0), 0u);
  EXPECT_NE(html.find(kReportMarker), std::string::npos);
  EXPECT_LT(html.find(kReportMarker), 256u);
  EXPECT_EQ(html.find("<evil>"), std::string::npos);
  EXPECT_EQ(html.find("<script>"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(html.find("<td class=\"num\">12.50</td>"), std::string::npos);
  EXPECT_NE(html.find("<img src=\"compare.png\" alt=\"a &quot;still&quot;\" width=\"640\" "
                      "height=\"480\">"),
            std::string::npos);
  EXPECT_NE(html.find("<a href=\"stats.json\">statistics</a>"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"close_up_1_elbow.png\"><img src=\"close_up_1_elbow.png\" "
                      "alt=\"elbow\" width=\"200\" height=\"100\"></a>"),
            std::string::npos)
      << "a thumbnail links to its image";
  EXPECT_LT(html.find("Per joint"), html.find("Stills"));
}

}  // namespace
}  // namespace skinray
