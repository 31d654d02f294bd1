find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# One test executable per engine module: tests/<module>/*_test.cpp -> occ_test_<module>.
# Tests read files of the repository and fixtures they make under OCC_TEST_TMP, nothing else.
set(OCC_TEST_TMP ${CMAKE_BINARY_DIR}/test-tmp)
file(MAKE_DIRECTORY ${OCC_TEST_TMP})

# Registers a GoogleTest executable with CTest: one CTest test per test case, except in the
# sanitizer build, where the whole executable is one CTest test. An OpenImageIO-linked process
# takes about 0.8 s to start under ASan, which over 300 test cases was most of the sanitizer
# run; a failing case still fails its executable's test, with GoogleTest's report in the output.
# RUNS_OCC: the executable runs the occ binary (see occ_runs_binary).
function(occ_add_gtests target label)
  cmake_parse_arguments(ARG "RUNS_OCC" "TIMEOUT" "" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set(fixture "")
  if(ARG_RUNS_OCC)
    set(fixture FIXTURES_REQUIRED occ_binary)
  endif()
  if(OCC_SANITIZE)
    add_test(NAME ${target} COMMAND ${target})
    set_tests_properties(${target} PROPERTIES LABELS ${label} TIMEOUT 1500 ${fixture})
  else()
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS ${label} TIMEOUT ${ARG_TIMEOUT} ${fixture})
  endif()
endfunction()

# Tests that run the `occ` binary depend on it three ways: their target depends on the occ
# target (building the tests builds it), OCC_BINARY names it (only these targets get it, so a test
# elsewhere that runs occ does not compile until its module is listed below), and their CTest
# tests require the fixture occ_binary, whose setup test occ.binary fails when the binary is
# missing or does not run: the dependent tests then fail as not run, never skip or pass.
# tests/occ_command.hpp fails a test whose binary is missing too.
add_test(NAME occ.binary COMMAND occ --help)
set_tests_properties(occ.binary PROPERTIES FIXTURES_SETUP occ_binary LABELS cli TIMEOUT 60)
function(occ_runs_binary target)
  add_dependencies(${target} occ)
  target_compile_definitions(${target} PRIVATE OCC_BINARY="$<TARGET_FILE:occ>")
endfunction()
set(OCC_BINARY_TEST_MODULES io maps scene tour author)  # modules whose tests run occ
function(occ_tests module)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(occ_test_${module} ${srcs} ${CMAKE_CURRENT_SOURCE_DIR}/tbb_process.cpp)
  target_link_libraries(occ_test_${module} PRIVATE occ_${module} TBB::tbb GTest::gtest GTest::gtest_main)
  target_compile_definitions(occ_test_${module} PRIVATE
    OCC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" OCC_TEST_TMP="${OCC_TEST_TMP}")
  if(module IN_LIST OCC_BINARY_TEST_MODULES)
    occ_runs_binary(occ_test_${module})
    occ_add_gtests(occ_test_${module} ${module} RUNS_OCC)
  else()
    occ_add_gtests(occ_test_${module} ${module})
  endif()
endfunction()

foreach(m io diag geometry maps scene render tour play author)
  occ_tests(${m})
endforeach()
# The render tests measure accuracy against the synthetic scenes' exact radiance.
if(TARGET occ_test_render)
  target_link_libraries(occ_test_render PRIVATE occ_scene)
endif()
# The image module's tests write OpenEXR files of their own (a data window off the origin).
if(TARGET occ_test_io)
  target_link_libraries(occ_test_io PRIVATE OpenEXR::OpenEXR Imath::Imath)
endif()
# The tests that read or write images with OpenImageIO themselves (the engine's own code reaches
# it only through engine/io).
foreach(t occ_test_maps occ_test_render occ_test_play occ_test_tour occ_test_author)
  if(TARGET ${t})
    target_link_libraries(${t} PRIVATE OpenImageIO::OpenImageIO)
  endif()
endforeach()

# End-to-end: command-line behaviour and playback scripts (tests/cli, tests/tours).
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cmake)
foreach(t ${cli_tests})
  include(${t})
endforeach()

# The repository's rules (docs/architecture.md): module includes, third-party homes, file length,
# references outside the repository or to missing files, tracker numbers in comments. The
# self-test breaks each rule once in a small repository made at test time.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME repo.check
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/repo/check_repo.py ${PROJECT_SOURCE_DIR})
add_test(NAME repo.check_selftest
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/repo/check_repo_test.py)
set_tests_properties(repo.check repo.check_selftest PROPERTIES LABELS repo TIMEOUT 120)
