# Sweeps: a sweep file's cases (grid expansion), each run in a child process of a pool, their
# records in a journal that a rerun resumes; the Dask glue is python/reldyn/sweep.py.
add_library(reldyn_sweep sweep.cpp sweep_run.cpp)
target_link_libraries(reldyn_sweep PUBLIC reldyn_sim
  PRIVATE reldyn_files reldyn_yaml PkgConfig::TINYXML2 nlohmann_json::nlohmann_json reldyn_warnings)
