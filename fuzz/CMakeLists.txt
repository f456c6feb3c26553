# libFuzzer targets, one per parser (fuzz/README.md). Configure with clang and
# -DSONARMAP_BUILD_FUZZERS=ON; scripts/fuzz.sh does that in build-fuzz, instrumenting the library with
# CMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined so coverage reaches the parsers.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SONARMAP_BUILD_FUZZERS needs clang (configure with CXX=clang++)")
endif()

# Keep in step with the targets scripts/fuzz.sh runs and the corpus folders fuzz/corpus/<name>/.
set(SONARMAP_FUZZ_TARGETS oculus aris didson png dataset config map_file learned_model)
foreach(target IN LISTS SONARMAP_FUZZ_TARGETS)
  set(name ${target}_fuzz)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE sonarmap::io)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  sonarmap_target_defaults(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()
add_custom_target(fuzzers)
foreach(target IN LISTS SONARMAP_FUZZ_TARGETS)
  add_dependencies(fuzzers ${target}_fuzz)
endforeach()
