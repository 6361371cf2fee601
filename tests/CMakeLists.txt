# Shared helpers for tests and benchmarks.
add_library(sbw_test_support STATIC test_support/deployments.cc test_support/processes.cc)
target_include_directories(sbw_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sbw_test_support PUBLIC sbw_builtin sbw_launch)
target_compile_definitions(sbw_test_support PUBLIC SBW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                   SBW_BINARY="$<TARGET_FILE:sbw>")

# sbw_add_test(<name> [SERIAL] <sources...>): one GoogleTest executable, its
# tests registered with CTest. SERIAL: CTest runs them alone (real-time tests
# must not share the 2 cores with a saturating lockstep run).
function(sbw_add_test name)
  set(serial FALSE)
  set(sources ${ARGN})
  if(sources AND "${ARGV1}" STREQUAL "SERIAL")
    set(serial TRUE)
    list(REMOVE_AT sources 0)
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE sbw_test_support GTest::gtest GTest::gtest_main)
  add_dependencies(${name} sbw)
  # A GTEST_SKIP (a condition the host could not provide, with its measured
  # reason) counts as skipped, not passed: scripts/test.sh lists them.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 RUN_SERIAL ${serial}
                       SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endfunction()

# A topic type and a component defined in the test tree only (tests/extension/).
sbw_generate_idl(sbw_ext_msgs ${CMAKE_CURRENT_SOURCE_DIR}/extension/lateral_topics.idl
                 OUTPUT_DIR sbw_ext/msg INCLUDE_DIRS ${CMAKE_SOURCE_DIR}/idl LINK sbw_msgs)
target_link_libraries(sbw_test_support PUBLIC sbw_ext_msgs)

# Unit tests live next to their component.
set(C ${CMAKE_SOURCE_DIR}/components)
sbw_add_test(unit_tests
  ${C}/runtime/executor_test.cc
  ${C}/control_math/control_math_test.cc
  ${C}/plant/plant_test.cc
  ${C}/fault_injector/fault_injector_test.cc
  ${C}/observer/observer_test.cc
  ${C}/controller/controller_test.cc
  ${C}/controller/first_virtual_control_test.cc
  ${C}/sensor/sensor_test.cc
  ${C}/controller/pid_controller_test.cc
  ${C}/controller/adrc_controller_test.cc
  ${C}/recording/row_boundary_guard_test.cc
  ${C}/recording/streamed_buffer_test.cc
  ${C}/recording/mcap_recovery_test.cc)

# The DDS transport's own pieces (the loop fiber).
sbw_add_test(dds_unit_tests ${C}/dds/loop_fiber_test.cc)
target_link_libraries(dds_unit_tests PRIVATE sbw_dds)

# Campaigns (worker processes, SQLite).
sbw_add_test(campaign_tests campaign_test.cc)
target_link_libraries(campaign_tests PRIVATE sbw_campaign)

# Whole-system tests.
sbw_add_test(system_tests config_errors_test.cc paper_scenario_test.cc no_dsc_test.cc recording_checksum_test.cc overrides_test.cc
  extension_test.cc runtime_contract_test.cc faults_test.cc missed_samples_test.cc actuation_delay_test.cc crash_report_test.cc)
# Multi-process tests over DDS (each test on its own domain id).
sbw_add_test(distributed_tests distributed_test.cc ${C}/host/host_cpu_test.cc ${C}/host/kernel_threads_test.cc ${C}/host/host_damon_test.cc
             ${C}/host/wakeup_probe_test.cc)
target_link_libraries(distributed_tests PRIVATE sbw_launch sbw_host)  # the planner, the host measurement, tested directly
# DDS Security: a participant outside the run (tests/tools/dds_intruder.cc) and the tests that use it.
add_executable(dds_intruder tools/dds_intruder.cc)
target_link_libraries(dds_intruder PRIVATE sbw_test_support sbw_dds fastrtps)
sbw_add_test(security_tests security_test.cc)
target_link_libraries(security_tests PRIVATE sbw_launch)
target_compile_definitions(security_tests PRIVATE SBW_INTRUDER_BINARY="$<TARGET_FILE:dds_intruder>")
add_dependencies(security_tests dds_intruder)
# A Cyclone DDS participant outside the run (interop test), built from our IDL with idlc.
add_executable(cyclone_listener tools/cyclone_listener.c)
target_link_libraries(cyclone_listener PRIVATE sbw_cyclone_types)  # idlc's C types (components/CMakeLists.txt)
add_test(NAME Interop.CycloneDdsReadsALaunchBitIdenticallyJoinsLateAndCannotSquatAPort
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interop_test.sh $<TARGET_FILE:sbw> $<TARGET_FILE:cyclone_listener>
                 ${CMAKE_SOURCE_DIR})
