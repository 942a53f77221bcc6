find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB SPECULA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# app/cli/flags.cpp: the CLI's flag tables (plain data), read by cli_help_test.cpp.
add_executable(specula_tests ${SPECULA_TEST_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/test_util.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/animated_scene.cpp ${CMAKE_CURRENT_SOURCE_DIR}/not_traced_cases.cpp
  ${CMAKE_SOURCE_DIR}/app/cli/flags.cpp ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/scene_builder.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/normal_length_cases.cpp)
# osgText, osgFX, osgShadow, osgParticle: test scenes with what is not traced (not_traced_test.cpp), and
# the animation tests count the particles a pose leaves and build osgAnimation callbacks (the engine never
# links them).
pkg_check_modules(OSGEXTRA REQUIRED IMPORTED_TARGET openscenegraph-osgText openscenegraph-osgFX
  openscenegraph-osgShadow openscenegraph-osgParticle openscenegraph-osgAnimation)
target_link_libraries(specula_tests PRIVATE specula_core specula_eval GTest::gtest GTest::gtest_main
  PkgConfig::OSGEXTRA)
target_compile_definitions(specula_tests PRIVATE
  SPECULA_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SPECULA_BINARY="$<TARGET_FILE:specula>"
  SPECULA_MODELS_DIR="${SPECULA_MODELS_DIR}")
add_dependencies(specula_tests specula)

# The catalogue of bad inputs (tests/bad/README.md), generated at build time.
add_executable(specula_make_bad_inputs ${CMAKE_CURRENT_SOURCE_DIR}/bad/make_bad_inputs.cpp)
find_package(ZLIB REQUIRED)
target_link_libraries(specula_make_bad_inputs PRIVATE PkgConfig::OSG ZLIB::ZLIB)
set(SPECULA_BAD_INPUTS_DIR ${CMAKE_CURRENT_BINARY_DIR}/bad-inputs)
add_custom_command(OUTPUT ${SPECULA_BAD_INPUTS_DIR}/STAMP
  COMMAND ${CMAKE_COMMAND} -E env OSG_NOTIFY_LEVEL=FATAL "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/scripts/lsan.supp:print_suppressions=0"
          $<TARGET_FILE:specula_make_bad_inputs> ${SPECULA_BAD_INPUTS_DIR}
  DEPENDS specula_make_bad_inputs
  COMMENT "Generating the bad-input catalogue")
add_custom_target(specula_bad_inputs DEPENDS ${SPECULA_BAD_INPUTS_DIR}/STAMP)
add_dependencies(specula_tests specula_bad_inputs)
target_compile_definitions(specula_tests PRIVATE SPECULA_BAD_INPUTS_DIR="${SPECULA_BAD_INPUTS_DIR}")
# Whether `specula` has the workbench, for the tests of what the bare binary does.
target_compile_definitions(specula_tests PRIVATE SPECULA_TEST_HAVE_GUI=$<BOOL:${SPECULA_BUILD_GUI}>)
gtest_discover_tests(specula_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "OSG_NOTIFY_LEVEL=FATAL")

# The layer check (cmake/check_layers.cmake) passes on this tree and refuses an
# upward include: a base header including the renderer.
add_test(NAME Layers.SourceTreeFollowsTheLayers
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_SOURCE_DIR} -P ${CMAKE_SOURCE_DIR}/cmake/check_layers.cmake)
add_test(NAME Layers.UpwardIncludeIsRefused
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/layers/upward -P ${CMAKE_SOURCE_DIR}/cmake/check_layers.cmake)
set_tests_properties(Layers.UpwardIncludeIsRefused PROPERTIES
  PASS_REGULAR_EXPRESSION "core/base/climbs.h: #include \"core/render/tracer.h\" climbs out of core/base")

# scripts/mutants.sh's list of mutants names exactly the SPECULA_MUTANT hooks in the sources.
add_test(NAME Mutants.ListMatchesTheHooks COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/mutants.sh --check-list)
# ... and refuses OSG in a header the tracer compiles against, directly or
# through a project header that may include OSG.
add_test(NAME Layers.OsgInATracerHeaderIsRefused
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/layers/osg -P ${CMAKE_SOURCE_DIR}/cmake/check_layers.cmake)
set_tests_properties(Layers.OsgInATracerHeaderIsRefused PROPERTIES
  PASS_REGULAR_EXPRESSION "core/render/tracer.h: #include <osg/Node>: a header the tracer compiles against includes no OSG header")
add_test(NAME Layers.OsgThroughAnIncludeIsRefused
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/layers/osg-through -P ${CMAKE_SOURCE_DIR}/cmake/check_layers.cmake)
set_tests_properties(Layers.OsgThroughAnIncludeIsRefused PROPERTIES
  PASS_REGULAR_EXPRESSION "core/render/renderer.h: #include \"core/scene/extract.h\": a header the tracer compiles against includes only OSG-free headers")
# Whether the build has MPI (dist/), for the distributed runs' tests.
target_compile_definitions(specula_tests PRIVATE SPECULA_TEST_HAVE_MPI=$<BOOL:${SPECULA_HAVE_MPI}>)
