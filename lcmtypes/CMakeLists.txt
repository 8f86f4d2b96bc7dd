# lcmtypes/: LCM message definitions -> generated code in build/lcmtypes/ (DESIGN.md, Messages):
#   C++ headers   build/lcmtypes/{bot_core,stewart}/*.hpp   (INTERFACE target stewart_lcmtypes)
#   Python        build/lcmtypes/python/{bot_core,stewart}/  (import with PYTHONPATH=build/lcmtypes/python)
#   Java jar      build/lcmtypes/stewart_lcmtypes.jar        (for lcm-spy; when a JDK is found)
find_package(lcm 1.5 REQUIRED)

set(_lcm_files
  bot_core_image_metadata_t.lcm
  bot_core_image_t.lcm
  bot_core_images_t.lcm
  stewart_leg_readings_t.lcm
  stewart_measured_pose_t.lcm
  stewart_camera_detections_t.lcm
  stewart_stereo_detections_t.lcm
  stewart_daemon_status_t.lcm
  stewart_pose_request_t.lcm
  stewart_schedule_status_t.lcm
  stewart_kinematic_params_t.lcm
  stewart_command_t.lcm
)
set(_out ${CMAKE_BINARY_DIR}/lcmtypes)
set(_abs_lcm "")
set(_cpp "")
set(_py "")
set(_java "")
foreach(f ${_lcm_files})
  list(APPEND _abs_lcm ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  string(REGEX REPLACE "^(bot_core|stewart)_(.*)\\.lcm$" "\\1" _pkg ${f})
  string(REGEX REPLACE "^(bot_core|stewart)_(.*)\\.lcm$" "\\2" _type ${f})
  list(APPEND _cpp ${_out}/${_pkg}/${_type}.hpp)
  list(APPEND _py ${_out}/python/${_pkg}/${_type}.py)
  list(APPEND _java ${_out}/java/${_pkg}/${_type}.java)
endforeach()

get_target_property(_lcm_gen lcm-gen IMPORTED_LOCATION_RELEASE)
# The C++ decoders are hardened right after generation (harden_decode.cmake says why).
set(_harden "")
foreach(h ${_cpp})
  list(APPEND _harden COMMAND ${CMAKE_COMMAND} -DHEADER=${h} -P ${CMAKE_CURRENT_SOURCE_DIR}/harden_decode.cmake)
endforeach()
add_custom_command(
  OUTPUT ${_cpp} ${_py} ${_java}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_out}/python ${_out}/java
  COMMAND ${_lcm_gen} --cpp --cpp-std c++11 --cpp-hpath ${_out}
                      --python --ppath ${_out}/python
                      --java --jpath ${_out}/java
                      ${_abs_lcm}
  ${_harden}
  DEPENDS ${_abs_lcm} ${CMAKE_CURRENT_SOURCE_DIR}/harden_decode.cmake
  COMMENT "lcm-gen: C++, Python and Java bindings of lcmtypes/*.lcm"
  VERBATIM)
add_custom_target(stewart_lcmtypes_gen ALL DEPENDS ${_cpp} ${_py} ${_java})

add_library(stewart_lcmtypes INTERFACE)
add_dependencies(stewart_lcmtypes stewart_lcmtypes_gen)
target_include_directories(stewart_lcmtypes SYSTEM INTERFACE ${_out})
target_link_libraries(stewart_lcmtypes INTERFACE lcm)
# liblcm.so lives in the venv's site-packages/lib: CMake puts that directory into the build-tree RPATH of
# everything linking it (cmake/install.cmake bundles the library and sets the installed RPATH).
get_target_property(_liblcm lcm IMPORTED_LOCATION_RELEASE)
get_filename_component(STEWART_LCM_LIBDIR ${_liblcm} DIRECTORY)
set(STEWART_LCM_LIBDIR ${STEWART_LCM_LIBDIR} CACHE INTERNAL "directory of liblcm.so")

# Java: the jar lcm-spy needs to decode our channels (scripts/lcm-spy puts it on the classpath).
find_package(Java COMPONENTS Development QUIET)
if(Java_FOUND)
  get_target_property(_lcm_jar lcm-java JAR_FILE)
  set(_jar ${_out}/stewart_lcmtypes.jar)
  add_custom_command(
    OUTPUT ${_jar}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${_out}/java-classes
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_out}/java-classes
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -source 8 -target 8 -cp ${_lcm_jar} -d ${_out}/java-classes ${_java}
    COMMAND ${Java_JAR_EXECUTABLE} cf ${_jar} -C ${_out}/java-classes .
    DEPENDS ${_java}
    COMMENT "javac + jar: build/lcmtypes/stewart_lcmtypes.jar"
    VERBATIM)
  add_custom_target(stewart_lcmtypes_jar ALL DEPENDS ${_jar})
  set(STEWART_LCMTYPES_JAR ${_jar} CACHE INTERNAL "jar of the generated Java types")
else()
  message(STATUS "lcmtypes: no JDK found, build/lcmtypes/stewart_lcmtypes.jar (for lcm-spy) is not built")
endif()
