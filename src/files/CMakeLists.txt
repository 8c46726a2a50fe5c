# Result files that survive a crash of their writer (internal, static): the CLI's outputs and
# the sweeps' journals.
add_library(reldyn_files STATIC durable_file.cpp)
set_target_properties(reldyn_files PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(reldyn_files PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>)
target_link_libraries(reldyn_files PRIVATE reldyn_core reldyn_warnings)
