# Example programs; each also runs as a small ctest smoke test.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)

function(gofresh_add_example name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE gofresh_dev CLI11::CLI11 nlohmann_json::nlohmann_json)
endfunction()

# Each pipeline program carries its presets (presets/<program>.json) in a generated header, so
# that it runs from anywhere; --preset FILE reads others.
function(gofresh_embed_presets program symbol)
  set(_json ${CMAKE_CURRENT_SOURCE_DIR}/presets/${program}.json)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_json})
  file(READ ${_json} GOFRESH_PRESETS_JSON)
  set(GOFRESH_PRESETS_SYMBOL ${symbol})
  configure_file(presets/presets.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/${program}_presets.hpp @ONLY)
  target_include_directories(${program} PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

# The pipeline programs' command line (harness/program_options.hpp), compiled once for the four.
add_library(gofresh_program_options STATIC harness/program_options.cpp)
target_link_libraries(gofresh_program_options PUBLIC gofresh_dev nlohmann_json::nlohmann_json
  PRIVATE CLI11::CLI11)

# A pipeline program: the harness's main over one environment.
function(gofresh_add_program name)
  gofresh_add_example(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE gofresh_program_options)
endfunction()

gofresh_add_example(quickstart quickstart.cpp)
gofresh_add_example(gofresh_minimal gofresh_minimal.cpp)
# The small examples include gofresh.hpp; they link the precompiled library (below).

gofresh_add_example(generate_dataset generate_dataset.cpp)
if(GOFRESH_HAS_MUJOCO)
  target_link_libraries(generate_dataset PRIVATE gofresh_mujoco)
  gofresh_add_program(pusher)
  target_link_libraries(pusher PRIVATE gofresh_mujoco)
  gofresh_embed_presets(pusher kPusherPresets)
  gofresh_add_program(walker)
  target_link_libraries(walker PRIVATE gofresh_mujoco)
  gofresh_embed_presets(walker kWalkerPresets)
  gofresh_add_program(pointmaze)
  target_link_libraries(pointmaze PRIVATE gofresh_mujoco)
  gofresh_embed_presets(pointmaze kPointMazePresets)
endif()
gofresh_add_example(dataset_info dataset_info.cpp)
gofresh_add_program(umaze)
gofresh_embed_presets(umaze kUMazePresets)
gofresh_add_example(custom_reachability_model custom_reachability_model.cpp)
gofresh_add_example(own_environment own_environment.cpp)
gofresh_add_example(memory_files memory_files.cpp)
gofresh_add_example(plan_with_memory plan_with_memory.cpp)
gofresh_add_example(custom_storage custom_storage.cpp)


if(GOFRESH_BUILD_TESTS)
  # Unit tests of the harness (examples/harness), beside the command-line runs below.
  find_package(Catch2 2.13 REQUIRED)
  add_executable(harness_test
    ${PROJECT_SOURCE_DIR}/tests/harness/run_config_test.cpp
    ${PROJECT_SOURCE_DIR}/tests/harness/presets_test.cpp
    ${PROJECT_SOURCE_DIR}/tests/harness/stage_cache_test.cpp
    ${PROJECT_SOURCE_DIR}/tests/harness/files_test.cpp
    ${PROJECT_SOURCE_DIR}/tests/harness/sweep_test.cpp)
  target_link_libraries(harness_test PRIVATE gofresh_dev Catch2::Catch2WithMain
    nlohmann_json::nlohmann_json)
  # One unity unit: the five sources share the harness's headers (tests/CMakeLists.txt).
  set_target_properties(harness_test PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  target_include_directories(harness_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(harness_test PRIVATE
    GOFRESH_PRESETS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/presets")
  add_test(NAME harness_test COMMAND harness_test --order lex --warn NoAssertions)

  set(_work ${CMAKE_CURRENT_BINARY_DIR}/smoke)
  add_test(NAME example_quickstart COMMAND quickstart)
  # The minimal pipeline with a tiny budget: 60 episodes, 2 RNet epochs, 2 policy epochs.
  add_test(NAME example_gofresh_minimal COMMAND gofresh_minimal 60 2 2)
  set_tests_properties(example_gofresh_minimal PROPERTIES
    PASS_REGULAR_EXPRESSION "room 4: final success [01]\\.[0-9]+.*overall: final success")
  # One topic each: a memory's files, planning with it, a storage of one's own.
  add_test(NAME example_memory_files COMMAND memory_files 60 2)
  set_tests_properties(example_memory_files PROPERTIES
    PASS_REGULAR_EXPRESSION "the loaded memory is the same.*exported")
  add_test(NAME example_plan_with_memory COMMAND plan_with_memory 60 2)
  set_tests_properties(example_plan_with_memory PROPERTIES
    PASS_REGULAR_EXPRESSION "nodes on the path:.*first waypoint: node [0-9]+")
  add_test(NAME example_custom_storage COMMAND custom_storage 60 2)
  set_tests_properties(example_custom_storage PROPERTIES
    PASS_REGULAR_EXPRESSION "the same graph as CSRGraph's: yes")
  # An environment of one's own through the whole pipeline, on a small budget.
  add_test(NAME example_own_environment COMMAND own_environment 60 5 1 2)
  set_tests_properties(example_own_environment PROPERTIES
    PASS_REGULAR_EXPRESSION "graph: [0-9]+ nodes, [0-9]+ edges, [0-9]+ far edges.*room right: final success [01]\\.[0-9]+.*overall: final success")
  # generate_dataset refuses a directory that is not empty: start from none.
  add_test(NAME example_generate_dataset_clean
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${_work}/umaze ${_work}/pusher ${_work}/walker)
  set_tests_properties(example_generate_dataset_clean PROPERTIES FIXTURES_SETUP datasets_clean)
  add_test(NAME example_generate_dataset
    COMMAND generate_dataset --env umaze --episodes 20 --length 50 --seed 3 --out ${_work}/umaze)
  set_tests_properties(example_generate_dataset PROPERTIES FIXTURES_SETUP umaze_data
    FIXTURES_REQUIRED datasets_clean)
  if(GOFRESH_HAS_MUJOCO)
    add_test(NAME example_generate_dataset_pusher
      COMMAND generate_dataset --env pusher --episodes 8 --length 50 --out ${_work}/pusher)
    set_tests_properties(example_generate_dataset_pusher PROPERTIES
      FIXTURES_REQUIRED datasets_clean PASS_REGULAR_EXPRESSION "8 episodes, 400 transitions")
    add_test(NAME example_generate_dataset_walker
      COMMAND generate_dataset --env walker --episodes 4 --length 50 --out ${_work}/walker)
    set_tests_properties(example_generate_dataset_walker PROPERTIES FIXTURES_REQUIRED datasets_clean
      PASS_REGULAR_EXPRESSION "coverage lie_back .*coverage arabesque")
    # The OGBench layout with the walker's qpos / qvel, read back by dataset_info.
    add_test(NAME example_generate_dataset_walker_ogbench
      COMMAND generate_dataset --env walker --episodes 3 --length 20 --format ogbench
        --out ${_work}/walker_ogbench.npz)
    set_tests_properties(example_generate_dataset_walker_ogbench PROPERTIES
      FIXTURES_SETUP walker_ogbench)
    add_test(NAME example_dataset_info_walker_ogbench
      COMMAND dataset_info ${_work}/walker_ogbench.npz)
    set_tests_properties(example_dataset_info_walker_ogbench PROPERTIES
      FIXTURES_REQUIRED walker_ogbench
      PASS_REGULAR_EXPRESSION "\"episodes\": 3.*\"sim_dim\": 18")
    # OGBench's PointMaze data and their validation file, with qpos / qvel.
    add_test(NAME example_generate_dataset_pointmaze
      COMMAND generate_dataset --env pointmaze --maze teleport --dataset navigate --episodes 20
        --length 100 --format ogbench --out ${_work}/pointmaze/pointmaze-teleport-navigate-v0.npz)
    set_tests_properties(example_generate_dataset_pointmaze PROPERTIES
      FIXTURES_SETUP pointmaze_ogbench FIXTURES_REQUIRED datasets_clean
      PASS_REGULAR_EXPRESSION "wrote 2 validation episodes.*20 episodes, 2000 transitions")
    add_test(NAME example_dataset_info_pointmaze
      COMMAND dataset_info ${_work}/pointmaze/pointmaze-teleport-navigate-v0-val.npz)
    set_tests_properties(example_dataset_info_pointmaze PROPERTIES
      FIXTURES_REQUIRED pointmaze_ogbench
      PASS_REGULAR_EXPRESSION "\"episodes\": 2,.*\"obs_dim\": 2.*\"sim_dim\": 4")
    # The MuJoCo pipelines on their tiny presets; each prints its own summary line.
    set(_walker_output "final success [01]\\.[0-9]+  distance [0-9.]+  \\([0-9]+ episodes\\)")
    set(_pusher_output "puck distance 0\\.[0-9]+  average 0\\.[0-9]+")
    set(_pointmaze_output "task 5  success [01]\\.[0-9]+  final distance [0-9.]+  \\(2 episodes\\)")
    foreach(program walker pusher pointmaze)
      foreach(method gofresh her)
        add_test(NAME example_${program}_tiny_${method} COMMAND ${program} --preset tiny --seed 1
          --method ${method} --out ${_work}/${program}_pipeline)
        set_tests_properties(example_${program}_tiny_${method} PROPERTIES
          RESOURCE_LOCK ${program}_pipeline PASS_REGULAR_EXPRESSION "${_${program}_output}")
      endforeach()
    endforeach()
    # Every shipped sweep file plans with its program (a dry run starts no job).
    file(GLOB _sweep_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sweeps/*.json)
    foreach(_sweep ${_sweep_files})
      get_filename_component(_sweep_name ${_sweep} NAME_WE)
      string(REGEX REPLACE "_.*" "" _sweep_program ${_sweep_name})
      add_test(NAME example_sweep_plans_${_sweep_name}
        COMMAND ${_sweep_program} sweep ${_sweep} --out ${_work}/sweep_plans/${_sweep_name}
          --launcher slurm --dry-run)
      set_tests_properties(example_sweep_plans_${_sweep_name} PROPERTIES
        PASS_REGULAR_EXPRESSION "[0-9]+ jobs in")
    endforeach()
    # The pictures of a PointMaze run: the memory over the maze's walls, and one planned episode
    # for each of the 5 tasks with the 5 goals.
    add_test(NAME example_pointmaze_pictures COMMAND sh -c
      "grep -q 'graph memory: [0-9]* nodes' graph.svg && grep -q \"fill='#555'\" graph.svg && \
       grep -q 'task 5: ' gofresh/planner.svg && \
       test $(grep -o 'stroke=.red.' gofresh/planner.svg | wc -l) -eq 5"
      WORKING_DIRECTORY ${_work}/pointmaze_pipeline)
    set_tests_properties(example_pointmaze_pictures PROPERTIES
      DEPENDS example_pointmaze_tiny_gofresh RESOURCE_LOCK pointmaze_pipeline)
    # The large maze on random data; OGBench's own layout read with --data in the teleport maze.
    add_test(NAME example_pointmaze_tiny_large_random COMMAND pointmaze --preset tiny
      --set data.layout=large --set data.collection=random --out ${_work}/pointmaze_large)
    set_tests_properties(example_pointmaze_tiny_large_random PROPERTIES
      PASS_REGULAR_EXPRESSION "${_pointmaze_output}")
    add_test(NAME example_pointmaze_tiny_ogbench_file COMMAND pointmaze --preset tiny
      --set data.layout=teleport --data ${_work}/pointmaze/pointmaze-teleport-navigate-v0.npz
      --out ${_work}/pointmaze_file)
    set_tests_properties(example_pointmaze_tiny_ogbench_file PROPERTIES
      FIXTURES_REQUIRED pointmaze_ogbench PASS_REGULAR_EXPRESSION "${_pointmaze_output}")
  endif()
  add_test(NAME example_dataset_info COMMAND dataset_info ${_work}/umaze)
  set_tests_properties(example_dataset_info PROPERTIES FIXTURES_REQUIRED umaze_data
    PASS_REGULAR_EXPRESSION "\"episodes\": 20.*\"actions_within_unit_range\": true")
  add_test(NAME example_custom_reachability_model
    COMMAND custom_reachability_model --episodes 50 --length 200)
  set_tests_properties(example_custom_reachability_model PROPERTIES
    PASS_REGULAR_EXPRESSION "hops from the start to room 4")
  # The augmentation ablations run and are recorded in the run's settings.
  add_test(NAME example_umaze_tiny_no_augmentation
    COMMAND sh -c "\"$0\" --preset tiny --seed 4 --set policy.gofresh.subgoals=false --set policy.gofresh.edges=false --out \"$1\" && cat \"$1\"/gofresh/results.json"
      $<TARGET_FILE:umaze> ${_work}/ablation)
  set_tests_properties(example_umaze_tiny_no_augmentation PROPERTIES
    PASS_REGULAR_EXPRESSION "\"edges\": false,.*\"subgoals\": false")
  add_test(NAME example_umaze_tiny_graph
    COMMAND umaze --preset tiny --seed 2 --out ${_work}/umaze_tiny_graph --stop-after graph)
  set_tests_properties(example_umaze_tiny_graph PROPERTIES RESOURCE_LOCK umaze_tiny_graph
    PASS_REGULAR_EXPRESSION "graph of [0-9]+ nodes")
  # A changed graph setting rebuilds the graph and reuses the RNet; a changed RNet setting
  # rebuilds both.
  add_test(NAME example_umaze_tiny_graph_changed
    COMMAND umaze --preset tiny --seed 2 --out ${_work}/umaze_tiny_graph --stop-after graph
      --set graph.nearest_candidates=3)
  set_tests_properties(example_umaze_tiny_graph_changed PROPERTIES
    DEPENDS example_umaze_tiny_graph RESOURCE_LOCK umaze_tiny_graph
    PASS_REGULAR_EXPRESSION "reusing [^\n]*rnet.bin" FAIL_REGULAR_EXPRESSION "reusing [^\n]*graph.bin")
  add_test(NAME example_umaze_tiny_rnet_changed
    COMMAND umaze --preset tiny --seed 2 --out ${_work}/umaze_tiny_graph --stop-after graph
      --set graph.nearest_candidates=3 --rnet-epochs 3)
  set_tests_properties(example_umaze_tiny_rnet_changed PROPERTIES
    DEPENDS example_umaze_tiny_graph_changed RESOURCE_LOCK umaze_tiny_graph
    PASS_REGULAR_EXPRESSION "graph of [0-9]+ nodes" FAIL_REGULAR_EXPRESSION "reusing")
  add_test(NAME example_umaze_tiny
    COMMAND umaze --preset tiny --seed 1 --out ${_work}/umaze_tiny --stop-after rnet)
  set_tests_properties(example_umaze_tiny PROPERTIES FIXTURES_SETUP umaze_tiny)
  # A second run reuses the cached RNet.
  add_test(NAME example_umaze_tiny_cached
    COMMAND umaze --preset tiny --seed 1 --out ${_work}/umaze_tiny --stop-after rnet)
  set_tests_properties(example_umaze_tiny_cached PROPERTIES FIXTURES_REQUIRED umaze_tiny
    PASS_REGULAR_EXPRESSION "reusing")
  # The whole pipeline on the tiny preset, GO-FRESH and HER, evaluated with and without the
  # planner; a second run resumes from the checkpoint, and compare reads both result files.
  foreach(method gofresh her)
    add_test(NAME example_umaze_tiny_${method}
      COMMAND umaze --preset tiny --seed 3 --method ${method} --out ${_work}/umaze_pipeline)
    set_tests_properties(example_umaze_tiny_${method} PROPERTIES
      FIXTURES_SETUP umaze_${method} RESOURCE_LOCK umaze_pipeline
      PASS_REGULAR_EXPRESSION
        "\\| ${method} \\[planner=none\\] \\| 1 \\|( (0\\.[0-9]+|1\\.000) \\|)+\n\\| ${method} \\[planner=graph-X30\\] \\| 1 \\|( (0\\.[0-9]+|1\\.000) \\|)+")
    add_test(NAME example_umaze_tiny_${method}_resumed
      COMMAND umaze --preset tiny --seed 3 --method ${method} --out ${_work}/umaze_pipeline)
    set_tests_properties(example_umaze_tiny_${method}_resumed PROPERTIES
      FIXTURES_REQUIRED umaze_${method} RESOURCE_LOCK umaze_pipeline
      PASS_REGULAR_EXPRESSION "resuming from .*checkpoint.bin at epoch 2")
  endforeach()
  add_test(NAME example_umaze_compare
    COMMAND umaze compare ${_work}/umaze_pipeline/gofresh/results.json
      ${_work}/umaze_pipeline/her/results.json --picture ${_work}/umaze_pipeline/compare.svg)
  set_tests_properties(example_umaze_compare PROPERTIES FIXTURES_REQUIRED "umaze_gofresh;umaze_her"
    PASS_REGULAR_EXPRESSION
      "\\| gofresh \\[planner=none\\] \\| 1 \\|.*\\| her \\[planner=none\\] \\| 1 \\|")
  # A run with an overridden setting trains, and is a row of its own in compare, not another
  # seed: the default's row shows the setting as "-", the override's its value.
  function(gofresh_setting_row_test name setting default_pattern value_pattern)
    add_test(NAME example_umaze_tiny_${name}
      COMMAND umaze --preset tiny --seed 3 --method gofresh ${ARGN}
        --out ${_work}/umaze_pipeline_${name})
    set_tests_properties(example_umaze_tiny_${name} PROPERTIES FIXTURES_SETUP umaze_${name}
      PASS_REGULAR_EXPRESSION "\\| gofresh \\[planner=none\\] \\| 1 \\|( (0\\.[0-9]+|1\\.000) \\|)+")
    add_test(NAME example_umaze_compare_${name}
      COMMAND umaze compare ${_work}/umaze_pipeline/gofresh/results.json
        ${_work}/umaze_pipeline_${name}/gofresh/results.json)
    set_tests_properties(example_umaze_compare_${name} PROPERTIES
      FIXTURES_REQUIRED "umaze_gofresh;umaze_${name}"
      PASS_REGULAR_EXPRESSION
        "gofresh \\[[^]]*${setting}=${default_pattern}[^]]*\\].*gofresh \\[[^]]*${setting}=${value_pattern}[^]]*\\] \\| 1 \\|")
  endfunction()
  # Settings other than the preset's: the reference's reward term and raw, absolute inputs.
  gofresh_setting_row_test(t1 policy.gofresh.temperature "4(\\.0)?" "1(\\.0)?"
    --set policy.gofresh.temperature=1)
  gofresh_setting_row_test(w1 policy.gofresh.rnet_weight "10(\\.0)?" "1(\\.0)?"
    --set policy.gofresh.rnet_weight=1)
  gofresh_setting_row_test(raw policy.normalize_observations true false
    --set policy.normalize_observations=false)
  gofresh_setting_row_test(absolute policy.networks.relative_goal_dims 2 0
    --set policy.networks.relative_goal_dims=0)
  # The run config: printed resolved, one setting at a time, a presets file, and a results file
  # run again (the same run: it resumes from its checkpoint).
  add_test(NAME example_umaze_print_config
    COMMAND umaze --preset tiny --set policy.gofresh.rnet_weight=3 --print-config)
  set_tests_properties(example_umaze_print_config PROPERTIES
    PASS_REGULAR_EXPRESSION "\"episodes\": 100.*\"rnet_weight\": 3\\.0")
  add_test(NAME example_umaze_print_config_her COMMAND umaze --method her --print-config)
  set_tests_properties(example_umaze_print_config_her PROPERTIES
    PASS_REGULAR_EXPRESSION "\"gamma\": 0\\.99")
  add_test(NAME example_umaze_preset_file
    COMMAND umaze --preset ${CMAKE_CURRENT_SOURCE_DIR}/presets/umaze.json --print-config)
  set_tests_properties(example_umaze_preset_file PROPERTIES
    PASS_REGULAR_EXPRESSION "\"epochs\": 120")
  add_test(NAME example_umaze_config_rerun
    COMMAND umaze --config ${_work}/umaze_pipeline/gofresh/results.json --out ${_work}/umaze_pipeline)
  set_tests_properties(example_umaze_config_rerun PROPERTIES
    FIXTURES_REQUIRED umaze_gofresh RESOURCE_LOCK umaze_pipeline
    PASS_REGULAR_EXPRESSION "resuming from .*checkpoint.bin at epoch 2")
  # A trained policy evaluated on another goal set: the same checkpoint, a result file of its
  # own named after the goal file.
  add_test(NAME example_umaze_tiny_eval_goals
    COMMAND umaze --preset tiny --seed 3 --method gofresh --out ${_work}/umaze_pipeline
      --eval-only --eval-goals ${PROJECT_SOURCE_DIR}/tests/fixtures/umaze_goals.csv)
  set_tests_properties(example_umaze_tiny_eval_goals PROPERTIES
    FIXTURES_REQUIRED umaze_gofresh RESOURCE_LOCK umaze_pipeline
    PASS_REGULAR_EXPRESSION "eval after 2 epochs: .*wrote .*eval-none-and-graph-X30-gain2-r3-umaze_goals.json")
  # Bad input fails with a non-zero exit and a message naming the file and entry.
  function(gofresh_expect_error name pattern)
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${ARGN}" "-DPATTERN=${pattern}"
      -P ${PROJECT_SOURCE_DIR}/tests/support/expect_error.cmake)
  endfunction()
  # Evaluating settings that were never trained names the settings that differ.
  gofresh_expect_error(example_umaze_tiny_eval_untrained
    "no trained gofresh policy of these settings.*differ in .*policy.sac.alpha"
    $<TARGET_FILE:umaze> --preset tiny --seed 3 --method gofresh --out ${_work}/umaze_pipeline
    --eval-only --set policy.sac.alpha=0.5)
  set_tests_properties(example_umaze_tiny_eval_untrained PROPERTIES
    FIXTURES_REQUIRED umaze_gofresh RESOURCE_LOCK umaze_pipeline)
  gofresh_expect_error(example_umaze_bad_setting "'policy.gofresh.rnet_wieght' is not a setting"
    $<TARGET_FILE:umaze> --preset tiny --set policy.gofresh.rnet_wieght=3 --out ${_work}/bad_setting)
  gofresh_expect_error(example_umaze_bad_setting_value
    "policy.gofresh.subgoals=maybe: expected true or false"
    $<TARGET_FILE:umaze> --preset tiny --set policy.gofresh.subgoals=maybe --out ${_work}/bad_setting)
  gofresh_expect_error(example_custom_reachability_model_bad_option
    "custom_reachability_model: error: --radius: 'wide' is not a positive number"
    $<TARGET_FILE:custom_reachability_model> --radius wide)
  gofresh_expect_error(example_dataset_info_bad_path "error: .*missing: no such file"
    $<TARGET_FILE:dataset_info> ${_work}/missing)
  gofresh_expect_error(example_dataset_info_bad_file "error: .*savez.npz: no entry 'observations'"
    $<TARGET_FILE:dataset_info> ${PROJECT_SOURCE_DIR}/tests/fixtures/npz/savez.npz)
  gofresh_expect_error(example_umaze_bad_data "error: .*savez.npz: no entry 'observations'"
    $<TARGET_FILE:umaze> --data ${PROJECT_SOURCE_DIR}/tests/fixtures/npz/savez.npz --out ${_work}/bad)
  gofresh_expect_error(example_umaze_bad_goals "error: .*savez.npz:1: .*cells|error: .*savez.npz"
    $<TARGET_FILE:umaze> --preset tiny --eval-goals ${PROJECT_SOURCE_DIR}/tests/fixtures/npz/savez.npz
    --out ${_work}/bad_goals)
  gofresh_expect_error(example_umaze_compare_missing "error: .*missing.json"
    $<TARGET_FILE:umaze> compare ${_work}/missing.json)
  gofresh_expect_error(example_umaze_bad_threads "thread count must be in \\[1, 1024\\], got 100000"
    $<TARGET_FILE:umaze> --preset tiny --threads 100000 --out ${_work}/bad_threads)
  gofresh_expect_error(example_umaze_bad_seed "the seed must be an integer"
    $<TARGET_FILE:umaze> --preset tiny --seed -1 --out ${_work}/bad_seed)
  gofresh_expect_error(example_umaze_bad_relative_goal_dims
    "error: policy.networks.relative_goal_dims 8: umaze's observations have 7 entries"
    $<TARGET_FILE:umaze> --preset tiny --set policy.networks.relative_goal_dims=8
    --out ${_work}/bad_relative)
  add_test(NAME example_umaze_swapped_rnet COMMAND ${CMAKE_COMMAND}
    -DPROGRAM=$<TARGET_FILE:umaze> -DWORK=${_work}/swapped
    -P ${PROJECT_SOURCE_DIR}/tests/support/swapped_artifact.cmake)
  gofresh_expect_error(example_generate_dataset_bad_args "episodes"
    $<TARGET_FILE:generate_dataset> --episodes 0 --out ${_work}/never)

  # Files and failures: nothing silently wrong, nothing lost (README.md, "Files and failures").
  add_test(NAME example_umaze_edited_goals COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:umaze>
    -DWORK=${_work}/edited_goals -P ${PROJECT_SOURCE_DIR}/tests/support/edited_goals.cmake)
  add_test(NAME example_umaze_older_results COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:umaze>
    -DWORK=${_work}/older_results -P ${PROJECT_SOURCE_DIR}/tests/support/older_results.cmake)
  add_test(NAME example_umaze_eval_only_writes_nothing COMMAND ${CMAKE_COMMAND}
    -DPROGRAM=$<TARGET_FILE:umaze> -DWORK=${_work}/eval_only_nothing
    -P ${PROJECT_SOURCE_DIR}/tests/support/eval_only_writes_nothing.cmake)
  add_test(NAME example_umaze_unfinished_checkpoint COMMAND sh
    ${PROJECT_SOURCE_DIR}/tests/support/unfinished_checkpoint.sh $<TARGET_FILE:umaze>
    ${_work}/unfinished)
  # Two runs in one --out: the second never replaces the stages the first trains with.
  add_test(NAME example_umaze_concurrent_stages COMMAND sh
    ${PROJECT_SOURCE_DIR}/tests/support/concurrent_stages.sh $<TARGET_FILE:umaze>
    ${_work}/concurrent_stages)
  # A failed write (full disk) names the reason and leaves nothing partial.
  add_test(NAME example_full_disk COMMAND sh ${PROJECT_SOURCE_DIR}/tests/support/full_disk.sh
    $<TARGET_FILE:generate_dataset> $<TARGET_FILE:umaze> ${_work}/full_disk)
  # A dataset directory is written whole or not at all, never into another dataset.
  gofresh_expect_error(example_generate_dataset_not_empty "umaze: the directory is not empty"
    $<TARGET_FILE:generate_dataset> --env umaze --episodes 5 --length 20 --seed 7
    --out ${_work}/umaze)
  set_tests_properties(example_generate_dataset_not_empty PROPERTIES FIXTURES_REQUIRED umaze_data)
  gofresh_expect_error(example_generate_dataset_ogbench_directory "is a directory"
    $<TARGET_FILE:generate_dataset> --env umaze --episodes 2 --length 5 --format ogbench
    --out ${_work})
  # One evaluation of one policy counts once, however many files hold it.
  add_test(NAME example_umaze_compare_once COMMAND umaze compare
    ${_work}/umaze_pipeline/gofresh/results.json ${_work}/umaze_pipeline/gofresh/results.json)
  set_tests_properties(example_umaze_compare_once PROPERTIES FIXTURES_REQUIRED umaze_gofresh
    PASS_REGULAR_EXPRESSION "counted once.*\\| gofresh \\[planner=none\\] \\| 1 \\|")
  gofresh_expect_error(example_umaze_compare_not_a_number "'/eval/final/success' is not a number"
    $<TARGET_FILE:umaze> compare ${PROJECT_SOURCE_DIR}/tests/fixtures/results_string_success.json)
  # Contradictory or impossible requests are refused before any work.
  gofresh_expect_error(example_umaze_eval_only_stop_after "--eval-only evaluates a trained policy"
    $<TARGET_FILE:umaze> --preset tiny --eval-only --stop-after rnet --out ${_work}/contradictory)
  gofresh_expect_error(example_umaze_empty_out "--out: the output directory is empty"
    sh -c "exec \"$0\" --preset tiny --out ''" $<TARGET_FILE:umaze>)
  gofresh_expect_error(example_umaze_tiny_alpha "policy.sac.alpha=1e-320: outside the range"
    $<TARGET_FILE:umaze> --preset tiny --set policy.sac.alpha=1e-320 --out ${_work}/tiny_alpha)
  gofresh_expect_error(example_umaze_diverged
    "diverged .*Likely causes: SAC's learning rate \\(policy.sac.lr 1e\\+30\\)"
    $<TARGET_FILE:umaze> --preset tiny --set policy.sac.lr=1e30 --out ${_work}/diverged)
  # ulimit -v stands in for a small machine; AddressSanitizer cannot start under it (its
  # shadow memory is a reservation of terabytes), so there only the sizes that no machine holds
  # are tried, against the physical memory.
  set(_huge_sizes "episodes:--episodes=2000000000" "length:--length=2000000000")
  set(_small_machine "")
  if(NOT GOFRESH_SANITIZE)
    list(APPEND _huge_sizes "batch-size:--set=policy.trainer.batch_size=1048576" "threads:--threads=300")
    set(_small_machine "ulimit -v 3000000 && ")
  endif()
  foreach(entry IN LISTS _huge_sizes)
    string(REGEX REPLACE "^([a-z-]+):.*" "\\1" name ${entry})
    string(REGEX REPLACE "^[a-z-]+:" "" size ${entry})
    gofresh_expect_error(example_umaze_huge_${name} "needs about [0-9.e+]+ GB of memory"
      sh -c "${_small_machine}exec \"$0\" \"$@\"" $<TARGET_FILE:umaze> --preset tiny
      ${size} --out ${_work}/huge_${name})
  endforeach()
  gofresh_expect_error(example_generate_dataset_huge "needs about [0-9.e+]+ GB of memory"
    sh -c "${_small_machine}exec \"$0\" \"$@\"" $<TARGET_FILE:generate_dataset>
    --env umaze --episodes 2000000000 --out ${_work}/huge_generate)
  # A second run of other settings keeps the first's results.
  gofresh_expect_error(example_umaze_tiny_other_settings
    "results.json holds the results of other settings \\(config.policy.sac.alpha\\).*--overwrite"
    $<TARGET_FILE:umaze> --preset tiny --seed 3 --method gofresh --out ${_work}/umaze_pipeline
    --set policy.sac.alpha=0.5)
  set_tests_properties(example_umaze_tiny_other_settings PROPERTIES
    FIXTURES_REQUIRED umaze_gofresh RESOURCE_LOCK umaze_pipeline)
  if(GOFRESH_HAS_MUJOCO)
    # A layout the program does not have, and one for a program without layouts.
    gofresh_expect_error(example_pointmaze_bad_layout
      "data.layout='huge': pointmaze has medium, large, giant, teleport"
      $<TARGET_FILE:pointmaze> --preset tiny --set data.layout=huge --out ${_work}/pointmaze_bad)
    gofresh_expect_error(example_umaze_no_layout "data.layout='large': umaze has no such setting"
      $<TARGET_FILE:umaze> --preset tiny --set data.layout=large --out ${_work}/umaze_layout)
    # The walker's pose needs simulator states: an OGBench file without qpos / qvel.
    add_test(NAME example_generate_dataset_walker_no_sim
      COMMAND generate_dataset --env walker --episodes 3 --length 20 --format ogbench
        --sim-states false --out ${_work}/walker_no_sim.npz)
    set_tests_properties(example_generate_dataset_walker_no_sim PROPERTIES
      FIXTURES_SETUP walker_no_sim)
    gofresh_expect_error(example_walker_oracle_no_sim
      "walker_no_sim.npz: its states have 0 simulator state entries.*--method oracle"
      $<TARGET_FILE:walker> --preset tiny --method oracle --data ${_work}/walker_no_sim.npz
      --out ${_work}/walker_no_sim)
    set_tests_properties(example_walker_oracle_no_sim PROPERTIES FIXTURES_REQUIRED walker_no_sim)
    gofresh_expect_error(example_walker_bad_goal_name
      "walker_goal_name_latin1.csv:2: column 'name': byte 2 is not valid UTF-8"
      $<TARGET_FILE:walker> --preset tiny
      --eval-goals ${PROJECT_SOURCE_DIR}/tests/fixtures/walker_goal_name_latin1.csv
      --out ${_work}/walker_bad_name)
    gofresh_expect_error(example_pusher_goal_out_of_range
      "pusher_goal_far.csv:2: column 'puck_x': 1e300 is outside \\[-0.3, 0.3\\]"
      $<TARGET_FILE:pusher> --preset tiny
      --eval-goals ${PROJECT_SOURCE_DIR}/tests/fixtures/pusher_goal_far.csv --out ${_work}/pusher_far)
  endif()
endif()

if(GOFRESH_BUILD_TESTS)
  gofresh_passive_omp_waits()
endif()

# Linked with the precompiled library, the programs compile faster with the same results
# (README.md, "Using it").
if(TARGET gofresh_precompiled_dev)
  foreach(example quickstart gofresh_minimal own_environment memory_files plan_with_memory
      custom_storage umaze pusher walker pointmaze)
    if(TARGET ${example})
      target_link_libraries(${example} PRIVATE gofresh_precompiled_dev)
    endif()
  endforeach()
endif()
