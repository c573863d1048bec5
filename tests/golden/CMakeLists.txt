# Image-diff regression tests against the committed PNGs in tests/golden/{builtin,shared}.
# Regenerate on purpose: SKINRAY_UPDATE_GOLDENS=1 ctest --test-dir BUILD -L golden
# (see tests/golden/README.md).
skinray_add_test(golden_tests LABEL golden
  SOURCES golden_test.cpp golden_compare.cpp
  LIBS skinray_renderer)
