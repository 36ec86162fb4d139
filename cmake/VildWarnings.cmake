# Warnings for vild's own targets only (never via CMAKE_CXX_FLAGS, so dependencies stay quiet).
function(vild_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wimplicit-fallthrough -Wno-unused-parameter)
  if(VILD_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
