// A JUnit XML report of `skinray check` (one <testcase> per case), the format CI systems read.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "renderer/check_run.h"

namespace skinray::cli {

// <testsuites><testsuite name=SUITE tests= failures= time=><testcase classname=SUITE name=CASE
// time=>[<failure message=.../>]</testcase>...</testsuite></testsuites>, text escaped.
std::string junit_xml(const std::string& suite, const std::vector<CaseResult>& results);

}  // namespace skinray::cli
