# The workbench's tests, in two binaries:
#  - specula_gui_tests: headless (ImGui with no window, the session, the
#    background renderer); run anywhere.
#  - specula_gui_xtests: the real window under X (Xvfb in CI, Mesa llvmpipe),
#    CTest label `gui`: select with `ctest -L gui`, skip with `ctest -LE gui`.
find_package(GTest REQUIRED)
include(GoogleTest)

set(SPECULA_GUI_TEST_DEFS
  SPECULA_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SPECULA_BINARY="$<TARGET_FILE:specula>"
  SPECULA_MODELS_DIR="${SPECULA_MODELS_DIR}")

file(GLOB SPECULA_GUI_HEADLESS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gui_*_test.cpp)
# flags.cpp: the tooltip test checks the settings' flags against the CLI's table.
add_executable(specula_gui_tests ${SPECULA_GUI_HEADLESS_TESTS} ${CMAKE_CURRENT_SOURCE_DIR}/gui_test_util.cpp
  ${CMAKE_SOURCE_DIR}/tests/test_util.cpp ${CMAKE_SOURCE_DIR}/app/cli/flags.cpp
  ${CMAKE_SOURCE_DIR}/tests/animated_scene.cpp)
target_link_libraries(specula_gui_tests PRIVATE specula_gui GTest::gtest GTest::gtest_main)
target_compile_definitions(specula_gui_tests PRIVATE ${SPECULA_GUI_TEST_DEFS})
add_dependencies(specula_gui_tests specula)
gtest_discover_tests(specula_gui_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "OSG_NOTIFY_LEVEL=FATAL;OSG_FILE_PATH=${SPECULA_MODELS_DIR}")

file(GLOB SPECULA_GUI_X_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/x_*_test.cpp)
add_executable(specula_gui_xtests ${SPECULA_GUI_X_TESTS} ${CMAKE_CURRENT_SOURCE_DIR}/gui_test_util.cpp
  ${CMAKE_SOURCE_DIR}/tests/test_util.cpp ${CMAKE_SOURCE_DIR}/tests/animated_scene.cpp
  ${CMAKE_SOURCE_DIR}/tests/not_traced_cases.cpp ${CMAKE_SOURCE_DIR}/tests/normal_length_cases.cpp)
target_link_libraries(specula_gui_xtests PRIVATE specula_gui GTest::gtest GTest::gtest_main)
target_compile_definitions(specula_gui_xtests PRIVATE ${SPECULA_GUI_TEST_DEFS})
add_dependencies(specula_gui_xtests specula)
# One X window test at a time (RESOURCE_LOCK): they share one Xvfb display, and
# tests that move the pointer or read the screen back would see each other's
# windows; the headless tests still run beside them.
gtest_discover_tests(specula_gui_xtests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS gui RESOURCE_LOCK x_display
             ENVIRONMENT "OSG_NOTIFY_LEVEL=FATAL;OSG_FILE_PATH=${SPECULA_MODELS_DIR}")
