# Tests of packaging/: the service's start script (the .deb itself: scripts/test-install, as root).
if(NOT STEWART_TEST_LABELS OR "unit" IN_LIST STEWART_TEST_LABELS)
  add_test(NAME test_service_script COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_service_script.sh ${PROJECT_SOURCE_DIR})
  set_tests_properties(test_service_script PROPERTIES LABELS unit)
endif()
