# One library per room, each depending only on the rooms listed before it
# (a room never includes a header of a room after it):
#
#   runtime       the component API: ports, topic types, graph, step rule, executor, transport
#                 interface and local transport, parameters (visit), faults API, run outcomes
#   control_math  numerics shared by the observer and the controller
#   recording     file formats: CSV, MCAP writer/reader/recovery, the row-boundary guard
#   components    one folder per component type (reference ... recorder)
#   dds_settings  the `dds:` section of a deployment (dds/dds_settings.h)
#   deployment    deployment files: the model, the loader, overrides, transport types
#   host          measuring this machine and putting threads on it
#   run           one-process runs: a deployment's graph built once, the run, its result files
#   dds           the DDS transport (Fast DDS, Cyclone DDS)
#   launch        multi-process runs: planner, component processes, supervisor, merge, replay
#   builtin       the composition root: the built-in component types and transports
#   campaign      fault-injection campaigns
#   cli           the sbw program

add_library(sbw_runtime STATIC
  runtime/atomic_file.cc
  runtime/command.cc
  runtime/component.cc
  runtime/config.cc
  runtime/config_file.cc
  runtime/executor.cc
  runtime/fault_schedule.cc
  runtime/fault_set.cc
  runtime/graph.cc
  runtime/local_transport.cc
  runtime/registry.cc
  runtime/run_outcome.cc
  runtime/step.cc
  runtime/timing_summary.cc
  runtime/verdict.cc)
target_include_directories(sbw_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sbw_runtime PUBLIC sbw_msgs yaml-cpp fmt::fmt)

add_library(sbw_control_math STATIC control_math/fuzzy_basis.cc control_math/ppc.cc)
target_include_directories(sbw_control_math PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)  # CRC-32 of MCAP chunks and summary
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)  # MCAP chunk compression
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
add_library(sbw_recording STATIC
  recording/csv_writer.cc
  recording/mcap_reader.cc
  recording/mcap_recovery.cc
  recording/mcap_writer.cc
  recording/recorded_channels.cc
  recording/row_boundary_guard.cc
  recording/streamed_buffer.cc)
target_link_libraries(sbw_recording PUBLIC sbw_runtime Threads::Threads
                      PRIVATE ZLIB::ZLIB PkgConfig::ZSTD PkgConfig::LZ4 nlohmann_json::nlohmann_json)

add_library(sbw_components STATIC
  reference/reference.cc
  plant/vehicle_model.cc
  plant/plant.cc
  sensor/sensor.cc
  observer/fuzzy_observer.cc
  controller/first_virtual_control.cc
  controller/ppc_backstepping_controller.cc
  controller/pid_controller.cc
  controller/adrc_controller.cc
  fault_injector/fault_injector.cc
  faults/actuator_faults.cc
  faults/delivery_faults.cc
  faults/fault_kinds.cc
  metrics/fault_windows.cc
  metrics/metrics_accumulator.cc
  metrics/run_metrics.cc
  recorder/live_server.cc
  recorder/recorder.cc)
target_link_libraries(sbw_components PUBLIC sbw_runtime sbw_control_math sbw_recording Eigen3::Eigen Threads::Threads
                      PRIVATE nlohmann_json::nlohmann_json spdlog::spdlog)

add_library(sbw_dds_settings STATIC dds/dds_settings.cc)
target_link_libraries(sbw_dds_settings PUBLIC sbw_runtime)

add_library(sbw_deployment STATIC deployment/deployment.cc deployment/overrides.cc deployment/transport_registry.cc)
target_link_libraries(sbw_deployment PUBLIC sbw_runtime sbw_dds_settings)

add_library(sbw_host STATIC host/host_cpu.cc host/host_cpu_timeline.cc host/host_damon.cc host/host_measurement.cc
  host/host_snapshot.cc host/kernel_threads.cc host/realtime_scheduling.cc host/wakeup_probe.cc)
target_link_libraries(sbw_host PUBLIC sbw_deployment nlohmann_json::nlohmann_json PRIVATE fmt::fmt spdlog::spdlog)

add_library(sbw_run STATIC run/deployment_graph.cc run/miss_log.cc run/output_directory.cc run/result_json.cc
  run/run.cc run/timing_histograms.cc)
target_link_libraries(sbw_run PUBLIC sbw_deployment sbw_host nlohmann_json::nlohmann_json spdlog::spdlog)

