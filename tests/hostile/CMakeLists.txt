# The hostile-input suite (README.md): the real tools on bad, careless and hostile input. A
# sanitizer build runs the same script on its own tools: NYTR_HOSTILE_BUILD_DIR=build-asan run.sh.
# Three shards (NYTR_HOSTILE_SHARD), so that ctest -j runs the suite beside itself; a high COST
# starts them first, before the short tests fill the gaps (a fresh build has no timing history).
foreach(shard 0 1 2)
  add_test(NAME hostile.${shard} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(hostile.${shard} PROPERTIES TIMEOUT 900 LABELS hostile COST 1000
                       ENVIRONMENT "NYTR_HOSTILE_SHARD=${shard}/3")
endforeach()
