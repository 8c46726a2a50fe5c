# Hybrid force/position controller of the relative task (eq. 23-27) and its settings, and the task
# sequence from perception to contact (issue #15), the external-torque observer: core only.
add_library(reldyn_control hybrid_controller.cpp model_terms.cpp state_predictor.cpp constrained_law.cpp arm_distance.cpp controller_settings.cpp momentum_observer.cpp collision_detector.cpp collision_reaction.cpp
  minimum_jerk.cpp chain_task.cpp task_sequencer.cpp)
target_link_libraries(reldyn_control PUBLIC reldyn_core reldyn_qp PRIVATE reldyn_core_internal reldyn_warnings)
# The distance rows' kernels compute the same quantities on the bound's path and without it, and
# the law must give the same rows either way: no fused multiply-adds in their clones, whose
# contraction would depend on where the compiler inlined each expression.
set_source_files_properties(arm_distance.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
