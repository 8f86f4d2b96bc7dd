# kit/: the controller integration kit (kit/README.md) — a header-only C++ client over the kinematics library
# and the generated LCM types, and the Python module kit/python/stewart_calib.
add_library(stewart_controller_kit INTERFACE)
target_include_directories(stewart_controller_kit INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(stewart_controller_kit INTERFACE stewart_kinematics stewart_lcmtypes)
