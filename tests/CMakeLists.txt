# Catch2 2.13 tests, registered one TEST_CASE per ctest test via catch_discover_tests.
# stewart_add_test(<name> LABELS <labels> SOURCES <files> LIBS <libs>)
add_library(stewart_catch_main STATIC catch_main.cpp)
target_link_libraries(stewart_catch_main PUBLIC Catch2::Catch2)

# STEWART_TEST_LABELS (a list, empty = all): only tests carrying one of these labels are built and registered
# (the sanitizer build of scripts/test-sanitize builds "unit;sanitize" only).
set(STEWART_TEST_LABELS "" CACHE STRING "Build only the tests with one of these labels (empty: all)")

function(stewart_add_test name)
  # SERIAL: runs alone (wall-clock real-time tests that miss their deadlines next to a heavy test).
  # SANITIZE: also run under ASan + UBSan by scripts/test-sanitize (listed in sanitize-tests.regex; a second
  # ctest label would not survive catch_discover_tests' PROPERTIES). INCLUDES: extra include directories;
  # DEPENDS: executables the test runs (built first).
  cmake_parse_arguments(T "SERIAL;SANITIZE" "" "LABELS;SOURCES;LIBS;INCLUDES;DEPENDS" ${ARGN})
  if(T_SANITIZE)
    list(APPEND T_LABELS sanitize)  # for the STEWART_TEST_LABELS filter below only
  endif()
  if(STEWART_TEST_LABELS)
    set(wanted FALSE)
    foreach(label ${T_LABELS})
      if(label IN_LIST STEWART_TEST_LABELS)
        set(wanted TRUE)
      endif()
    endforeach()
    if(NOT wanted)
      return()
    endif()
  endif()
  list(REMOVE_ITEM T_LABELS sanitize)
  if(T_SANITIZE)
    set_property(GLOBAL APPEND PROPERTY STEWART_SANITIZE_TESTS ${name})
  endif()
  set(serial FALSE)
  if(T_SERIAL)
    set(serial TRUE)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE stewart_catch_main ${T_LIBS})
  if(T_INCLUDES)
    target_include_directories(${name} PRIVATE ${T_INCLUDES})
  endif()
  if(T_DEPENDS)
    add_dependencies(${name} ${T_DEPENDS})
  endif()
  target_compile_definitions(${name} PRIVATE
    STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}" STEWART_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  stewart_target_defaults(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  # A filter that matches no test case must fail, not pass silently (names with ; [ ] do that).
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES LABELS "${T_LABELS}" RUN_SERIAL ${serial}
                       FAIL_REGULAR_EXPRESSION "No test cases matched"
                       WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
endfunction()

foreach(dir common fixtures kinematics vision lcmtypes kit packaging daemon sim tools integration)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
# The Catch2 tests scripts/test-sanitize runs besides the unit tests (ctest -R of this file).
get_property(_sanitize_tests GLOBAL PROPERTY STEWART_SANITIZE_TESTS)
string(JOIN "|" _sanitize_rx ${_sanitize_tests})
file(WRITE ${CMAKE_BINARY_DIR}/sanitize-tests.regex "^(${_sanitize_rx}):")
