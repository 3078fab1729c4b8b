# The edge to COLMAP: sparse models (.txt/.bin), database.db and project.ini.
add_library(lvba_colmap_io
  binary_io.cc
  database.cc
  model_binary.cc
  model_io.cc
  model_text.cc
  project_ini.cc
  two_view_geometry.cc
)
target_include_directories(lvba_colmap_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lvba_colmap_io PUBLIC lvba_core PRIVATE SQLite::SQLite3)
