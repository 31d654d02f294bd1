# Robustness tests (docs/robustness.md): hostile YAML for every loader, truncated and
# corrupt maps, the memory budget, commands that must not overwrite their inputs nor leave
# partial or temporary files (also on SIGINT), and every input the fuzzers kept
# (tests/fuzz/regressions/<target>/*) replayed through its loader.
file(GLOB robustness_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/robustness/*_test.cpp)
if(robustness_srcs)
  add_executable(occ_test_robustness ${robustness_srcs})
  target_link_libraries(occ_test_robustness PRIVATE occ_play occ_scene GTest::gtest GTest::gtest_main)
  target_compile_definitions(occ_test_robustness PRIVATE
    OCC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" OCC_TEST_TMP="${OCC_TEST_TMP}")
  occ_runs_binary(occ_test_robustness)  # the command-level tests run it
  occ_add_gtests(occ_test_robustness robustness RUNS_OCC)
endif()
