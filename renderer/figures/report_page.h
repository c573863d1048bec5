// The HTML page of `skinray report`: static HTML with inline CSS, no script and nothing from the
// network, so that it opens from disk anywhere and can be mailed or archived as a folder. The
// page is built from plain data (sections of paragraphs, images, tables and links); every text
// is escaped (renderer/figures/markup.h), since names in it come from the user's file.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace skinray {

struct ReportImage {
  std::string file;           // relative to the page (a file in the report's folder)
  std::string caption;        // shown under the image; also its alt text
  int width = 0, height = 0;  // pixels, for the layout before the image has loaded
  std::string link = {};      // a file the image links to (its full size); empty: none
};

struct ReportTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  // each as long as the header
  std::vector<bool> numeric;                   // per column: right-aligned (may be empty)
};

struct ReportLink {
  std::string file;  // relative to the page
  std::string text;
};

struct ReportSection {
  std::string heading;
  std::vector<std::string> paragraphs;
  std::vector<std::pair<std::string, std::string>> facts;  // label, value: a definition list
  std::vector<ReportImage> images;
  std::vector<ReportTable> tables;
  std::vector<ReportLink> links;
};

struct ReportPage {
  std::string title;
  std::vector<ReportSection> sections;
};

// The second line of every page (after the doctype): how a later run knows that a folder is a
// report it may replace.
inline constexpr std::string_view kReportMarker = "<!-- skinray report -->";

// The whole page: the doctype, kReportMarker, then the sections in order.
std::string report_html(const ReportPage& page);

}  // namespace skinray
