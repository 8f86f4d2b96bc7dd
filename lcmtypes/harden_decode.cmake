# Run after lcm-gen (lcmtypes/CMakeLists.txt): makes the generated C++ decode() refuse impossible length
# fields instead of trusting them. lcm-gen 1.5.3 checks a string's length field only against the bytes
# left, then calls assign(p, len - 1): len <= 0 throws std::length_error ([R1] defect 1), and len = INT_MIN
# overflows (undefined; in practice assign(p, INT_MAX) reads 2 GB past the buffer: SIGSEGV, found by
# fuzz/fuzz_lcm_messages). A variable array is resized to its count field before anything is checked (a
# 200-byte images_t asked for 77 GB). Each string must have a length >= 1 (its terminating NUL) and each
# array at most one element per byte left: anything else is a truncated or corrupt message (-1).
# Usage: cmake -DFILES=a.hpp,b.hpp -P harden_decode.cmake
string(REPLACE "," ";" files "${FILES}")
foreach(f ${files})
  file(READ ${f} text)
  string(REGEX REPLACE "if\\(__([A-Za-z0-9_]+)_len__ > maxlen - pos\\) return -1;"
         "if(__\\1_len__ <= 0 || __\\1_len__ > maxlen - pos) return -1;  // harden_decode.cmake" text "${text}")
  string(REGEX REPLACE "this->([A-Za-z0-9_]+)\\.resize\\(this->([A-Za-z0-9_]+)\\);"
         "if(this->\\2 < 0 || this->\\2 > maxlen - pos) return -1;  // harden_decode.cmake\n        this->\\1.resize(this->\\2);"
         text "${text}")
  file(WRITE ${f} "${text}")
endforeach()
