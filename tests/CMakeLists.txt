find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB SPECULA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(specula_tests ${SPECULA_TEST_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/test_util.cpp)
target_link_libraries(specula_tests PRIVATE specula_core GTest::gtest GTest::gtest_main)
target_compile_definitions(specula_tests PRIVATE
  SPECULA_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SPECULA_BINARY="$<TARGET_FILE:specula>"
  SPECULA_MODELS_DIR="${CMAKE_SOURCE_DIR}/../shared/models")
add_dependencies(specula_tests specula)
gtest_discover_tests(specula_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "OSG_NOTIFY_LEVEL=FATAL")
