# Tests of kit/: the C++ client over memq:// (in-process LCM), the Python module over memq:// too.
stewart_add_test(test_kit_controller_client LABELS unit SOURCES test_controller_client.cpp LIBS stewart_controller_kit)
if(TARGET test_kit_controller_client)
  # lcm-gen's encode(): GCC 12's false "msg_hash may be used uninitialized" (tests/lcmtypes/CMakeLists.txt).
  target_compile_options(test_kit_controller_client PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
endif()
if(NOT STEWART_TEST_LABELS OR "unit" IN_LIST STEWART_TEST_LABELS)
  add_test(NAME test_kit_python
           COMMAND ${STEWART_VENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/test_controller_client.py)
  set_tests_properties(test_kit_python PROPERTIES LABELS unit ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/lcmtypes/python:${PROJECT_SOURCE_DIR}/kit/python;STEWART_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
