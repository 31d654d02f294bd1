# occ view (issue 7): the GL-free input tests, and the window end to end under Xvfb.
if(NOT TARGET occ_viewer_input)
  return()
endif()

file(GLOB viewer_test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/*_test.cpp)
add_executable(occ_test_viewer ${viewer_test_srcs})
target_link_libraries(occ_test_viewer PRIVATE occ_viewer_input GTest::gtest GTest::gtest_main)
target_compile_definitions(occ_test_viewer PRIVATE OCC_TEST_TMP="${OCC_TEST_TMP}")
gtest_discover_tests(occ_test_viewer DISCOVERY_TIMEOUT 60 PROPERTIES LABELS viewer)
