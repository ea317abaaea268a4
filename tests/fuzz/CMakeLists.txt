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
  # clang 14 in C++20 mode rejects libtorch 1.13's headers (a std::vector of the then incomplete
  # c10::IValue in a constexpr context), so the checkpoint reader and the tokenizer it loads
  # into are compiled here again as C++17, and the target links only the torch-free base.
  add_executable(fuzz_checkpoint fuzz_checkpoint.cpp ${PROJECT_SOURCE_DIR}/src/model/checkpoint.cpp
                                 ${PROJECT_SOURCE_DIR}/src/model/tokenizer.cpp)
  set_target_properties(fuzz_checkpoint PROPERTIES CXX_STANDARD 17)
  target_link_libraries(fuzz_checkpoint PRIVATE maskctl_base ${TORCH_LIBRARIES})
  target_link_options(fuzz_checkpoint PRIVATE -fsanitize=fuzzer)
endif()
