#include "renderer/figures/report_page.h"

#include "renderer/figures/markup.h"

namespace skinray {

namespace {

constexpr const char* kStyle = R"(
body { font-family: "DejaVu Sans", sans-serif; margin: 24px; color: #222; background: #fff; }
h1 { font-size: 22px; } h2 { font-size: 17px; margin-top: 28px; border-bottom: 1px solid #ccc; }
dl { display: grid; grid-template-columns: max-content auto; gap: 2px 16px; }
dt { font-weight: bold; } dd { margin: 0; }
figure { display: inline-block; margin: 8px 16px 8px 0; vertical-align: top; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 13px; color: #555; }
table { border-collapse: collapse; font-size: 13px; }
th, td { padding: 3px 8px; border-bottom: 1px solid #e4e4e4; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
)";

void append_section(std::string& html, const ReportSection& section) {
  html += "<section>\n<h2>" + markup_escape(section.heading) + "</h2>\n";
  for (const std::string& paragraph : section.paragraphs)
    html += "<p>" + markup_escape(paragraph) + "</p>\n";
  if (!section.facts.empty()) {
    html += "<dl>\n";
    for (const auto& [label, value] : section.facts)
      html += "<dt>" + markup_escape(label) + "</dt><dd>" + markup_escape(value) + "</dd>\n";
    html += "</dl>\n";
  }
  for (const ReportImage& image : section.images) {
    html += "<figure>";
    if (!image.link.empty()) html += "<a href=\"" + markup_escape(image.link) + "\">";
    html += "<img src=\"" + markup_escape(image.file) + "\" alt=\"" + markup_escape(image.caption) +
            "\"";
    if (image.width > 0 && image.height > 0)
      html += " width=\"" + std::to_string(image.width) + "\" height=\"" +
              std::to_string(image.height) + "\"";
    html += ">";
    if (!image.link.empty()) html += "</a>";
    html += "<figcaption>" + markup_escape(image.caption) + "</figcaption></figure>\n";
  }
  for (const ReportTable& table : section.tables) {
    html += "<table>\n<tr>";
    for (const std::string& cell : table.header) html += "<th>" + markup_escape(cell) + "</th>";
    html += "</tr>\n";
    for (const std::vector<std::string>& row : table.rows) {
      html += "<tr>";
      for (std::size_t c = 0; c < row.size(); ++c) {
        const bool numeric = c < table.numeric.size() && table.numeric[c];
        html += numeric ? "<td class=\"num\">" : "<td>";
        html += markup_escape(row[c]) + "</td>";
      }
      html += "</tr>\n";
    }
    html += "</table>\n";
  }
  if (!section.links.empty()) {
    html += "<ul>\n";
    for (const ReportLink& link : section.links)
      html += "<li><a href=\"" + markup_escape(link.file) + "\">" + markup_escape(link.text) +
              "</a></li>\n";
    html += "</ul>\n";
  }
  html += "</section>\n";
}

}  // namespace

std::string report_html(const ReportPage& page) {
  std::string html = "<!DOCTYPE html>\n";
  html += kReportMarker;
  html += "\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
          markup_escape(page.title) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n";
  html += "<h1>" + markup_escape(page.title) + "</h1>\n";
  for (const ReportSection& section : page.sections) append_section(html, section);
  html += "</body>\n</html>\n";
  return html;
}

}  // namespace skinray
