# Diagnostics for open accuracy questions: built only on request, like the micro-benchmarks.
add_executable(common_mode_probe EXCLUDE_FROM_ALL common_mode_probe.cc)
target_link_libraries(common_mode_probe PRIVATE lvba_pipeline lvba_visual lvba_dataset lvba_lidar lvba_image)
add_executable(alignment_bias_probe EXCLUDE_FROM_ALL alignment_bias_probe.cc)
target_link_libraries(alignment_bias_probe PRIVATE lvba_pipeline lvba_visual lvba_dataset lvba_lidar lvba_image)
