find_package(GTest REQUIRED)
include(GoogleTest)

set(WAYFIND_SHARED_DIR ${PROJECT_SOURCE_DIR}/../shared)

# Unit tests: one executable per module, labelled "unit" (run under the sanitizers in CI).
function(wayfind_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE WAYFIND_SHARED_DIR="${WAYFIND_SHARED_DIR}"
                                             WAYFIND_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
  wayfind_warnings(${name})
  # WAYFIND_TEST_LOCK, when set, names a resource the tests may not share with others at once.
  set(lock)
  if(WAYFIND_TEST_LOCK)
    set(lock RESOURCE_LOCK ${WAYFIND_TEST_LOCK})
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS unit
                       ENVIRONMENT "WAYFIND_SCENE_DIR=${WAYFIND_SCENE_DIR_BUILD}" ${lock}
                       DISCOVERY_TIMEOUT 60)
endfunction()

wayfind_unit_test(sensors_test sensors_test.cc)
target_link_libraries(sensors_test PRIVATE wayfind::sensors)
wayfind_unit_test(oni_file_test oni_file_test.cc)
target_link_libraries(oni_file_test PRIVATE wayfind::sensors)

# OpenNI2's drivers (Dummy, OniFile) crashed once with another OpenNI2 process running
# beside them under ctest -j2: the tests that load them run one at a time.
set(WAYFIND_TEST_LOCK openni2)
wayfind_unit_test(sensors_hw_test sensors_hw_test.cc)
unset(WAYFIND_TEST_LOCK)
target_link_libraries(sensors_hw_test PRIVATE wayfind::sensors)

wayfind_unit_test(scenes_test scenes_test.cc)
target_link_libraries(scenes_test PRIVATE wayfind::scenes PkgConfig::ASSIMP)
add_dependencies(scenes_test wayfind_scene_data)

wayfind_unit_test(stack_test stack_test.cc)
target_link_libraries(stack_test PRIVATE wayfind::stack)

# The stack's stages one by one, on depth images ray-cast in the test (stack/src/stages.h).
wayfind_unit_test(stack_stages_test stack_stages_test.cc)
target_link_libraries(stack_stages_test PRIVATE wayfind::stack)
target_include_directories(stack_stages_test PRIVATE ${PROJECT_SOURCE_DIR}/stack/src)

wayfind_unit_test(feedback_test feedback_test.cc feedback_guide_test.cc feedback_belt_test.cc
                  feedback_audio_test.cc)
target_link_libraries(feedback_test PRIVATE wayfind::feedback)

wayfind_unit_test(sim_test sim_renderer_test.cc sim_noise_test.cc sim_imu_test.cc sim_world_test.cc
                  sim_realism_test.cc)
target_link_libraries(sim_test PRIVATE wayfind::sim wayfind::scenes)
add_dependencies(sim_test wayfind_scene_data)

# Dependency direction: stack/ and feedback/ never include sim/ or scenes/.
add_test(NAME dependency_direction
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.cmake)
add_test(NAME dependency_direction_catches_violation
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/bad_deps -P ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.cmake)
set_tests_properties(dependency_direction dependency_direction_catches_violation PROPERTIES LABELS unit)
set_tests_properties(dependency_direction_catches_violation PROPERTIES WILL_FAIL TRUE)

# The program, as a user runs it.
set(WF $<TARGET_FILE:wayfind>)
add_test(NAME cli_version COMMAND ${WF} --version)
set_tests_properties(cli_version PROPERTIES PASS_REGULAR_EXPRESSION "wayfind ${PROJECT_VERSION}")
add_test(NAME cli_help COMMAND ${WF} --help)
set_tests_properties(cli_help PROPERTIES PASS_REGULAR_EXPRESSION "scenes.*render")
add_test(NAME cli_help_word COMMAND ${WF} help)
set_tests_properties(cli_help_word PROPERTIES PASS_REGULAR_EXPRESSION "scenes.*render")
add_test(NAME cli_scenes_list COMMAND ${WF} scenes list)
add_test(NAME cli_scenes_list_scenarios COMMAND ${WF} scenes list --scenarios)
set_tests_properties(cli_scenes_list_scenarios PROPERTIES
                     PASS_REGULAR_EXPRESSION "^walk_corridor\nwalk_corridor_lino\n.*wheelchair_ramps\n$")
