# Run after lcm-gen on every generated C++ header (cmake -DHEADER=… -P harden_decode.cmake).
#
# LCM 1.5.3's generated _decodeNoHash() trusts the length fields it reads:
#  - a string length <= 0 reaches std::string::assign(p, len - 1): std::length_error for most values,
#    and for INT32_MIN an overflow to INT32_MAX that copies 2 GB past the buffer (a crash, not an
#    exception; found by tests/daemon/test_malformed_messages.cpp);
#  - a variable-array length reaches vector::resize() before the bytes are checked, so a 20-byte
#    message can ask for gigabytes.
# Both checks are added where lcm-gen reads the length; an LCM string is at least 1 byte (its NUL)
# and every array element at least 1 byte, so a length that cannot fit the remaining bytes is refused
# (decode returns -1) exactly as lcm-gen refuses a too-long one.
file(READ "${HEADER}" text)
string(REGEX REPLACE "if\\((__[A-Za-z0-9_]+) > maxlen - pos\\) return -1;"
       "if(\\1 <= 0 || \\1 > maxlen - pos) return -1;  /* hardened: stewart-calib lcmtypes/harden_decode.cmake */"
       text "${text}")
string(REGEX REPLACE "([ ]*)this->([A-Za-z0-9_]+)\\.resize\\(this->([A-Za-z0-9_]+)\\);"
       "\\1if(this->\\3 < 0 || this->\\3 > maxlen - pos) return -1;  /* hardened: see harden_decode.cmake */\n\\1this->\\2.resize(this->\\3);"
       text "${text}")
file(WRITE "${HEADER}" "${text}")
