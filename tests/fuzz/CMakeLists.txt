# libFuzzer targets, one per reader (clang: cmake -DMASKCTL_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++).
# tools/fuzz.sh builds and runs them with the seed corpora in tests/corpus/ and the dictionaries
# in tests/fuzz/dict/.
function(maskctl_fuzz name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE maskctl)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

foreach(t fuzz_bvh fuzz_npy fuzz_humanml3d_text fuzz_retarget_map fuzz_dataset)
  maskctl_fuzz(${t})
endforeach()
if(MASKCTL_WITH_GEOMETRY)
  foreach(t fuzz_goal_spec fuzz_scene_file fuzz_mesh)
    maskctl_fuzz(${t})
  endforeach()
endif()
if(MASKCTL_WITH_TORCH)
  maskctl_fuzz(fuzz_checkpoint)
endif()
