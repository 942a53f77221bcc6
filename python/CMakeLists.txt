# The Python module `specula`: build/python/specula/ holds the compiled
# engine (_specula) and the pure-Python package beside it, importable with
# PYTHONPATH=build/python (docs/python.md).
set(SPECULA_PY_DIR ${CMAKE_BINARY_DIR}/python/specula)
pybind11_add_module(_specula MODULE src/module.cpp)
target_link_libraries(_specula PRIVATE specula_core specula_eval)
# The loader process is started from the `specula` executable (this
# process is python3); SPECULA_EXECUTABLE in the environment overrides it.
target_compile_definitions(_specula PRIVATE SPECULA_EXECUTABLE="$<TARGET_FILE:specula>")
set_target_properties(_specula PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SPECULA_PY_DIR})
add_dependencies(_specula specula)

file(GLOB SPECULA_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/specula/*.py)
set(SPECULA_PY_COPIES "")
foreach(src IN LISTS SPECULA_PY_SOURCES)
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${SPECULA_PY_DIR}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${SPECULA_PY_DIR}/${name}
    DEPENDS ${src})
  list(APPEND SPECULA_PY_COPIES ${SPECULA_PY_DIR}/${name})
endforeach()
add_custom_target(specula_python ALL DEPENDS _specula ${SPECULA_PY_COPIES})

if(SPECULA_BUILD_TESTS)
  # pytest (Debian's python3-pytest) over python/tests and examples/; one CTest
  # test per file so `ctest -R Python` runs them all and -j spreads them.
  file(GLOB SPECULA_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(t IN LISTS SPECULA_PY_TESTS)
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME Python.${name}
      COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
      WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
    set_tests_properties(Python.${name} PROPERTIES ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;SPECULA_BINARY=$<TARGET_FILE:specula>;SPECULA_SOURCE_DIR=${CMAKE_SOURCE_DIR};OSG_NOTIFY_LEVEL=FATAL;MPLBACKEND=Agg")
  endforeach()
endif()
