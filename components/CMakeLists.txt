# Runtime core: ports, topic types, graph, executor, transport interface,
# local transport, config, deployment loading.
add_library(sbw_runtime STATIC
  runtime/component.cc
  runtime/atomic_file.cc
  runtime/command.cc
  runtime/config.cc
  runtime/config_file.cc
  runtime/deployment.cc
  runtime/executor.cc
  runtime/fault_schedule.cc
  runtime/fault_set.cc
  runtime/graph.cc
  runtime/local_transport.cc
  runtime/overrides.cc
  runtime/registry.cc
  runtime/run_outcome.cc
  runtime/step.cc
  runtime/timing_summary.cc
  runtime/transport_registry.cc
  runtime/verdict.cc)
target_include_directories(sbw_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sbw_runtime PUBLIC sbw_msgs yaml-cpp fmt::fmt)

# Numerics shared by the observer and the controller.
add_library(sbw_control_math STATIC control_math/fuzzy_basis.cc control_math/ppc.cc)
target_include_directories(sbw_control_math PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# The components, one folder each.
add_library(sbw_components STATIC
  reference/reference.cc
  plant/vehicle_model.cc
  plant/plant.cc
  sensor/sensor.cc
  observer/fuzzy_observer.cc
  controller/first_virtual_control.cc
  controller/ppc_backstepping_controller.cc
  controller/observer_agreement.cc
  controller/pid_controller.cc
  controller/adrc_controller.cc
  fault_injector/fault_injector.cc
  faults/actuator_faults.cc
  faults/delivery_faults.cc
  faults/fault_kinds.cc
  metrics/fault_windows.cc
  metrics/metrics_accumulator.cc
  metrics/run_metrics.cc
  recorder/csv_writer.cc
  recorder/row_boundary_guard.cc
  recorder/mcap_writer.cc
  recorder/mcap_reader.cc
  recorder/recorded_channels.cc
  recorder/live_server.cc
  recorder/recorder.cc)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)  # CRC-32 of MCAP chunks and summary
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)  # MCAP chunk compression
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
target_link_libraries(sbw_components PUBLIC sbw_runtime sbw_control_math Eigen3::Eigen Threads::Threads
                      PRIVATE ZLIB::ZLIB PkgConfig::ZSTD PkgConfig::LZ4 nlohmann_json::nlohmann_json spdlog::spdlog)

# Running deployments in one process, the registry of built-in component types.
add_library(sbw_app STATIC app/builtin_components.cc app/graph_builder.cc app/output_directory.cc app/result_json.cc
  app/realtime_scheduling.cc app/run.cc)
target_link_libraries(sbw_app PUBLIC sbw_components nlohmann_json::nlohmann_json spdlog::spdlog)

# The Fast DDS transport: the only library that links Fast DDS.
add_library(sbw_dds STATIC dds/dds_transport.cc dds/dds_security.cc)
target_link_libraries(sbw_dds PUBLIC sbw_runtime PRIVATE fastrtps fmt::fmt spdlog::spdlog)

# Multi-process runs: planning, component processes, supervision, merging, the launcher;
# and the replay of one component (planned as a process of its own).
add_library(sbw_distributed STATIC
  app/builtin_transports.cc
  app/component_process.cc
  app/domain_lock.cc
  app/launcher.cc
  app/participant_ports.cc
  app/process_planner.cc
  app/replay.cc
  app/result_merge.cc
  app/security_init.cc
  app/supervisor.cc
  app/crash_report.cc)
target_link_libraries(sbw_distributed PUBLIC sbw_app sbw_dds spdlog::spdlog)

# Fault-injection campaigns: expansion, worker pool, the store. The only library that links SQLite.
find_package(SQLite3 REQUIRED)
add_library(sbw_campaign STATIC
  campaign/campaign_file.cc
  campaign/campaign_runner.cc
  campaign/expansion.cc
  campaign/run_store.cc
  campaign/single_run.cc
  campaign/worker_pool.cc)
target_link_libraries(sbw_campaign PUBLIC sbw_app PRIVATE SQLite::SQLite3 fmt::fmt)
target_compile_definitions(sbw_campaign PRIVATE SBW_SCRIPTS_DIR="${CMAKE_SOURCE_DIR}/scripts")

add_executable(sbw cli/main.cc)
target_link_libraries(sbw PRIVATE sbw_distributed sbw_campaign CLI11::CLI11 spdlog::spdlog)
set_target_properties(sbw PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
