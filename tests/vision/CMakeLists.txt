# Tests of vision/. Module folders add their tests via tests/vision/<module>/CMakeLists.txt.
stewart_add_test(test_vision_common LABELS unit SOURCES test_grey_image.cpp test_image_header.cpp LIBS stewart_vision)
foreach(dir targets stereo)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
