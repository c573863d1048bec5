#include "renderer/cli/junit_report.h"

#include <cstdio>

namespace skinray::cli {

namespace {

// Text for an XML attribute value: markup characters as entities, control characters (which
// XML 1.0 does not allow) as spaces.
std::string escaped(const std::string& text) {
  std::string out;
  for (const char ch : text) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += (static_cast<unsigned char>(ch) < 0x20 && ch != '\t') ? ' ' : ch;
    }
  }
  return out;
}

std::string seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", s);
  return text;
}

}  // namespace

std::string junit_xml(const std::string& suite, const std::vector<CaseResult>& results) {
  int failures = 0;
  double total = 0.0;
  for (const CaseResult& r : results) failures += r.passed ? 0 : 1, total += r.seconds;
  const std::string name = escaped(suite);
  std::string xml = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites tests=\"" +
                    std::to_string(results.size()) + "\" failures=\"" + std::to_string(failures) +
                    "\" time=\"" + seconds(total) + "\">\n  <testsuite name=\"" + name +
                    "\" tests=\"" + std::to_string(results.size()) + "\" failures=\"" +
                    std::to_string(failures) + "\" errors=\"0\" skipped=\"0\" time=\"" +
                    seconds(total) + "\">\n";
  for (const CaseResult& r : results) {
    xml += "    <testcase classname=\"" + name + "\" name=\"" + escaped(r.name) + "\" time=\"" +
           seconds(r.seconds) + "\"";
    if (r.passed)
      xml += "/>\n";
    else
      xml += ">\n      <failure message=\"" + escaped(r.message) +
             "\" type=\"image mismatch\"/>\n    </testcase>\n";
  }
  return xml + "  </testsuite>\n</testsuites>\n";
}

}  // namespace skinray::cli
