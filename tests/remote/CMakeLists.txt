# The sweeps' remote mode (docs/sweeps.md, "Remote mode"; docs/testing.md): GNU parallel's
# --sshloginfile with tests/remote/fake_ssh.sh standing in for ssh (each "host" a folder of the
# test's temp folder), so that remote execution, file transfer and --resume run without a network.
# Called like a cli test: bash sweep_remote.sh <path to mbsim> <repository root>; it uses ekf-run,
# fitmodel and tuneq beside mbsim. Exit 77 (skipped) without GNU parallel or rsync.
# Its CPU time is about 20-30 s; it took 59-136 s of wall time at load averages of 10-13 on the
# 2-core machine (other builds running), hence a timeout above the cli tests' 120 s.
add_test(NAME remote_sweep
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_remote.sh $<TARGET_FILE:mbsim> ${PROJECT_SOURCE_DIR})
if(RIDESENSE_SANITIZE)
  set(ridesense_remote_timeout 600)
else()
  set(ridesense_remote_timeout 300)
endif()
set_tests_properties(remote_sweep PROPERTIES
  TIMEOUT ${ridesense_remote_timeout}
  SKIP_RETURN_CODE 77
  LABELS remote)
