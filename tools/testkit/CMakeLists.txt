# Test support: the landmark accuracy harness the accuracy test, the external-hands test and
# bench_landmarks share. Tests and benches link it here, not from a benchmark's folder. The
# generator (tools/synth) and the simulator (tools/sim) stay libraries of their own: `handrig
# generate` and `handrig sim` are product commands built on them (docs/architecture.md).
# Landmark accuracy against generated hands with exact truth.
add_library(handrig_testkit_accuracy STATIC landmark_accuracy.cpp)
target_link_libraries(handrig_testkit_accuracy PUBLIC handrig_compute handrig_synth)
# The same on the external test hands (tools/testhands), and the stability check.
add_library(handrig_testkit_external STATIC landmark_external.cpp)
target_link_libraries(handrig_testkit_external PUBLIC handrig_testkit_accuracy handrig_testhands handrig_io_mesh)
