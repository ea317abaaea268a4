find_package(GTest REQUIRED)
include(GoogleTest)

# Tests read real clips from MASKCTL_DATA (default ../shared/data) when present.
set(MASKCTL_TEST_ENV "MASKCTL_SOURCE_DIR=${CMAKE_SOURCE_DIR}")

function(maskctl_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE maskctl GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE MASKCTL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             MASKCTL_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MASKCTL_TEST_ENV}")
endfunction()

maskctl_test(test_base
  test_npy.cpp test_bvh.cpp test_retarget.cpp test_features.cpp test_captions.cpp
  test_dataset.cpp test_smpl_bvh.cpp test_skeleton_fit.cpp test_foot_lock.cpp test_self_collision.cpp test_rig_maps.cpp test_atomic.cpp test_yaml_util.cpp test_metrics.cpp test_text_motion_metrics.cpp test_parallel_for.cpp test_util.cpp)

if(MASKCTL_WITH_TORCH)
  maskctl_test(test_torch test_recover.cpp test_conv1d.cpp test_model.cpp test_evaluator.cpp test_control.cpp test_body_prior.cpp test_logits_regularizer.cpp test_joint_refinement.cpp test_evaluation.cpp tiny_model.cpp test_util.cpp test_wordnet.cpp)
endif()
if(MASKCTL_WITH_GEOMETRY)
  maskctl_test(test_geometry test_scene.cpp test_sdf.cpp test_winding_number.cpp test_route_planner.cpp test_render.cpp)
  if(MASKCTL_WITH_TORCH)
    target_compile_definitions(test_geometry PRIVATE MASKCTL_TEST_TORCH=1)
    maskctl_test(test_goal_layer test_goals.cpp test_physical_goals.cpp test_hsi_benchmark.cpp tiny_model.cpp test_util.cpp)
  endif()
endif()
if(MASKCTL_WITH_TORCH)
  add_test(NAME cli_smoke COMMAND ${CMAKE_COMMAND} -DMASKCTL=$<TARGET_FILE:maskctl_cli>
           -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/cli_smoke -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_smoke.cmake)
endif()

# The bad-input catalogue behind docs/errors.md (tools/make_errors_doc.sh regenerates the doc).
maskctl_test(test_errors test_errors.cpp)
if(MASKCTL_WITH_GEOMETRY)
  target_compile_definitions(test_errors PRIVATE MASKCTL_TEST_GEOMETRY=1)
endif()

# SIGKILL at random moments: outputs whole or absent, training resumes with the same losses.
if(MASKCTL_WITH_TORCH)
  set(MASKCTL_SAMPLE_DIR ${CMAKE_SOURCE_DIR}/../shared/data/bandai-namco-research-motion/sample)
  if(DEFINED ENV{MASKCTL_DATA})
    set(MASKCTL_SAMPLE_DIR $ENV{MASKCTL_DATA}/bandai-namco-research-motion/sample)
  endif()
  add_test(NAME kill_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_test.sh $<TARGET_FILE:maskctl_cli>
           ${MASKCTL_SAMPLE_DIR} ${CMAKE_BINARY_DIR}/kill_test 20)
  set_tests_properties(kill_test PROPERTIES TIMEOUT 600)
endif()

# Inputs the fuzzers once crashed on (tests/corpus/*/regress_*).
maskctl_test(test_fuzz_regressions test_fuzz_regressions.cpp)
if(MASKCTL_WITH_GEOMETRY)
  target_compile_definitions(test_fuzz_regressions PRIVATE MASKCTL_TEST_GEOMETRY=1)
endif()
