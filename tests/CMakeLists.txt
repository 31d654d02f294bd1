find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# One test executable per engine module: tests/<module>/*_test.cpp -> occ_test_<module>.
# OCC_TEST_DATA points at generated fixtures (never at ../shared).
set(OCC_TEST_TMP ${CMAKE_BINARY_DIR}/test-tmp)
file(MAKE_DIRECTORY ${OCC_TEST_TMP})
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
  gtest_discover_tests(occ_test_${module} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
endfunction()

foreach(m geometry maps scene render tour play)
  occ_tests(${m})
endforeach()
# The render tests measure accuracy against the synthetic scenes' exact radiance.
if(TARGET occ_test_render)
  target_link_libraries(occ_test_render PRIVATE occ_scene)
endif()

# End-to-end: command-line behaviour and playback scripts (tests/cli, tests/tours).
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cmake)
foreach(t ${cli_tests})
  include(${t})
endforeach()
