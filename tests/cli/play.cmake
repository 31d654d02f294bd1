# End-to-end tests of `occ play`: the demo walks, every step type with goldens (tests/tours/), and
# every failure message (a script that must fail, and does, with the right exit status and
# message, is a passing test). Run from the source tree so that messages name files as
# tests/tours/NAME.yaml:LINE:COLUMN.

set(_play_src ${PROJECT_SOURCE_DIR})
set(_play_out ${CMAKE_BINARY_DIR}/test-tmp/play)
set(_play_run ${PROJECT_SOURCE_DIR}/tests/tours/run.cmake)

# The demo maps (occ synth of the house, occ convert of the outdoor panoramas) are build outputs:
# make them once before any test that plays a demo tour.
add_test(NAME play.demo_maps
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target demo_maps)
set_tests_properties(play.demo_maps PROPERTIES FIXTURES_SETUP play_maps FIXTURES_REQUIRED occ_binary
                     LABELS play TIMEOUT 600)

# occ_play_test(NAME RC REGEX ARGS...): `occ play ARGS` must exit with RC and print REGEX.
function(occ_play_test name rc regex)
  string(REPLACE ";" "|" args "${ARGN}")
  add_test(NAME play.${name}
           COMMAND ${CMAKE_COMMAND} -DOCC=$<TARGET_FILE:occ> "-DARGS=${args}" -DEXPECT_RC=${rc}
                   -P ${_play_run}
           WORKING_DIRECTORY ${_play_src})
  set_tests_properties(play.${name} PROPERTIES FIXTURES_REQUIRED "play_maps;occ_binary" LABELS play
                       TIMEOUT 300)
  if(regex STREQUAL "")
    # Nothing may be printed: any line naming the script fails the test.
    set_tests_properties(play.${name} PROPERTIES FAIL_REGULAR_EXPRESSION "play-test: exit status;\\.yaml")
  else()
    set_tests_properties(play.${name} PROPERTIES PASS_REGULAR_EXPRESSION "${regex}"
                         FAIL_REGULAR_EXPRESSION "play-test: exit status")
  endif()
endfunction()

# The demo walks, as the README plays them (recording, contact sheet).
# (At quality fast to keep the suite quick; the README plays it at the script's balanced.)
occ_play_test(house_walk 0
  "tours/house/walk.yaml: [0-9]+ steps, 0 failed"
  tours/house/walk.yaml --out ${_play_out}/house --quality fast
  --contact-sheet ${_play_out}/house/contact-sheet.png)
occ_play_test(outdoors_walk 0
  "tours/outdoors/walk.yaml: [0-9]+ steps, 0 failed"
  tours/outdoors/walk.yaml --out ${_play_out}/outdoors --quality fast)

# Every step type, with goldens.
occ_play_test(steps 0
  "tests/tours/steps.yaml: 27 steps, 0 failed"
  tests/tours/steps.yaml --out ${_play_out}/steps --contact-sheet ${_play_out}/steps/sheet.png)
# Every failure message.
occ_play_test(quiet 1
  "^tests/tours/fail-expect.yaml:9:5: error: expect: expected node 'kitchen'"
  tests/tours/fail-expect.yaml --out ${_play_out}/quiet --quiet)
occ_play_test(fail_expect 1
  "tests/tours/fail-expect.yaml:9:5: error: expect: expected node 'kitchen'; saw study yaw -97.1 pitch 0.0 fov 90.0"
  tests/tours/fail-expect.yaml --out ${_play_out}/fail-expect)
occ_play_test(fail_pixel 1
  "tests/tours/fail-pixel.yaml:8:5: error: expect_pixel: expected pixel \\(80, 45\\) = \\[1, 0, 0\\] \\+- 0.01 \\(linear\\), saw \\[[-0-9.e, ]+\\] \\(off by [0-9.e-]+\\); hall yaw 0.0 pitch -80.0 fov 90.0"
  tests/tours/fail-pixel.yaml --out ${_play_out}/fail-pixel)
occ_play_test(fail_image 1
  "tests/tours/fail-image.yaml:9:5: error: expect_image: expected golden/hall.exr within RMSE 0.01, saw RMSE 0.[0-9]+ \\(difference image [^ ]*/fail-image/hall.diff.png, frame [^ ]*/fail-image/hall.actual.exr\\)"
  tests/tours/fail-image.yaml --out ${_play_out}/fail-image)
occ_play_test(fail_golden_missing 1
  "tests/tours/fail-golden-missing.yaml:7:5: error: expect_image: tests/tours/golden/no-such-golden.exr: no such file \\(write it with tools/update_goldens.sh\\)"
  tests/tours/fail-golden-missing.yaml --out ${_play_out}/fail-golden-missing)
occ_play_test(fail_follow 1
  "tests/tours/fail-follow.yaml:8:5: error: follow: node 'hall' has no hotspot 'to-kitchen'.*tests/tours/fail-follow.yaml: error: playback stopped after step 1 of 2"
  tests/tours/fail-follow.yaml --out ${_play_out}/fail-follow)
occ_play_test(fail_script 2
  "tests/tours/fail-script.yaml:5:10: error: quality: unknown quality 'balnced'.*tests/tours/fail-script.yaml:7:5: error: steps\\[0\\]: unknown step 'lok' \\(did you mean 'look'\\?\\).*tests/tours/fail-script.yaml:8:21: error: unknown key 'durration' in steps\\[1\\] \\(look\\) \\(did you mean 'duration'\\?\\).*tests/tours/fail-script.yaml:9:13: error: steps\\[2\\] \\(click\\) x: 200 is outside \\[0, 159\\].*tests/tours/fail-script.yaml:10:11: error: steps\\[3\\] \\(goto\\): the tour has no node 'kitchn' \\(did you mean 'kitchen'\\?\\).*tests/tours/fail-script.yaml:11:31: error: steps\\[4\\] \\(record\\).to: 'frames.png' needs exactly one frame number"
  tests/tours/fail-script.yaml)
occ_play_test(fail_yaml 2
  "tests/tours/fail-yaml.yaml:[0-9]+:[0-9]+: error: not valid YAML: "
  tests/tours/fail-yaml.yaml)
occ_play_test(fail_tour 1
  "tests/tours/no-such-tour.yaml: error: no such file"
  tests/tours/fail-tour.yaml)
occ_play_test(fail_map 1
  "tests/tours/broken/tour.yaml:8:10: error: node 'attic': map file 'maps/attic.exr' not found"
  tests/tours/fail-map.yaml)
occ_play_test(fail_no_script 2
  "tests/tours/none.yaml: error: no such file"
  tests/tours/none.yaml)
occ_play_test(fail_quality_option 2
  "occ play: --quality: .*(see 'occ play --help')"
  tests/tours/steps.yaml --quality ultra)
