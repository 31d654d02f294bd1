find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# One test executable per engine module: tests/<module>/*_test.cpp -> occ_test_<module>.
# OCC_TEST_DATA points at generated fixtures (never at ../shared).
set(OCC_TEST_TMP ${CMAKE_BINARY_DIR}/test-tmp)
file(MAKE_DIRECTORY ${OCC_TEST_TMP})

# Registers a GoogleTest executable with CTest: one CTest test per test case, except in the
# sanitizer build, where the whole executable is one CTest test. An OpenImageIO-linked process
# takes about 0.8 s to start under ASan, which over 300 test cases was most of the sanitizer
# run; a failing case still fails its executable's test, with GoogleTest's report in the output.
function(occ_add_gtests target label)
  cmake_parse_arguments(ARG "" "TIMEOUT" "" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  if(OCC_SANITIZE)
    add_test(NAME ${target} COMMAND ${target})
    set_tests_properties(${target} PROPERTIES LABELS ${label} TIMEOUT 1500)
  else()
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${label} TIMEOUT ${ARG_TIMEOUT})
  endif()
endfunction()
function(occ_tests module)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(occ_test_${module} ${srcs})
  target_link_libraries(occ_test_${module} PRIVATE occ_${module} GTest::gtest GTest::gtest_main)
  target_compile_definitions(occ_test_${module} PRIVATE
    OCC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" OCC_TEST_TMP="${OCC_TEST_TMP}"
    OCC_BINARY="$<TARGET_FILE:occ>")
  occ_add_gtests(occ_test_${module} ${module})
endfunction()

foreach(m io diag geometry maps scene render tour play)
  occ_tests(${m})
endforeach()
# The render tests measure accuracy against the synthetic scenes' exact radiance.
if(TARGET occ_test_render)
  target_link_libraries(occ_test_render PRIVATE occ_scene)
endif()
# The tests that read or write images with OpenImageIO themselves (the engine's own code reaches
# it only through engine/io).
foreach(t occ_test_maps occ_test_render occ_test_play)
  if(TARGET ${t})
    target_link_libraries(${t} PRIVATE OpenImageIO::OpenImageIO)
  endif()
endforeach()

# End-to-end: command-line behaviour and playback scripts (tests/cli, tests/tours).
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cmake)
foreach(t ${cli_tests})
  include(${t})
endforeach()
