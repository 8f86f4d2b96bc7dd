# Tests of lcmtypes/ (the generated code after harden_decode.cmake).
stewart_add_test(test_lcmtypes LABELS unit SOURCES test_decode_hardening.cpp test_kinematic_params.cpp LIBS stewart_lcmtypes)
if(TARGET test_lcmtypes)
  # GCC 12 at -O3 warns "msg_hash may be used uninitialized" inside lcm-gen's own encode() (getHash) when a
  # TU encodes these types itself; seen with the unmodified generated headers too. A false positive.
  target_compile_options(test_lcmtypes PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
endif()
