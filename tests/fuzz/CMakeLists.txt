# libFuzzer targets (clang only; scripts/fuzz.sh configures build-fuzz/ with LVBA_FUZZ=ON).
# The whole project is then compiled with -fsanitize=fuzzer-no-link,address,undefined (top-level
# CMakeLists.txt); each target links libFuzzer's main.
foreach(target colmap_binary colmap_text scans folder_format ros_messages chunk_plan chunk_report)
  add_executable(fuzz_${target} fuzz_main.cc)
  target_compile_definitions(fuzz_${target} PRIVATE LVBA_FUZZ_TARGET="${target}")
  target_link_libraries(fuzz_${target} PRIVATE lvba_fuzz_targets)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
