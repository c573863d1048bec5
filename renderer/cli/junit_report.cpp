#include "renderer/cli/junit_report.h"

#include <cstdio>

#include "renderer/figures/markup.h"

namespace skinray::cli {

namespace {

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
  const std::string name = markup_escape(suite);
  std::string xml = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites tests=\"" +
                    std::to_string(results.size()) + "\" failures=\"" + std::to_string(failures) +
                    "\" time=\"" + seconds(total) + "\">\n  <testsuite name=\"" + name +
                    "\" tests=\"" + std::to_string(results.size()) + "\" failures=\"" +
                    std::to_string(failures) + "\" errors=\"0\" skipped=\"0\" time=\"" +
                    seconds(total) + "\">\n";
  for (const CaseResult& r : results) {
    xml += "    <testcase classname=\"" + name + "\" name=\"" + markup_escape(r.name) +
           "\" time=\"" + seconds(r.seconds) + "\"";
    if (r.passed)
      xml += "/>\n";
    else
      xml += ">\n      <failure message=\"" + markup_escape(r.message) +
             "\" type=\"image mismatch\"/>\n    </testcase>\n";
  }
  return xml + "  </testsuite>\n</testsuites>\n";
}

}  // namespace skinray::cli
