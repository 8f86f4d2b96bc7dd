# CPack: two Debian packages from the components of cmake/install.cmake (README.md, "Install and package").
#   stewart-calib      runtime: executables, bundled liblcm + Python modules, configs, jar, systemd unit
#   stewart-calib-dev  dev: headers, static libraries, CMake package, pkg-config file
# Dependencies on Debian's runtime libraries come from dpkg-shlibdeps over every ELF file of the package (the
# bundled liblcm.so.1 among them: it brings libglib2.0-0); python3 is named because the bundled LCM module is
# built for CPython 3.11 (the wheel's tag cp311).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME stewart-calib)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "stewart-calib")
set(CPACK_PACKAGE_CONTACT "stewart-calib maintainers <stewart-calib@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Stereo-vision kinematic calibration daemon for Stewart platforms")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS ${CMAKE_INSTALL_PREFIX}/${STEWART_INSTALL_PRIVATEDIR})
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME stewart-calib)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "python3 (>= 3.11), python3 (<< 3.12)")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SUGGESTS "default-jre-headless")
set(STEWART_PYTHON_FULLDIR ${CPACK_PACKAGING_INSTALL_PREFIX}/${STEWART_INSTALL_PYTHONDIR})
configure_file(${PROJECT_SOURCE_DIR}/packaging/debian/prerm.in ${CMAKE_BINARY_DIR}/packaging/debian/prerm @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_EXTRA ${CMAKE_BINARY_DIR}/packaging/debian/prerm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
set(CPACK_DEBIAN_DEV_PACKAGE_NAME stewart-calib-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SHLIBDEPS OFF)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "stewart-calib (= ${PROJECT_VERSION}), libeigen3-dev (>= 3.4), libyaml-cpp-dev, pkg-config")
set(CPACK_DEBIAN_DEV_PACKAGE_ARCHITECTURE amd64)
include(CPack)
