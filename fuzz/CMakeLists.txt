# Fuzz harnesses for the readers of files a person hands the studio (README, "Sanitizers and
# fuzzing"). One harness per target: fuzz_<target>.cpp defines LLVMFuzzerTestOneInput.
#   RELIEVO_BUILD_FUZZERS=ON (clang): each harness is a libFuzzer program; scripts/test fuzzes
#     each for a bounded time from corpus/<target>/.
#   Otherwise (the test builds): each harness is linked with RunInputs.cpp, which runs given
#     files once, so the ordinary and the sanitized suites replay the corpus and every file in
#     regressions/<target>/ (the inputs that once crashed or hung).
set(RELIEVO_FUZZ_TARGETS image_png image_exr image_hdr lightset_json lightset_exr conemap project)
foreach(target IN LISTS RELIEVO_FUZZ_TARGETS)
  set(name fuzz_${target})
  if(RELIEVO_BUILD_FUZZERS)
    add_executable(${name} ${name}.cpp)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    # -runs=0: run the folders' files once, no fuzzing.
    set(replay -runs=0)
  else()
    add_executable(${name} ${name}.cpp RunInputs.cpp)
    set(replay)
  endif()
  target_link_libraries(${name} PRIVATE relievo_core relievo_warnings)
  add_test(NAME fuzz_replay_${target}
           COMMAND ${name} ${replay} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target}
                   ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
  set_tests_properties(fuzz_replay_${target} PROPERTIES TIMEOUT 600 LABELS fuzz)
endforeach()
