# Warnings are errors for sonarmap's own targets (not for the consumers of the installed package).
add_library(sonarmap_warnings INTERFACE)
target_compile_options(sonarmap_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Werror -Wshadow -Wnon-virtual-dtor -Wold-style-cast
  -Wcast-align -Woverloaded-virtual -Wnull-dereference -Wformat=2)

add_library(sonarmap_sanitizers INTERFACE)
if(SONARMAP_SANITIZE AND SONARMAP_TSAN)
  message(FATAL_ERROR "SONARMAP_SANITIZE (ASan + UBSan) and SONARMAP_TSAN cannot be combined")
endif()
if(SONARMAP_TSAN)
  target_compile_options(sonarmap_sanitizers INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(sonarmap_sanitizers INTERFACE -fsanitize=thread)
endif()
if(SONARMAP_SANITIZE)
  target_compile_options(sonarmap_sanitizers INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(sonarmap_sanitizers INTERFACE -fsanitize=address,undefined)
endif()

# Every sonarmap-built target links this pair.
function(sonarmap_target_defaults target)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:sonarmap_warnings>
                                          $<BUILD_INTERFACE:sonarmap_sanitizers>)
endfunction()
