cmake_minimum_required(VERSION 3.25)
project(maskctl VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(MASKCTL_WITH_TORCH "Build the model, control and the CLI (needs libtorch)" ON)
option(MASKCTL_WITH_GEOMETRY "Build scene and goal layer (Embree, CGAL, OpenMesh)" ON)
option(MASKCTL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MASKCTL_BUILD_BENCH "Build Google Benchmark targets" ON)
option(MASKCTL_FUZZ "Build libFuzzer targets (clang only)" OFF)
# Unity build: libtorch's headers take ~25 s to parse, and ~40 of our files include them; six
# files per translation unit parse them once (a fresh build: 1,620 -> 710 CPU-s). Off for a
# compile database per file (tools/tidy.sh) or when one file's errors must stand alone.
option(MASKCTL_UNITY_BUILD "Compile sources in batches of six per translation unit" ON)
set(CMAKE_UNITY_BUILD ${MASKCTL_UNITY_BUILD})
set(CMAKE_UNITY_BUILD_BATCH_SIZE 6)

set(MASKCTL_WARNINGS -Wall -Wextra -Wno-missing-field-initializers)
if(MASKCTL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MASKCTL_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
find_package(Ceres REQUIRED)

# The built-in retarget maps are generated from the shipped data files (models/retarget/*.yaml),
# so the two can never disagree; a changed or added map regenerates the source.
file(GLOB MASKCTL_MAP_FILES ${CMAKE_SOURCE_DIR}/models/retarget/*.yaml)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/generated/builtin_maps.cpp
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/builtin_maps.cpp -P ${CMAKE_SOURCE_DIR}/cmake/builtin_maps.cmake
  DEPENDS ${MASKCTL_MAP_FILES} ${CMAKE_SOURCE_DIR}/cmake/builtin_maps.cmake
  COMMENT "Embedding the built-in retarget maps")
set_source_files_properties(${CMAKE_BINARY_DIR}/generated/builtin_maps.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

# --- maskctl_base: skeleton (its fit with Ceres), formats, features (joints side), data; no torch, no geometry.
add_library(maskctl_base STATIC
  src/core/error.cpp src/core/atomic_file.cpp src/core/npy.cpp src/core/yaml_util.cpp
  src/core/progress.cpp src/core/stable_hash.cpp
  src/skeleton/smpl22.cpp src/skeleton/motion.cpp src/skeleton/bvh.cpp
  src/skeleton/forward_kinematics.cpp src/skeleton/retarget.cpp src/skeleton/smpl_bvh.cpp
  src/skeleton/body_pose.cpp src/skeleton/self_collision.cpp src/skeleton/ceres/skeleton_fit.cpp src/skeleton/foot_lock.cpp src/skeleton/fit_residual_bound.cpp
  src/skeleton/bvh_to_smpl.cpp src/skeleton/motion_export.cpp src/skeleton/joints_plausibility.cpp src/features/recover_cpu.cpp
  src/features/humanml3d.cpp
  src/data/captions.cpp src/data/wordnet.cpp src/data/dataset_file.cpp src/data/build_dataset.cpp
  src/data/humanml3d_source.cpp src/eval/motion_metrics.cpp src/eval/text_motion_metrics.cpp src/eval/control_metrics.cpp
  ${CMAKE_BINARY_DIR}/generated/builtin_maps.cpp)
target_include_directories(maskctl_base PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(maskctl_base PRIVATE ${MASKCTL_WARNINGS})
target_link_libraries(maskctl_base PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json Threads::Threads PRIVATE Ceres::ceres)

set(MASKCTL_LIBS maskctl_base)

if(MASKCTL_WITH_GEOMETRY)
  find_package(embree 3 REQUIRED)
  find_package(OpenMesh CONFIG REQUIRED)
  find_package(CGAL REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
  # CGAL forces -frounding-math on whatever links it: it lives in its own internal target.
  add_library(maskctl_cgal STATIC src/scene/cgal/mesh_checks.cpp src/scene/cgal/aabb_distance.cpp src/scene/cgal/polygon_triangulation.cpp
                                  src/goals/cgal/polygon_distance.cpp src/goals/cgal/simple_polygon.cpp)
  target_include_directories(maskctl_cgal PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(maskctl_cgal PRIVATE CGAL::CGAL)
  # TBB (a dependency of Debian's CGAL and Embree) lets CGAL's self-intersection test use both
  # cores: the longest step of `scene check` on a scanned mesh.
  include(CGAL_TBB_support)
  if(TARGET CGAL::TBB_support)
    target_link_libraries(maskctl_cgal PRIVATE CGAL::TBB_support)
  endif()
  # Scene and goal specs: no libtorch, so the sanitizer build covers them.
  add_library(maskctl_geometry STATIC
    src/scene/mesh.cpp src/scene/mesh_io.cpp src/scene/off_reader.cpp src/scene/primitives.cpp src/scene/scene_file.cpp
    src/scene/embree_scene.cpp src/scene/winding_number.cpp src/scene/signed_distance_grid.cpp src/scene/bake.cpp src/scene/baked_scene.cpp
    src/goals/goal_spec.cpp src/goals/route_planner.cpp src/goals/region_loop.cpp src/goals/ceres/route_smoothing.cpp
    src/render/motion_picture.cpp src/render/pose_strip.cpp src/render/cairo/canvas.cpp)
  target_include_directories(maskctl_geometry PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_options(maskctl_geometry PRIVATE ${MASKCTL_WARNINGS})
  target_link_libraries(maskctl_geometry PUBLIC maskctl_base maskctl_cgal PRIVATE embree OpenMeshCore Ceres::ceres PkgConfig::CAIRO)
  list(APPEND MASKCTL_LIBS maskctl_geometry maskctl_cgal)
endif()

if(MASKCTL_WITH_TORCH)
  find_package(Torch REQUIRED)
  add_library(maskctl_torch STATIC
    src/features/recover.cpp src/features/recover_fused.cpp src/features/joint_tensor.cpp src/features/bone_lengths.cpp src/model/blas_info.cpp src/model/checkpoint.cpp src/model/tokenizer.cpp
    src/model/motion_data.cpp src/model/training.cpp src/model/train_tokenizer.cpp src/model/vocabulary.cpp
    src/model/transformer.cpp src/model/logits_regularizer.cpp src/model/token_data.cpp src/model/model_files.cpp src/model/train_transformer.cpp
    src/model/maskgit.cpp src/model/generator.cpp src/model/conv1d.cpp
    src/model/training_loop.cpp src/model/evaluator.cpp src/model/train_evaluator.cpp
    src/control/joint_targets.cpp src/control/des.cpp src/control/train_regularizer.cpp src/control/objective.cpp src/control/controlled_generator.cpp
    src/control/ceres/lbfgs.cpp src/control/body_prior.cpp src/control/body_prior_fused.cpp src/control/rigid_bones.cpp src/control/rigid_bones_fused.cpp src/control/joint_refinement.cpp src/control/objectives_for.cpp src/control/retry_failing.cpp src/control/snap_to_targets.cpp src/model/joint_error_sums.cpp
    src/goals/physical.cpp src/goals/physical_fused.cpp
    src/evaluation/clip_sampler.cpp src/evaluation/tokenizer_reconstruction.cpp src/evaluation/regularizer_steering.cpp src/evaluation/generation_quality.cpp src/evaluation/length_prediction.cpp
    src/evaluation/text_motion.cpp src/evaluation/joint_control.cpp src/evaluation/learnt_quality.cpp)
  target_include_directories(maskctl_torch PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_options(maskctl_torch PRIVATE ${MASKCTL_WARNINGS})
  target_link_libraries(maskctl_torch PUBLIC maskctl_base ${TORCH_LIBRARIES} PRIVATE Ceres::ceres)
  if(MASKCTL_WITH_GEOMETRY)
    target_sources(maskctl_torch PRIVATE src/goals/scene_fields.cpp src/goals/capsule_clearance.cpp src/goals/objectives.cpp src/control/goal_objective.cpp
                                         src/control/route_objective.cpp src/control/goal_generation.cpp
                                         src/evaluation/hsi_benchmark.cpp)
    target_link_libraries(maskctl_torch PUBLIC maskctl_geometry)
    target_compile_definitions(maskctl_torch PRIVATE MASKCTL_HAVE_GEOMETRY=1)
  endif()
  list(APPEND MASKCTL_LIBS maskctl_torch)
endif()

# The one library users link: everything that was built.
add_library(maskctl INTERFACE)
target_link_libraries(maskctl INTERFACE ${MASKCTL_LIBS})

if(MASKCTL_WITH_TORCH)
  find_package(CLI11 REQUIRED)
  add_executable(maskctl_cli src/cli/main.cpp src/cli/cmd_convert.cpp src/cli/cmd_data.cpp src/cli/cmd_export.cpp src/cli/cmd_train.cpp src/cli/cmd_generate.cpp src/cli/cmd_eval.cpp src/cli/shipped_path.cpp src/cli/schedule_options.cpp src/cli/body_options.cpp src/cli/motion_input.cpp)
  set_target_properties(maskctl_cli PROPERTIES OUTPUT_NAME maskctl)
  target_compile_definitions(maskctl_cli PRIVATE MASKCTL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_compile_options(maskctl_cli PRIVATE ${MASKCTL_WARNINGS})
  target_link_libraries(maskctl_cli PRIVATE maskctl CLI11::CLI11)
  if(MASKCTL_WITH_GEOMETRY)
    target_compile_definitions(maskctl_cli PRIVATE MASKCTL_HAVE_GEOMETRY=1)
    target_sources(maskctl_cli PRIVATE src/cli/cmd_scene.cpp src/cli/cmd_goals.cpp src/cli/cmd_render.cpp)
  endif()
endif()

# --- Install: headers, static libraries, the CLI, the shipped models, scenes and goal specs, and
# a CMake package (find_package(maskctl) gives maskctl::base, ::geometry, ::torch, ::maskctl).
set_target_properties(maskctl_base PROPERTIES EXPORT_NAME base)
set(MASKCTL_INSTALL_TARGETS maskctl_base maskctl)
if(MASKCTL_WITH_GEOMETRY)
  set_target_properties(maskctl_geometry PROPERTIES EXPORT_NAME geometry)
  set_target_properties(maskctl_cgal PROPERTIES EXPORT_NAME cgal_internal)
  list(APPEND MASKCTL_INSTALL_TARGETS maskctl_geometry maskctl_cgal)
endif()
if(MASKCTL_WITH_TORCH)
  set_target_properties(maskctl_torch PROPERTIES EXPORT_NAME torch)
  list(APPEND MASKCTL_INSTALL_TARGETS maskctl_torch maskctl_cli)
endif()
install(TARGETS ${MASKCTL_INSTALL_TARGETS} EXPORT maskctlTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/maskctl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# Shipped data the CLI finds next to its binary (bin/../share/maskctl/...), and library users
# through maskctl_DATA_DIR.
install(DIRECTORY models scenes objectives DESTINATION ${CMAKE_INSTALL_DATADIR}/maskctl)
install(DIRECTORY data/captions DESTINATION ${CMAKE_INSTALL_DATADIR}/maskctl/data)
set(MASKCTL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/maskctl)
install(EXPORT maskctlTargets NAMESPACE maskctl:: DESTINATION ${MASKCTL_CMAKE_DIR})
configure_package_config_file(cmake/maskctlConfig.cmake.in ${CMAKE_BINARY_DIR}/maskctlConfig.cmake
                              INSTALL_DESTINATION ${MASKCTL_CMAKE_DIR} PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/maskctlConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/maskctlConfig.cmake ${CMAKE_BINARY_DIR}/maskctlConfigVersion.cmake DESTINATION ${MASKCTL_CMAKE_DIR})

enable_testing()
add_subdirectory(tests)
if(MASKCTL_BUILD_BENCH AND NOT MASKCTL_SANITIZE AND NOT MASKCTL_FUZZ)
  add_subdirectory(bench)
endif()
if(MASKCTL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