set_tests_properties(cli_scenes_list PROPERTIES PASS_REGULAR_EXPRESSION "stairs_down")
add_test(NAME cli_scenes_check_all COMMAND ${WF} scenes check all)
set_tests_properties(cli_scenes_check_all PROPERTIES PASS_REGULAR_EXPRESSION "stairs #[0-9]+: 5 steps down")
add_test(NAME cli_scenes_check_bad
         COMMAND ${CMAKE_COMMAND} -DCMD=${WF}$<SEMICOLON>scenes$<SEMICOLON>check$<SEMICOLON>${CMAKE_CURRENT_SOURCE_DIR}/fixtures/bad_width.yaml
                 -DEXPECT_CODE=1 -DEXPECT_ERR=bad_width.yaml:4:.*width -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
add_test(NAME cli_scenes_export
         COMMAND ${WF} scenes export stairs_up --obj ${CMAKE_CURRENT_BINARY_DIR}/stairs_up.obj)
set_tests_properties(cli_scenes_export PROPERTIES PASS_REGULAR_EXPRESSION "wrote .*stairs_up.obj")
add_test(NAME cli_unknown_subcommand
         COMMAND ${CMAKE_COMMAND} -DCMD=${WF}$<SEMICOLON>fly -DEXPECT_CODE=2 -DEXPECT_ERR=subcommand
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)

# Every source is clang-formatted (.clang-format at the top).
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  file(GLOB_RECURSE WAYFIND_FORMATTED CONFIGURE_DEPENDS
    ${PROJECT_SOURCE_DIR}/sensors/*.cc ${PROJECT_SOURCE_DIR}/sensors/*.h
    ${PROJECT_SOURCE_DIR}/scenes/*.cc ${PROJECT_SOURCE_DIR}/scenes/*.h
    ${PROJECT_SOURCE_DIR}/sim/*.cc ${PROJECT_SOURCE_DIR}/sim/*.h
    ${PROJECT_SOURCE_DIR}/stack/*.cc ${PROJECT_SOURCE_DIR}/stack/*.h
    ${PROJECT_SOURCE_DIR}/feedback/*.cc ${PROJECT_SOURCE_DIR}/feedback/*.h
    ${PROJECT_SOURCE_DIR}/apps/*.cc ${PROJECT_SOURCE_DIR}/apps/*.h
    ${PROJECT_SOURCE_DIR}/bench/*.cc ${PROJECT_SOURCE_DIR}/tests/*.cc ${PROJECT_SOURCE_DIR}/tests/*.h)
  add_test(NAME clang_format COMMAND ${CLANG_FORMAT} --dry-run --Werror ${WAYFIND_FORMATTED})
  set_tests_properties(clang_format PROPERTIES LABELS unit)
endif()

# Datasets: a kill -9 and a rerun give the same bytes as one uninterrupted run.
add_test(NAME dataset_resume_after_kill
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dataset_resume_test.sh ${WF} ${CMAKE_CURRENT_BINARY_DIR}/resume)
set_tests_properties(dataset_resume_after_kill PROPERTIES PASS_REGULAR_EXPRESSION "identical")
add_test(NAME cli_dataset_bad_shard
         COMMAND ${CMAKE_COMMAND} -DCMD=${WF}$<SEMICOLON>dataset$<SEMICOLON>all$<SEMICOLON>--out$<SEMICOLON>${CMAKE_CURRENT_BINARY_DIR}/x$<SEMICOLON>--shard$<SEMICOLON>3/2
                 -DEXPECT_CODE=2 -DEXPECT_ERR=shard -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)

# The stack on rendered scenes and real frames (links sim only here, in the tests).
wayfind_unit_test(stack_scenes_test stack_scenes_test.cc)
target_link_libraries(stack_scenes_test PRIVATE wayfind::stack wayfind::sim wayfind::scenes)
add_dependencies(stack_scenes_test wayfind_scene_data)

# Closed-loop scenario tests (simulator, stack, feedback, user or advisor).
wayfind_unit_test(guidance_score_test guidance_score_test.cc)
target_link_libraries(guidance_score_test PRIVATE wayfind_loop)
wayfind_unit_test(eval_metrics_test eval_metrics_test.cc)
target_link_libraries(eval_metrics_test PRIVATE wayfind_eval)
wayfind_unit_test(closed_loop_test closed_loop_test.cc)
target_link_libraries(closed_loop_test PRIVATE wayfind_loop)
add_dependencies(closed_loop_test wayfind_scene_data)
add_test(NAME cli_replay_dataset
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay_test.sh ${WF} ${CMAKE_CURRENT_BINARY_DIR}/replay)
set_tests_properties(cli_replay_dataset PROPERTIES PASS_REGULAR_EXPRESSION "replay ok")
add_test(NAME cli_eval_dataset
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/eval_test.sh ${WF} ${CMAKE_CURRENT_BINARY_DIR}/eval)
set_tests_properties(cli_eval_dataset PROPERTIES PASS_REGULAR_EXPRESSION "eval ok")
add_test(NAME cli_generalise
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/generalise_test.sh ${WF} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/generalise)
set_tests_properties(cli_generalise PROPERTIES PASS_REGULAR_EXPRESSION "generalise ok")
add_test(NAME cli_hostile_input
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hostile_input_test.sh ${WF}
                 ${CMAKE_CURRENT_BINARY_DIR}/hostile ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/hostile)
set_tests_properties(cli_hostile_input PROPERTIES RESOURCE_LOCK openni2)
set_tests_properties(cli_hostile_input PROPERTIES PASS_REGULAR_EXPRESSION "hostile input ok"
                     TIMEOUT 300)
add_test(NAME cli_dataset_camera
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/camera_override_test.sh ${WF}
                 ${CMAKE_CURRENT_BINARY_DIR}/camera_override)
set_tests_properties(cli_dataset_camera PROPERTIES PASS_REGULAR_EXPRESSION "OK")
add_test(NAME cli_run_tour COMMAND ${WF} run walk_tour --out ${CMAKE_CURRENT_BINARY_DIR}/run_tour)
set_tests_properties(cli_run_tour PROPERTIES PASS_REGULAR_EXPRESSION "0 collisions, 0 falls, goal reached")
# run's report in headless Chromium (skipped, exit 77, where no Chromium is installed).
add_test(NAME cli_report_in_browser
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.sh ${WF}
                 ${CMAKE_CURRENT_BINARY_DIR}/report_browser walk_t_junction)
add_test(NAME cli_wheelchair_report_in_browser
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.sh ${WF}
                 ${CMAKE_CURRENT_BINARY_DIR}/report_browser_chair wheelchair_obstacles)
set_tests_properties(cli_report_in_browser cli_wheelchair_report_in_browser
                     PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

wayfind_unit_test(live_test live_test.cc)
target_link_libraries(live_test PRIVATE wayfind_live)

# Live sensors: with OpenNI2 through its Dummy device; without it, the message that says so.
if(WAYFIND_HAVE_OPENNI2)
  add_test(NAME cli_live_dummy COMMAND ${WF} live --camera Dummy --frames 20)
  set_tests_properties(cli_live_dummy PROPERTIES PASS_REGULAR_EXPRESSION "20 frames in")
  add_test(NAME cli_live_record_replay
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/live_cli_test.sh ${WF} ${CMAKE_CURRENT_BINARY_DIR}/live)
  set_tests_properties(cli_live_record_replay PROPERTIES PASS_REGULAR_EXPRESSION "live ok")
  set_tests_properties(cli_live_dummy cli_live_record_replay PROPERTIES RESOURCE_LOCK openni2)
  add_test(NAME cli_live_no_camera
           COMMAND ${CMAKE_COMMAND} -DCMD=${WF}$<SEMICOLON>live$<SEMICOLON>--camera$<SEMICOLON>openni
                   -DEXPECT_CODE=3 -DEXPECT_ERR=no\ OpenNI2\ camera\ found -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
else()
  add_test(NAME cli_live_without_openni
           COMMAND ${CMAKE_COMMAND} -DCMD=${WF}$<SEMICOLON>live$<SEMICOLON>--camera$<SEMICOLON>openni
                   -DEXPECT_CODE=3 -DEXPECT_ERR=built\ without\ OpenNI2 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
  set_tests_properties(cli_live_without_openni PROPERTIES LABELS unit)
endif()

wayfind_unit_test(scene_families_test scene_families_test.cc)
target_link_libraries(scene_families_test PRIVATE wayfind::scenes wayfind::sim)
