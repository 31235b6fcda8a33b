# see tests/README.md

# --- netns: five namespace hosts on a bridge, nftables loss at 1/5/10 % (root; else skipped) ---
add_test(NAME net.netns_loss
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns_test.sh $<TARGET_FILE:glcave-fdp>)
set_tests_properties(net.netns_loss PROPERTIES
                     LABELS "net" TIMEOUT 240 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