# Cyclone DDS type support: idlc's C types of our IDL, and a table of their
# descriptors (every struct of the IDL file) for lookup by type name.
find_package(CycloneDDS REQUIRED)
set(cyclone_gen ${CMAKE_CURRENT_BINARY_DIR}/cyclone)
add_custom_command(
  OUTPUT ${cyclone_gen}/sbw_topics.c ${cyclone_gen}/sbw_topics.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${cyclone_gen}
  COMMAND idlc -l c -o ${cyclone_gen} ${CMAKE_SOURCE_DIR}/idl/sbw_topics.idl
  DEPENDS ${CMAKE_SOURCE_DIR}/idl/sbw_topics.idl
  COMMENT "idlc sbw_topics.idl (Cyclone DDS, C)"
  VERBATIM)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/idl/sbw_topics.idl)
file(READ ${CMAKE_SOURCE_DIR}/idl/sbw_topics.idl idl_text)
string(REGEX MATCHALL "struct [A-Za-z0-9_]+ *{" idl_structs "${idl_text}")
set(descriptor_list "")
foreach(s IN LISTS idl_structs)
  string(REGEX REPLACE "struct ([A-Za-z0-9_]+) *{" "\\1" type "${s}")
  string(APPEND descriptor_list "  &sbw_msg_${type}_desc,\n")
endforeach()
file(WRITE ${cyclone_gen}/descriptors.c.new
  "/* Generated by components/CMakeLists.txt from idl/sbw_topics.idl; do not edit. */\n"
  "#include \"sbw_topics.h\"\n"
  "const dds_topic_descriptor_t* const sbw_cyclone_descriptors[] = {\n${descriptor_list}  0};\n")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${cyclone_gen}/descriptors.c.new ${cyclone_gen}/descriptors.c)
add_library(sbw_cyclone_types STATIC ${cyclone_gen}/sbw_topics.c ${cyclone_gen}/descriptors.c)
target_include_directories(sbw_cyclone_types PUBLIC ${cyclone_gen})
target_link_libraries(sbw_cyclone_types PUBLIC CycloneDDS::ddsc)

# The DDS transport: the only library that links a DDS implementation (Fast
# DDS, and Cyclone DDS as the alternative; dds/middleware.h).
# Boost.Context: the loop as a fiber the receive thread resumes (dds/loop_fiber.h).
find_package(Boost 1.74 REQUIRED COMPONENTS context)
add_library(sbw_dds STATIC dds/dds_transport.cc dds/dds_security.cc dds/middleware.cc dds/fastdds_middleware.cc
  dds/cyclonedds_middleware.cc dds/loop_fiber.cc)
target_link_libraries(sbw_dds PUBLIC sbw_runtime sbw_dds_settings PRIVATE fastrtps sbw_cyclone_types fmt::fmt
                      spdlog::spdlog Boost::context)

add_library(sbw_launch STATIC
  launch/component_process.cc
  launch/crash_report.cc
  launch/domain_lock.cc
  launch/idle_ticker.cc
  launch/launcher.cc
  launch/live_status.cc
  launch/lookahead_gates.cc
  launch/output_log.cc
  launch/participant_ports.cc
  launch/pause_clock.cc
  launch/process_planner.cc
  launch/recorded_topics.cc
  launch/replay.cc
  launch/result_merge.cc
  launch/security_init.cc
  launch/supervisor.cc)
target_link_libraries(sbw_launch PUBLIC sbw_run sbw_recording PRIVATE sbw_dds spdlog::spdlog)

add_library(sbw_builtin STATIC builtin/builtin_components.cc builtin/builtin_transports.cc builtin/observer_agreement.cc)
target_link_libraries(sbw_builtin PUBLIC sbw_components sbw_deployment PRIVATE sbw_dds)

# Fault-injection campaigns: expansion, worker pool, the store. The only library that links SQLite.
find_package(SQLite3 REQUIRED)
add_library(sbw_campaign STATIC
  campaign/campaign_file.cc
  campaign/campaign_runner.cc
  campaign/expansion.cc
  campaign/run_store.cc
  campaign/single_run.cc
  campaign/worker_pool.cc)
target_link_libraries(sbw_campaign PUBLIC sbw_run PRIVATE SQLite::SQLite3 fmt::fmt)
target_compile_definitions(sbw_campaign PRIVATE SBW_SCRIPTS_DIR="${CMAKE_SOURCE_DIR}/scripts")

add_executable(sbw cli/main.cc)
target_link_libraries(sbw PRIVATE sbw_builtin sbw_launch sbw_campaign CLI11::CLI11 spdlog::spdlog)
set_target_properties(sbw PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_compile_definitions(sbw PRIVATE SBW_VERSION="${PROJECT_VERSION}")
