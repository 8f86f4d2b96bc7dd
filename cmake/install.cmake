# Install rules and the Debian package, in one place (README.md, "Install and package"). Included at the end of
# the top CMakeLists.txt, after every folder has made its targets; no other CMakeLists.txt holds an install rule.
#
#   bin/                                  stewart-calibd, stewart-command, stewart, stewart-sim
#   include/stewart_calib/                kinematics/*.hpp, kit/*.hpp, stewart/*.hpp + bot_core/*.hpp (generated),
#                                         lcm/*.h* (the bundled LCM SDK's headers)
#   lib/libstewart_*.a                    the libraries of STEWART_INSTALL_LIBRARIES (static, PIC)
#   lib/stewart-calib/liblcm.so.1         the bundled LCM 1.5.3 (private directory: no clash with Debian's liblcm1)
#   lib/stewart-calib/python/             stewart/, bot_core/ (generated), stewart_calib/ (the kit), lcm/ (bundled)
#   lib/python3/dist-packages/stewart-calib.pth   puts that directory on Debian's python3 path
#   lib/cmake/stewart_calib/              find_package(stewart_calib CONFIG) -> stewart_calib::<library>
#   lib/pkgconfig/stewart_calib.pc
#   lib/systemd/system/stewart-calibd.service, libexec/stewart-calib/stewart-calibd-service
#   share/stewart-calib/config/           the configuration examples (config/)
#   share/java/stewart_lcmtypes.jar       the generated Java types for lcm-spy (when a JDK was found)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(STEWART_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/stewart_calib)
set(STEWART_INSTALL_PRIVATEDIR ${CMAKE_INSTALL_LIBDIR}/stewart-calib)
set(STEWART_INSTALL_PYTHONDIR ${STEWART_INSTALL_PRIVATEDIR}/python)
set(STEWART_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/stewart_calib)
set(STEWART_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/stewart-calib)

# Libraries a controller links: target and the folder of its headers (below the project root). Adding a library
# to the package is one line here; its headers keep their "folder/name.hpp" include path.
set(STEWART_INSTALL_LIBRARIES
  "stewart_common:common"
  "stewart_kinematics:kinematics"
  "stewart_lcmtypes:"
  "stewart_controller_kit:kit"
)
set(STEWART_INSTALL_PROGRAMS stewart-calibd stewart-command stewart stewart-sim)

# Executables find the bundled liblcm next to them, wherever the prefix is.
file(RELATIVE_PATH _bin_to_private /${CMAKE_INSTALL_BINDIR} /${STEWART_INSTALL_PRIVATEDIR})
foreach(t ${STEWART_INSTALL_PROGRAMS})
  if(TARGET ${t})
    set_target_properties(${t} PROPERTIES INSTALL_RPATH "$ORIGIN/${_bin_to_private}")
    install(TARGETS ${t} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
  endif()
endforeach()

# Build-tree include directories (the project root, build/lcmtypes) become the installed include root; the
# project's warning flags (stewart_build_flags, linked PRIVATE, so LINK_ONLY in a static library's interface) stay
# in the build tree.
function(stewart_export_usage target)
  foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
    get_target_property(dirs ${target} ${prop})
    set(wrapped "")
    if(NOT dirs)
      if(prop STREQUAL INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
        continue()
      endif()
      set(dirs "")
    endif()
    foreach(d ${dirs})
      if(d MATCHES "^\\$<")
        list(APPEND wrapped "${d}")
      else()
        list(APPEND wrapped "$<BUILD_INTERFACE:${d}>")
      endif()
    endforeach()
    if(prop STREQUAL INTERFACE_INCLUDE_DIRECTORIES)
      list(APPEND wrapped "$<INSTALL_INTERFACE:${STEWART_INSTALL_INCLUDEDIR}>")
    endif()
    set_property(TARGET ${target} PROPERTY ${prop} "${wrapped}")
  endforeach()
  get_target_property(libs ${target} INTERFACE_LINK_LIBRARIES)
  if(libs)
    list(TRANSFORM libs REPLACE "^\\$<LINK_ONLY:stewart_build_flags>$" "$<BUILD_INTERFACE:$<LINK_ONLY:stewart_build_flags>>")
    set_property(TARGET ${target} PROPERTY INTERFACE_LINK_LIBRARIES "${libs}")
  endif()
endfunction()

set(_export_targets "")
foreach(entry ${STEWART_INSTALL_LIBRARIES})
  string(REPLACE ":" ";" entry "${entry}")
  list(GET entry 0 t)
  stewart_export_usage(${t})
  get_target_property(type ${t} TYPE)
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    set_target_properties(${t} PROPERTIES POSITION_INDEPENDENT_CODE ON)  # a controller may be a shared library
  endif()
  list(APPEND _export_targets ${t})
  list(GET entry 1 dir)
  if(dir)
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/ DESTINATION ${STEWART_INSTALL_INCLUDEDIR}/${dir}
            COMPONENT dev FILES_MATCHING PATTERN "*.hpp")
  endif()
endforeach()
install(TARGETS ${_export_targets} EXPORT stewart_calib_targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)

# LCM: the project's SDK is the lcm 1.5.3 wheel of .venv (scripts/deps/requirements.txt; Debian's 1.3.1 lacks the
# fix for out-of-order fragments of large messages), so the package carries its shared library, headers and Python
# module (README.md says why). Installed, stewart_lcmtypes links stewart_calib::lcm, made by the package's config.
set_property(TARGET stewart_lcmtypes PROPERTY INTERFACE_LINK_LIBRARIES
             "$<BUILD_INTERFACE:lcm>;$<INSTALL_INTERFACE:stewart_calib::lcm>")
get_filename_component(_lcm_prefix ${STEWART_LCM_LIBDIR} DIRECTORY)
# The wheel holds three copies of the library (wheels have no symlinks): the SONAME file, and a link for linking.
install(FILES ${STEWART_LCM_LIBDIR}/liblcm.so.1 DESTINATION ${STEWART_INSTALL_PRIVATEDIR} COMPONENT runtime)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/packaging)
file(CREATE_LINK liblcm.so.1 ${CMAKE_BINARY_DIR}/packaging/liblcm.so SYMBOLIC)
install(FILES ${CMAKE_BINARY_DIR}/packaging/liblcm.so DESTINATION ${STEWART_INSTALL_PRIVATEDIR} COMPONENT dev)
install(DIRECTORY ${_lcm_prefix}/include/lcm DESTINATION ${STEWART_INSTALL_INCLUDEDIR} COMPONENT dev)
install(DIRECTORY ${_lcm_prefix}/lcm/ DESTINATION ${STEWART_INSTALL_PYTHONDIR}/lcm COMPONENT runtime
        PATTERN "__pycache__" EXCLUDE)
