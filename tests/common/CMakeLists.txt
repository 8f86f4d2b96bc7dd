stewart_add_test(test_common LABELS unit
  SOURCES
    test_atomic_file.cpp
    test_rig_wiring.cpp
  LIBS stewart_common)
