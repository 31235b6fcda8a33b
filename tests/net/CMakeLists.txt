# Real-socket tests (tier "net"): processes on loopback multicast.
add_test(NAME net.loopback_1GB COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/loopback_test.sh $<TARGET_FILE:glcave-fdp>)
set_tests_properties(net.loopback_1GB PROPERTIES LABELS "net" TIMEOUT 180 RUN_SERIAL TRUE)
add_test(NAME net.auth_forge_replay COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/auth_test.sh $<TARGET_FILE:glcave-fdp>)
set_tests_properties(net.auth_forge_replay PROPERTIES LABELS "net" TIMEOUT 180 RUN_SERIAL TRUE)
add_test(NAME net.bad_config COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_config_test.sh $<TARGET_FILE:glcave-fdp>)
set_tests_properties(net.bad_config PROPERTIES LABELS "net" TIMEOUT 60)
add_test(NAME net.verify_modes COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/verify_modes_test.sh $<TARGET_FILE:glcave-fdp>)
set_tests_properties(net.verify_modes PROPERTIES LABELS "net" TIMEOUT 120 RUN_SERIAL TRUE)

# --- netns: five namespace hosts on a bridge, nftables loss at 1/5/10 % (root; else skipped) ---
add_test(NAME net.netns_loss
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns_test.sh $<TARGET_FILE:glcave-fdp>)
set_tests_properties(net.netns_loss PROPERTIES
                     LABELS "net" TIMEOUT 240 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

add_test(NAME net.swap_barrier COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/barrier_test.sh $<TARGET_FILE:glcave-stream>)
set_tests_properties(net.swap_barrier PROPERTIES LABELS "net" TIMEOUT 240 RUN_SERIAL TRUE)

add_test(NAME net.broadcast_unicast COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/modes_test.sh $<TARGET_FILE:glcave-fdp>)
set_tests_properties(net.broadcast_unicast PROPERTIES LABELS "net" TIMEOUT 120 RUN_SERIAL TRUE)

# The CAVE on five namespace hosts: 4 wall slaves + the program, identical with 5 % loss.
add_test(NAME net.netns_cave_loss
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns_cave_test.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave-compare>
                 ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json $<TARGET_FILE:cave_lines>)
set_tests_properties(net.netns_cave_loss PROPERTIES
                     LABELS "net" TIMEOUT 240 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# The soak test, bounded: glmark2 to 4 namespace walls at 5 % loss for 40 s; every 25th frame
# compared, RSS flat (the 30-minute run: docs/reliability.md).
add_test(NAME net.netns_soak
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns_soak_test.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave-compare> 40 25)
set_tests_properties(net.netns_soak PROPERTIES
                     LABELS "net" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# A partition and its heal: a wall cut off past the dead timeout rejoins through the journal.
add_test(NAME net.netns_partition
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns_partition_test.sh $<TARGET_FILE:glcave_netdriver>
                 $<TARGET_FILE:glcave-slave> $<TARGET_FILE:glcave-compare> 3)
set_tests_properties(net.netns_partition PROPERTIES
                     LABELS "net" TIMEOUT 240 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# The operator's console on a cluster config: nodes report over a multicast group.
add_test(NAME net.console_cluster
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/console_cluster_test.sh $<TARGET_FILE:glcave>
                 $<TARGET_FILE:glcave-slave> ${CMAKE_SOURCE_DIR}/configs/demo-4wall.json)
set_tests_properties(net.console_cluster PROPERTIES LABELS "net" TIMEOUT 120)

# Loss repair end to end, short: 8 MiB to four namespace slaves at 5 % loss; the sender's
# printed retransmits, NACKs, unicast repairs and round trip > 0, every stream byte-identical.
add_test(NAME net.netns_repair
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns_repair_test.sh $<TARGET_FILE:glcave-fdp>)
set_tests_properties(net.netns_repair PROPERTIES
                     LABELS "net" TIMEOUT 60 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
