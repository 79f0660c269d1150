# libFuzzer targets (clang only): configure a separate build folder with
#   CXX=clang++ cmake -S . -B build-fuzz -DSYMX_BUILD_FUZZERS=ON -DSYMX_BUILD_TESTS=OFF -DSYMX_BUILD_BENCHMARKS=OFF
# Each target is fuzz/<name>.cc with a seed corpus in fuzz/corpus/<name>/;
# scripts/fuzz.sh runs every target for a bounded time (CI: about 60 s each).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SYMX_BUILD_FUZZERS needs clang (libFuzzer): CXX=clang++")
endif()

# symx_add_fuzzer(NAME LIBS ...): fuzz/NAME.cc -> bin/fuzz_NAME
function(symx_add_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(fuzz_${name} ${name}.cc)
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS})
  target_compile_options(fuzz_${name} PRIVATE ${SYMX_WARNINGS} -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set_property(GLOBAL APPEND PROPERTY SYMX_FUZZ_TARGETS fuzz_${name})
endfunction()

# one fragment per fuzz target: fuzz/<name>.cmake calls symx_add_fuzzer
file(GLOB SYMX_FUZZ_FRAGMENTS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(fragment ${SYMX_FUZZ_FRAGMENTS})
  include(${fragment})
endforeach()

# every fuzz target and nothing else (scripts/fuzz.sh builds this one)
get_property(SYMX_FUZZ_TARGET_LIST GLOBAL PROPERTY SYMX_FUZZ_TARGETS)
add_custom_target(symx_fuzzers DEPENDS ${SYMX_FUZZ_TARGET_LIST})