file(GLOB _lcm_license ${_lcm_prefix}/lcm-*.dist-info/licenses/COPYING)
install(FILES ${_lcm_license} DESTINATION ${CMAKE_INSTALL_DOCDIR}/lcm COMPONENT runtime)  # LGPL-2.1

# Generated types: C++ headers (dev), Python package (runtime), Java jar for lcm-spy (runtime).
install(DIRECTORY ${CMAKE_BINARY_DIR}/lcmtypes/stewart ${CMAKE_BINARY_DIR}/lcmtypes/bot_core
        DESTINATION ${STEWART_INSTALL_INCLUDEDIR} COMPONENT dev FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY ${CMAKE_BINARY_DIR}/lcmtypes/python/stewart ${CMAKE_BINARY_DIR}/lcmtypes/python/bot_core
        ${PROJECT_SOURCE_DIR}/kit/python/stewart_calib
        DESTINATION ${STEWART_INSTALL_PYTHONDIR} COMPONENT runtime FILES_MATCHING PATTERN "*.py")
if(STEWART_LCMTYPES_JAR)
  install(FILES ${STEWART_LCMTYPES_JAR} DESTINATION ${CMAKE_INSTALL_DATADIR}/java COMPONENT runtime)
endif()
# Debian's python3 reads .pth files in /usr/lib/python3/dist-packages; a relative line is relative to that folder.
file(RELATIVE_PATH _pth_line /${CMAKE_INSTALL_LIBDIR}/python3/dist-packages /${STEWART_INSTALL_PYTHONDIR})
file(WRITE ${CMAKE_BINARY_DIR}/packaging/stewart-calib.pth "${_pth_line}\n")
install(FILES ${CMAKE_BINARY_DIR}/packaging/stewart-calib.pth DESTINATION lib/python3/dist-packages
        COMPONENT runtime)

# Configuration examples, the systemd unit and its start script.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${STEWART_INSTALL_DATADIR}/config COMPONENT runtime)
# The unit names absolute paths: made at install time, for the prefix installed to (cpack: /usr).
install(CODE "
  set(CMAKE_INSTALL_FULL_LIBEXECDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBEXECDIR}\")
  set(CMAKE_INSTALL_FULL_DATADIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}\")
  configure_file(\"${PROJECT_SOURCE_DIR}/packaging/stewart-calibd.service.in\"
                 \"${CMAKE_BINARY_DIR}/packaging/stewart-calibd.service\" @ONLY)" COMPONENT runtime)
install(FILES ${CMAKE_BINARY_DIR}/packaging/stewart-calibd.service DESTINATION lib/systemd/system COMPONENT runtime)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/packaging/stewart-calibd-service
        DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/stewart-calib COMPONENT runtime)

# find_package(stewart_calib CONFIG) and pkg-config.
install(EXPORT stewart_calib_targets NAMESPACE stewart_calib:: FILE stewart_calibTargets.cmake
        DESTINATION ${STEWART_INSTALL_CMAKEDIR} COMPONENT dev)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/stewart_calibConfig.cmake.in
  ${CMAKE_BINARY_DIR}/packaging/stewart_calibConfig.cmake INSTALL_DESTINATION ${STEWART_INSTALL_CMAKEDIR}
  PATH_VARS STEWART_INSTALL_INCLUDEDIR STEWART_INSTALL_PRIVATEDIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/packaging/stewart_calibConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/packaging/stewart_calibConfig.cmake
              ${CMAKE_BINARY_DIR}/packaging/stewart_calibConfigVersion.cmake
        DESTINATION ${STEWART_INSTALL_CMAKEDIR} COMPONENT dev)
file(RELATIVE_PATH STEWART_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
configure_file(${PROJECT_SOURCE_DIR}/cmake/stewart_calib.pc.in ${CMAKE_BINARY_DIR}/packaging/stewart_calib.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/packaging/stewart_calib.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
        COMPONENT dev)

include(${PROJECT_SOURCE_DIR}/cmake/package.cmake)
