# The browser harness (README.md here): three.js in headless Chromium against skinray pose.
# three.js comes from package-lock.json, installed by .ci/run into the build folder's
# npmbrowser/ (or by hand: npm ci in this folder); without it, Chromium or the model the tests
# skip (exit 77), saying so. Without WebGL2 they fail.
find_program(SKINRAY_NODE node)
set(browser_modules ${PROJECT_BINARY_DIR}/npmbrowser/node_modules
  ${CMAKE_CURRENT_SOURCE_DIR}/node_modules)

# skinray_add_browser_test(NAME ARGS...): normals_test.mjs with ARGS.
function(skinray_add_browser_test name)
  if(SKINRAY_NODE)
    set(command ${SKINRAY_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/normals_test.mjs
      --skinray $<TARGET_FILE:skinray> --work ${CMAKE_CURRENT_BINARY_DIR}/${name})
    foreach(folder ${browser_modules})
      list(APPEND command --modules ${folder})
    endforeach()
    add_test(NAME ${name} COMMAND ${command} ${ARGN})
  else()
    add_test(NAME ${name} COMMAND sh -c "echo 'skipped: node is not installed'; exit 77")
  endif()
  set_tests_properties(${name} PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 300)
endfunction()

# three.js's stock material (its skinning chunks) is skinray's blended method.
skinray_add_browser_test(browser_stock_arm
  --model ${PROJECT_SOURCE_DIR}/tests/data/compressed/arm.gltf --time 0.8 --method blended)
skinray_add_browser_test(browser_stock_cesiumman
  --model ${SKINRAY_SHARED_MODELS}/CesiumMan.glb --time 1.0 --method blended)
# skinray's exact normals in three.js (skinning/shaders/three_exact_normals.js on the baked file,
# bake --precision float) are skinray's exact method.
skinray_add_browser_test(browser_exact_arm
  --model ${PROJECT_SOURCE_DIR}/tests/data/compressed/arm.gltf --time 0.8 --method exact
  --material exact --bake float)
skinray_add_browser_test(browser_exact_cesiumman
  --model ${SKINRAY_SHARED_MODELS}/CesiumMan.glb --time 1.0 --method exact --material exact
  --bake float)
# The same with three.js's tangent path compiled (a flat normal map on the bumpy built-in arm,
# which has TANGENT): the normals stay exact.
skinray_add_browser_test(browser_exact_tangents_arm
  --scene arm --bumps 1 --time 0.8 --method exact --material exact_tangents)
# Frames per second of the stock material on 200 skinned clones of the arm: printed, not
# asserted (software rendering: CPU cost). Alone, so that other tests do not share its cores.
skinray_add_browser_test(browser_stock_fps
  --model ${PROJECT_SOURCE_DIR}/tests/data/compressed/arm.gltf --time 0.8 --fps 200)
# The exact material the same way (the ratio of the two is the closing note's figure).
skinray_add_browser_test(browser_exact_fps
  --model ${PROJECT_SOURCE_DIR}/tests/data/compressed/arm.gltf --time 0.8 --fps 200
  --material exact --bake float)
set_tests_properties(browser_stock_fps browser_exact_fps PROPERTIES RUN_SERIAL TRUE)
