include(GoogleTest)

# symx_add_test(NAME SOURCES... LIBS ...): one GoogleTest binary per unit
function(symx_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock)
  target_compile_options(${name} PRIVATE ${SYMX_WARNINGS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

symx_add_test(widowx_reach_test SOURCES widowx_reach_test.cc LIBS symx_envs)

# the trainer's tests (models/) are listed in their own file
include(${CMAKE_CURRENT_SOURCE_DIR}/trainer_tests.cmake OPTIONAL)