set_tests_properties(Interop.CycloneDdsReadsALaunchBitIdenticallyJoinsLateAndCannotSquatAPort PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
# Real-time runs measure timing: alone on the machine.
sbw_add_test(realtime_tests SERIAL realtime_test.cc)

if(SBW_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_paper_scenario bench/bench_paper_scenario.cc)
  target_link_libraries(bench_paper_scenario PRIVATE sbw_test_support benchmark::benchmark)
  set_target_properties(bench_paper_scenario PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()
# The machine's round-trip floor beside the DDS ping-pongs (scripts/bench_distributed.py).
add_executable(bench_pipe_pingpong bench/pipe_pingpong.cc)
set_target_properties(bench_pipe_pingpong PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
add_executable(bench_pipe_chain bench/pipe_chain.cc)
set_target_properties(bench_pipe_chain PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Two hosts as network namespaces (needs root; skipped otherwise): byte-identical, unicast only.
add_test(NAME MultiHost.TwoNetworkNamespacesByteIdentical
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/multihost_netns_test.sh $<TARGET_FILE:sbw> ${CMAKE_SOURCE_DIR} 30 26)
set_tests_properties(MultiHost.TwoNetworkNamespacesByteIdentical PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 400)

# The reproduction command on a short horizon: runs the section-5 deployments, draws the figures, times Table 2 once.
add_test(NAME Reproduction.ShortHorizonMakesTheFigures
         COMMAND bash -c "out=$(mktemp -d) && bash ${CMAKE_SOURCE_DIR}/scripts/reproduce.sh --duration 2 --out $out --build ${CMAKE_BINARY_DIR} && for f in tracking_error.png states.png control.png comparison.png comparison.md table2.md table2.json; do test -s $out/$f || { echo missing $f; exit 1; }; done && grep -q '\"outcome\": \"diverged\"' $out/summary-paper-as-published.json && rm -rf $out")
set_tests_properties(Reproduction.ShortHorizonMakesTheFigures PROPERTIES TIMEOUT 300)

# A campaign as a Slurm job array on a single-node Slurm started for the test (needs root; skipped otherwise):
# the merged shards equal the campaign run in one process.
add_test(NAME Campaign.SlurmArrayOfShardsEqualsOneProcess
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_campaign_test.sh $<TARGET_FILE:sbw> ${CMAKE_SOURCE_DIR} 6947)
set_tests_properties(Campaign.SlurmArrayOfShardsEqualsOneProcess PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# A campaign's report.html in headless Chromium: the page's script ran and every figure decoded.
add_test(NAME Campaign.ReportRendersInHeadlessChromium
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_render_test.sh $<TARGET_FILE:sbw> ${CMAKE_SOURCE_DIR})
set_tests_properties(Campaign.ReportRendersInHeadlessChromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# Results survive a full disk (a 3 MB tmpfs: needs root; skipped otherwise) and SIGTERM/SIGKILL.
add_test(NAME Mcap.ReadBackByMcapCoreEqualsTheCsv
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcap/mcap_test.sh $<TARGET_FILE:sbw> ${CMAKE_SOURCE_DIR})
set_tests_properties(Mcap.ReadBackByMcapCoreEqualsTheCsv PROPERTIES TIMEOUT 300)
add_test(NAME Live.FoxgloveClientGetsEveryTopicDuringRunAndLaunch
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcap/live_test.sh $<TARGET_FILE:sbw> ${CMAKE_SOURCE_DIR})
set_tests_properties(Live.FoxgloveClientGetsEveryTopicDuringRunAndLaunch PROPERTIES TIMEOUT 300)
add_test(NAME Replay.EveryComponentReplaysBitIdenticallyAndAChangedGainShowsItsDifference
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay_test.sh $<TARGET_FILE:sbw> ${CMAKE_SOURCE_DIR})
set_tests_properties(Replay.EveryComponentReplaysBitIdenticallyAndAChangedGainShowsItsDifference PROPERTIES TIMEOUT 300)
add_test(NAME Files.FullDiskAndStopSignalsLeaveCompleteFiles
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/file_safety_test.sh $<TARGET_FILE:sbw> ${CMAKE_SOURCE_DIR})
set_tests_properties(Files.FullDiskAndStopSignalsLeaveCompleteFiles PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# The README's tour and the examples of sbw --help, run as written in a copy of the source tree: documented exit
# codes, no traceback or uncaught exception, nothing left in the tree, no stale RUNNING. DDS domains 43 and 44
# (the defaults of paper-secure.yaml and paper-hil.yaml): no other test uses them.
add_test(NAME Tour.TheReadmesTourRunsAsWritten
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tour_test.sh $<TARGET_FILE:sbw> ${CMAKE_SOURCE_DIR})
set_tests_properties(Tour.TheReadmesTourRunsAsWritten PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)

# A new user's first hour: the command line, errors for misplaced arguments, the paced live view, a refused
# secure launch, the report and plot scripts on the wrong directory, an interrupted run, campaign verdicts.
add_test(NAME FirstHour.TheRoughEdgesANewUserHitStaySmoothed
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/first_hour_test.sh $<TARGET_FILE:sbw> ${CMAKE_SOURCE_DIR})
set_tests_properties(FirstHour.TheRoughEdgesANewUserHitStaySmoothed PROPERTIES TIMEOUT 300)

# The campaign report's verdict map: a diverged cell unlike a held one whatever their ratios, a closed outline, units.
add_test(NAME Report.DivergedAndHeldCellsAreDrawnApartWithAClosedOutlineAndUnits
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/campaign_report_test.py ${CMAKE_SOURCE_DIR})

# Hostile input is bounded: 50+ bad files and command lines, each refused within 2 s and 200 MB, naming the key or option.
add_test(NAME Input.HostileFilesAndCommandLinesAreRefusedQuicklyAndClearly
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/hostile_input_test.py $<TARGET_FILE:sbw> ${CMAKE_SOURCE_DIR})
set_tests_properties(Input.HostileFilesAndCommandLinesAreRefusedQuicklyAndClearly PROPERTIES TIMEOUT 300)

# The miss attribution of the benchmarks: a made-up run whose misses it must put on the right causes,
# and the loop's pieces slowed while a task outside it held the other CPU (loop_pace).
add_test(NAME Realtime.MissAttributionPutsMissesOnTheMachinesStallsAndNotOnTheLoopsOwnThreads
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/attribute_misses_test.py ${CMAKE_SOURCE_DIR})
