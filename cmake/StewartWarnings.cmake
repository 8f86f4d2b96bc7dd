# Warning and sanitizer flags shared by every target of the project.
# stewart_target_defaults(<target>) applies them; third-party headers come in
# through imported targets and are therefore treated as system headers.
add_library(stewart_build_flags INTERFACE)
target_compile_options(stewart_build_flags INTERFACE -Wall -Wextra -Wpedantic)
if(STEWART_WERROR)
  target_compile_options(stewart_build_flags INTERFACE -Werror)
endif()
if(STEWART_SANITIZE)
  # Every finding is fatal: ASan always aborts, -fno-sanitize-recover=all makes UBSan abort too (exit 1 of the
  # test, so ctest fails). Runtime options (scripts/test-sanitize) and the one scoped exemption: README.md, "Sanitizers and fuzzing".
  target_compile_options(stewart_build_flags INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
    # GCC 12 reports false -Wmaybe-uninitialized in libstdc++ (std::function, std::regex) under ASan.
    $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  target_link_options(stewart_build_flags INTERFACE -fsanitize=address,undefined)
endif()

function(stewart_target_defaults target)
  target_link_libraries(${target} PRIVATE stewart_build_flags)
endfunction()
