# Light tables and heuristics on hand-built skeletons: compiled from their own sources so they test this
# module alone, whatever state the rest of skeleton/ is in.
add_executable(lights_tests
  visibility_test.cpp light_table_test.cpp heuristics_test.cpp stability_test.cpp dynamic_test.cpp
  surfaces_test.cpp)
target_link_libraries(lights_tests PRIVATE skelgi_skeleton GTest::gtest_main skelgi_warnings)
gtest_discover_tests(lights_tests)

# The same on real scenes through the skeleton builder and the point queries of tools/skelgi.
add_executable(lights_scene_tests scene_test.cpp)
target_link_libraries(lights_scene_tests PRIVATE skelgi_pipeline GTest::gtest_main skelgi_warnings)
target_compile_definitions(lights_scene_tests PRIVATE SKELGI_SHARED_SCENES="${SKELGI_SHARED_SCENES}"
  SKELGI_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(lights_scene_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# `skelgi estimate` end to end: a run that prints JSON, and bad input that must exit 1 with its message.
if(TARGET skelgi)
  set(LIGHTS_POINTS ${CMAKE_CURRENT_SOURCE_DIR}/cornell_points.csv)
  add_test(NAME lights_estimate_json COMMAND skelgi estimate builtin:cornell --points ${LIGHTS_POINTS} --res 32 --json)
  set_tests_properties(lights_estimate_json PROPERTIES PASS_REGULAR_EXPRESSION "\"reflective\": {" TIMEOUT 120)
  # Runs "$0 estimate builtin:cornell --points $1 <bad options>" and passes when it exits 1 naming the problem.
  set(LIGHTS_EXPECT_FAIL [=[out=$("$0" estimate builtin:cornell --points "$1" $2 2>&1); rc=$?; echo "$out"; [ $rc -eq 1 ] && echo "$out" | grep -q -- "$3"]=])
  foreach(bad "heuristic|--heuristic sideways|--heuristic sideways: expected"
              "res|--res 12x|--res 12x: expected"
              "terms|--terms all|--terms all: expected")
    string(REPLACE "|" ";" parts "${bad}")
    list(GET parts 0 name)
    list(GET parts 1 options)
    list(GET parts 2 message)
    add_test(NAME lights_estimate_bad_${name} COMMAND sh -c "${LIGHTS_EXPECT_FAIL}" $<TARGET_FILE:skelgi> ${LIGHTS_POINTS} "${options}" "${message}")
    set_tests_properties(lights_estimate_bad_${name} PROPERTIES TIMEOUT 60)
  endforeach()
  add_test(NAME lights_estimate_missing_points COMMAND sh -c "${LIGHTS_EXPECT_FAIL}" $<TARGET_FILE:skelgi> ${CMAKE_CURRENT_SOURCE_DIR}/no-such.csv "" "no-such.csv")
  set_tests_properties(lights_estimate_missing_points PROPERTIES TIMEOUT 60)
endif()
