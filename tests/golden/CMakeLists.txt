# Image-diff regression tests against the committed PNGs in tests/golden/{builtin,shared}, whose
# cases are the SPEC files builtin.json and shared.json (run by skinray check the same way).
# Regenerate on purpose: SKINRAY_UPDATE_GOLDENS=1 ctest --test-dir BUILD -L golden
# (see tests/golden/README.md).
skinray_add_test(golden_tests LABEL golden
  SOURCES golden_test.cpp golden_compare.cpp normal_mapped_model.cpp checker_quad_model.cpp
    readme_picture_test.cpp
  LIBS skinray_renderer PkgConfig::OIIO nlohmann_json::nlohmann_json)
# The README's picture runs the skinray command as the quickstart does.
add_dependencies(golden_tests skinray)
